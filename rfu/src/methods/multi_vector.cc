#include "rfu/methods/multi_vector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common.h"
#include "rfu/rfu_methods.h"
#include "rfu/rfu_params.h"

namespace rfu {
namespace {

// Geman-McClure factor of a residual e (in units of its noise) at scale c: 1 for small residuals,
// 1/4 at e = c, falling as (c/e)^4 (a redescending weight: a gross outlier counts for nothing).
double RobustFactor(double e, double c) {
  const double u = e / c;
  const double d = 1.0 + u * u;
  return 1.0 / (d * d);
}

// Whether B spans two directions (its second singular value above 1e-6 of the first, as
// RotationFromProfile's rank_ok), from the invariants of B^T B without a decomposition: their
// eigenvalues are the squared singular values, and I2 = (tr^2 - tr(M^2)) / 2 ~ s0^2 s1^2.
bool SpansTwoDirections(const Mat3& B) {
  const Mat3 M = B.transpose() * B;
  const double t = M.trace();
  const double i2 = 0.5 * (t * t - (M * M).trace());
  return t > 0.0 && i2 > 1e-12 * t * t;
}

// The previous estimate's pseudo-observation (three unit vectors R e_k -> e_k, weight
// hold_weight): a direction the window does not see stays where it was.
Mat3 Hold(const Mat3& R_prev, const MultiVectorParams& p) { return p.hold_weight * R_prev; }

void AddPair(const Vec3& a, const Vec3& b, double w, Mat3* B) {
  B->noalias() += w * a * b.transpose();
}

std::vector<std::string> MultiVectorParamKeys() {
  return {"multi_vector_window_time_s",      "multi_vector_acc_noise_m_s2",
          "multi_vector_mag_noise_rad",      "multi_vector_axis_noise_rad",
          "multi_vector_mag_norm_tolerance", "multi_vector_mag_dip_tolerance_rad",
          "multi_vector_robust_scale",       "multi_vector_hold_weight"};
}

}  // namespace

void MultiVectorParams::Validate() const {
  methods::RequirePositive("RfuParams.multi_vector.window_time_s", window_time_s);
  methods::RequirePositive("RfuParams.multi_vector.acc_noise_m_s2", acc_noise_m_s2);
  methods::RequirePositive("RfuParams.multi_vector.mag_noise_rad", mag_noise_rad);
  methods::RequirePositive("RfuParams.multi_vector.axis_noise_rad", axis_noise_rad);
  methods::RequirePositive("RfuParams.multi_vector.mag_norm_tolerance", mag_norm_tolerance);
  methods::RequirePositive("RfuParams.multi_vector.mag_dip_tolerance_rad", mag_dip_tolerance_rad);
  methods::RequirePositive("RfuParams.multi_vector.robust_scale", robust_scale);
  if (!(hold_weight >= 0.0) || !std::isfinite(hold_weight)) {
    throw std::invalid_argument(
        "RfuParams.multi_vector.hold_weight = " + std::to_string(hold_weight) + ": must be >= 0");
  }
}

Mat3 MultiVectorContribution(const MultiVectorObservations& o, const Quat& q_ref,
                             const MultiVectorParams& p, bool robust, MultiVectorPart part) {
  return MultiVectorContribution(o, q_ref.toRotationMatrix(), p, robust, part);
}

Mat3 MultiVectorContribution(const MultiVectorObservations& o, const Mat3& R,
                             const MultiVectorParams& p, bool robust, MultiVectorPart part) {
  Mat3 B = Mat3::Zero();
  auto factor = [&](const Vec3& a, const Vec3& b, double noise) {
    return robust ? RobustFactor((a - R * b).norm() / noise, p.robust_scale) : 1.0;
  };
  if (part == MultiVectorPart::kInertial) {
    if (o.w_acc > 0.0)
      AddPair(o.a_acc, o.b_acc, o.w_acc * factor(o.a_acc, o.b_acc, p.acc_noise_m_s2), &B);
    if (o.w_axis > 0.0)
      AddPair(o.a_axis, o.b_axis, o.w_axis * factor(o.a_axis, o.b_axis, p.axis_noise_rad), &B);
  } else if (o.w_mag > 0.0) {
    AddPair(o.a_mag, o.b_mag, o.w_mag * factor(o.a_mag, o.b_mag, p.mag_noise_rad), &B);
  }
  return B;
}

MultiVectorMethod::MultiVectorMethod(const RfuContext& context, MultiVectorParams params,
                                     bool use_magnetometer)
    : j1_S1_(context.j1_S1.normalized()),
      j2_S2_(context.j2_S2.normalized()),
      use_axis_(context.hinge && j1_S1_.allFinite() && j2_S2_.allFinite()),
      use_magnetometer_(use_magnetometer),
      p_(params) {
  p_.Validate();
}

MultiVectorObservations MultiVectorMethod::Observe(const PairSample& s) const {
  MultiVectorObservations o;
  const Vec3 a = s.q_E1S1 * s.acc1, b = s.q_E2S2 * s.acc2;
  if (a.allFinite() && b.allFinite() && a.norm() > 1e-9 && b.norm() > 1e-9) {
    o.a_acc = a;
    o.b_acc = b;
    o.w_acc = 1.0 / (p_.acc_noise_m_s2 * p_.acc_noise_m_s2);
  }
  if (use_magnetometer_) {
    const Vec3 m1 = s.q_E1S1 * s.mag1_uT, m2 = s.q_E2S2 * s.mag2_uT;
    const double n1 = m1.norm(), n2 = m2.norm();
    if (m1.allFinite() && m2.allFinite() && n1 > 1e-9 && n2 > 1e-9) {
      // Consistency: the field's norm and dip (angle below each estimate's horizontal) agree
      // between the sensors where the field is the same at both.
      const double rel = std::abs(n1 - n2) / (0.5 * (n1 + n2)) / p_.mag_norm_tolerance;
      const double dip = (std::asin(std::clamp(m1.z() / n1, -1.0, 1.0)) -
                          std::asin(std::clamp(m2.z() / n2, -1.0, 1.0))) /
                         p_.mag_dip_tolerance_rad;
      o.a_mag = m1 / n1;
      o.b_mag = m2 / n2;
      o.w_mag = std::exp(-0.5 * (rel * rel + dip * dip)) / (p_.mag_noise_rad * p_.mag_noise_rad);
    }
  }
  if (use_axis_) {
    o.a_axis = s.q_E1S1 * j1_S1_;
    o.b_axis = s.q_E2S2 * j2_S2_;
    if (o.a_axis.allFinite() && o.b_axis.allFinite())
      o.w_axis = 1.0 / (p_.axis_noise_rad * p_.axis_noise_rad);
  }
  return o;
}

Quat MultiVectorMethod::Update(const PairSample& s) { return Update(s, Observe(s)); }

Quat MultiVectorMethod::Update(const PairSample& s, const MultiVectorObservations& o) {
  MultiVectorState& st = state_;
  if (!st.started) {
    st.started = true;
    st.t_first_s = s.t_s;
  } else {
    const double dt = s.t_s - st.t_prev_s;
    if (dt > 0.0 && std::isfinite(dt)) {
      const double decay = std::exp(-dt / p_.window_time_s);
      st.B_inertial *= decay;
      st.B_mag *= decay;
    }
  }
  st.t_prev_s = s.t_s;
  // Robust weights once the first window has filled (before, the previous estimate is not yet a
  // reference).
  const bool robust = s.t_s - st.t_first_s >= p_.window_time_s;
  const Mat3 R_prev = st.q_E1E2.toRotationMatrix();
  st.B_inertial += MultiVectorContribution(o, st.q_E1E2, p_, robust, MultiVectorPart::kInertial);
  // The field is judged against what the accelerations and the axis say (with the previous
  // estimate where they do not fix the heading), so that a disturbed field cannot pull the
  // reference it is judged by.
  // (Solved only where this sample has a field: the one SVD more per sample.)
  if (o.w_mag > 0.0) {
    const Quat q_inertial = RotationFromProfile(st.B_inertial + Hold(R_prev, p_), st.q_E1E2);
    st.B_mag += MultiVectorContribution(o, q_inertial, p_, robust, MultiVectorPart::kMagnetic);
  }
  const Mat3 B = st.B_inertial + st.B_mag;
  if (robust && !SpansTwoDirections(B)) st.degenerate = true;
  st.q_E1E2 = RotationFromProfile(B + Hold(R_prev, p_), st.q_E1E2);
  return st.q_E1E2;
}

RfuResult MultiVectorSmooth(const PairData& d, const MultiVectorParams& params,
                            bool use_magnetometer) {
  d.Validate();
  MultiVectorMethod stream({d.j1_S1, d.j2_S2, d.together, d.hinge}, params, use_magnetometer);
  const std::size_t n = d.t_s.size();
  RfuResult r;
  std::vector<Quat>& q_ref = r.q_E1E2;
  q_ref.resize(n);
  std::vector<MultiVectorObservations> obs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PairSample s{d.t_s[i],  d.q_E1S1[i], d.q_E2S2[i],  d.gyr1[i],   d.gyr2[i],
                       d.acc1[i], d.acc2[i],   d.mag1_uT[i], d.mag2_uT[i]};
    obs[i] = stream.Observe(s);
    q_ref[i] = stream.Update(s, obs[i]);
  }
  r.status = stream.status();
  if (n == 0) return r;
  std::vector<double> decay(n, 0.0);  // decay[i]: from sample i-1 to i
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = d.t_s[i] - d.t_s[i - 1];
    decay[i] = dt > 0.0 && std::isfinite(dt) ? std::exp(-dt / params.window_time_s) : 1.0;
  }
  // The two-sided window of the per-sample contributions C: forward F_i = d_i F_(i-1) + C_i,
  // backward G_i = d_(i+1) (G_(i+1) + C_(i+1)); the window at i is F_i + G_i. Into `w` (n long).
  auto two_sided = [&](const std::vector<Mat3>& c, std::vector<Mat3>& w) {
    Mat3 acc = Mat3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      acc = i == 0 ? c[0] : Mat3(decay[i] * acc + c[i]);
      w[i] = acc;
    }
    Mat3 back = Mat3::Zero();
    for (std::size_t k = n; k-- > 0;) {
      if (k + 1 < n) back = decay[k + 1] * (back + c[k + 1]);
      w[k] += back;
    }
  };
  std::vector<Mat3> c_inertial(n), c_mag(n), w_inertial(n), w_mag(n), R_ref(n);
  // Two passes: robust weights against the causal estimate, then against the smoothed one.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < n; ++i) {
      R_ref[i] = q_ref[i].toRotationMatrix();
      c_inertial[i] =
          MultiVectorContribution(obs[i], R_ref[i], params, true, MultiVectorPart::kInertial);
    }
    two_sided(c_inertial, w_inertial);
    // Each solve starts from its neighbour's (the windows change little from sample to sample).
    Quat q_inertial = q_ref.front();
    for (std::size_t i = 0; i < n; ++i) {
      if (!(obs[i].w_mag > 0.0)) {
        c_mag[i].setZero();
        continue;
      }
      q_inertial = RotationFromProfile(w_inertial[i] + Hold(R_ref[i], params), q_inertial);
      c_mag[i] =
          MultiVectorContribution(obs[i], q_inertial, params, true, MultiVectorPart::kMagnetic);
    }
    two_sided(c_mag, w_mag);
    for (std::size_t i = 0; i < n; ++i) {
      const Mat3 B = w_inertial[i] + w_mag[i];
      q_ref[i] = RotationFromProfile(B + Hold(R_ref[i], params), i > 0 ? q_ref[i - 1] : q_ref[i]);
    }
  }
  return r;
}

RfuMethodInfo MultiVectorMethodInfo() {
  RfuMethodInfo m;
  m.name = "multi_vector";
  m.summary =
      "rfulab's own: weighted Wahba over a sliding window of every shared vector (joint-centre "
      "specific force, consistent field, hinge axis), robust weights, causal";
  m.param_keys = MultiVectorParamKeys();
  m.uses_joint_centre = [](const RfuParams&) { return true; };
  m.make = [](const RfuContext& c, const RfuParams& p) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<MultiVectorMethod>(c, p.multi_vector, p.use_magnetometer);
  };
  return m;
}

RfuMethodInfo MultiVectorSmoothMethodInfo() {
  RfuMethodInfo m = MultiVectorMethodInfo();
  m.name = "multi_vector_smooth";
  m.summary =
      "rfulab's own: multi_vector with a two-sided window over the whole trial (offline, "
      "re-weighted once)";
  m.causal = false;  // the stream is multi_vector itself, the causal version
  m.batch = [](const PairData& d, const RfuParams& p) {
    return MultiVectorSmooth(AtJointCentre(d), p.multi_vector, p.use_magnetometer);
  };
  return m;
}

}  // namespace rfu
