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

// Geman-McClure factor of a residual e (in units of its sigma) at scale c: 1 for small residuals,
// 1/4 at e = c, falling as (c/e)^4 (a redescending weight: a gross outlier counts for nothing).
double RobustFactor(double e, double c) {
  const double u = e / c;
  const double d = 1.0 + u * u;
  return 1.0 / (d * d);
}

// One update of (q, P) by the vector pairs a_k = q b_k + noise (sigma_k, weight w_k before the
// robust factor): the iterated (Gauss-Newton) minimum of the prior's term x^T P^-1 x / 2, x the
// small rotation from the prediction q_pred, plus sum w_k |a_k - R(q) b_k|^2 / 2. With u = R b,
// the residual r = a - u changes by -[u]x d for a small rotation d of q in E1: information
// |u|^2 I - u u^T, gradient u x r. Iterated (as an iterated EKF, at most kIterations) while the
// step exceeds kLinear, so that a large error is not frozen in by information gathered at a wrong
// linearisation point; below it the linearisation's error, of the order of the step squared (1e-6
// rad), is far below any observation's noise. The robust factors are fixed at the prediction.
constexpr int kIterations = 4;
constexpr double kLinear = 1e-3;  // [rad]
struct Pair {
  const Vec3* a;
  const Vec3* b;
  double w, sigma;
};
void Correct(const Pair* pairs, int count, const MultiVectorParams& p, Quat* q, Mat3* P,
             Mat3* info) {
  if (count == 0) return;
  const Quat q_pred = *q;
  const Mat3 P_inv = P->inverse();
  double w[2];
  {
    const Mat3 R = q->toRotationMatrix();
    const double spread = P->trace() / 3.0;  // the prediction's mean variance per axis [rad^2]
    for (int k = 0; k < count; ++k) {
      const Pair& o = pairs[k];
      const Vec3 u = R * *o.b;
      // The innovation's sigma: the observation's noise and the prediction's spread seen on u.
      const double e = (*o.a - u).norm() / std::sqrt(o.sigma * o.sigma + spread * u.squaredNorm());
      w[k] = o.w * RobustFactor(e, p.robust_scale);
    }
  }
  Mat3 J = Mat3::Zero();
  for (int it = 0; it < kIterations; ++it) {
    const Mat3 R = q->toRotationMatrix();
    J.setZero();
    Vec3 g =
        -P_inv * RotationVector(methods::SameHemisphere(*q * q_pred.conjugate(), Quat::Identity()));
    for (int k = 0; k < count; ++k) {
      const Vec3 u = R * *pairs[k].b;
      Mat3 H = -u * u.transpose();
      H.diagonal().array() += u.squaredNorm();
      J.noalias() += w[k] * H;
      g.noalias() += w[k] * u.cross(*pairs[k].a - u);
    }
    const Vec3 d = (P_inv + J).ldlt().solve(g);
    if (d.allFinite() && d.squaredNorm() > 0.0) *q = (QuatFromRotationVector(d) * *q).normalized();
    if (!(d.squaredNorm() > kLinear * kLinear)) break;
  }
  *info += J;
  const Mat3 P_new = (P_inv + J).inverse();
  *P = 0.5 * (P_new + P_new.transpose());
}

// Whether the information spans every rotation axis (its smallest eigenvalue above 1e-6 of the
// mean one), from its invariants without a decomposition: det = l1 l2 l3 and tr = l1 + l2 + l3.
bool ObservesEveryAxis(const Mat3& info) {
  const double t = info.trace() / 3.0;
  return t > 0.0 && info.determinant() > 1e-6 * t * t * t;
}

std::vector<std::string> MultiVectorParamKeys() {
  return {"multi_vector_tilt_walk_rad_sqrt_s", "multi_vector_heading_walk_rad_sqrt_s",
          "multi_vector_initial_std_rad",      "multi_vector_acc_noise_m_s2",
          "multi_vector_mag_noise_rad",        "multi_vector_axis_noise_rad",
          "multi_vector_mag_norm_tolerance",   "multi_vector_mag_dip_tolerance_rad",
          "multi_vector_robust_scale",         "multi_vector_observability_window_s"};
}

}  // namespace

void MultiVectorParams::Validate() const {
  methods::RequirePositive("RfuParams.multi_vector.tilt_walk_rad_sqrt_s", tilt_walk_rad_sqrt_s);
  methods::RequirePositive("RfuParams.multi_vector.heading_walk_rad_sqrt_s",
                           heading_walk_rad_sqrt_s);
  methods::RequirePositive("RfuParams.multi_vector.initial_std_rad", initial_std_rad);
  methods::RequirePositive("RfuParams.multi_vector.acc_noise_m_s2", acc_noise_m_s2);
  methods::RequirePositive("RfuParams.multi_vector.mag_noise_rad", mag_noise_rad);
  methods::RequirePositive("RfuParams.multi_vector.mag_norm_tolerance", mag_norm_tolerance);
  methods::RequirePositive("RfuParams.multi_vector.mag_dip_tolerance_rad", mag_dip_tolerance_rad);
  methods::RequirePositive("RfuParams.multi_vector.robust_scale", robust_scale);
  methods::RequirePositive("RfuParams.multi_vector.observability_window_s", observability_window_s);
  if (!(axis_noise_rad >= 0.0) || !std::isfinite(axis_noise_rad)) {
    throw std::invalid_argument("RfuParams.multi_vector.axis_noise_rad = " +
                                std::to_string(axis_noise_rad) + ": must be >= 0 (0: not used)");
  }
}

MultiVectorMethod::MultiVectorMethod(const RfuContext& context, MultiVectorParams params,
                                     bool use_magnetometer)
    : j1_S1_(context.j1_S1.normalized()),
      j2_S2_(context.j2_S2.normalized()),
      use_axis_(context.hinge && params.axis_noise_rad > 0.0 && j1_S1_.allFinite() &&
                j2_S2_.allFinite()),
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
    st.P = Mat3::Identity() * (p_.initial_std_rad * p_.initial_std_rad);
  } else {
    const double dt = s.t_s - st.t_prev_s;
    if (dt > 0.0 && std::isfinite(dt)) {
      const double tilt = p_.tilt_walk_rad_sqrt_s * p_.tilt_walk_rad_sqrt_s * dt;
      st.P(0, 0) += tilt;
      st.P(1, 1) += tilt;
      st.P(2, 2) += p_.heading_walk_rad_sqrt_s * p_.heading_walk_rad_sqrt_s * dt;
      st.info *= std::exp(-dt / p_.observability_window_s);
    }
  }
  st.t_prev_s = s.t_s;
  if (!st.filtering) {
    // The first observability_window_s: a weighted Wahba fit of every observation so far and
    // the prior (the filter's linearisation would freeze in a large first error); a direction
    // they do not span stays at the prior's identity. Then the filter starts from it, with the
    // information the window gathered.
    auto add = [&](const Vec3& a, const Vec3& b, double w) {
      if (!(w > 0.0)) return;
      st.B.noalias() += w * a * b.transpose();
      st.Bbb.noalias() += w * b * b.transpose();
    };
    add(o.a_acc, o.b_acc, o.w_acc);
    add(o.a_axis, o.b_axis, o.w_axis);
    add(o.a_mag, o.b_mag, o.w_mag);
    // The prior (identity, sigma initial_std_rad) as three unit vectors of weight 1 / (2 sigma^2):
    // their Hessian, 2 w I, is the prior's information.
    const double hold = 0.5 / (p_.initial_std_rad * p_.initial_std_rad);
    st.q_E1E2 = RotationFromProfile(st.B + hold * Mat3::Identity(), st.q_E1E2);
    if (s.t_s - st.t_first_s >= p_.observability_window_s) {
      const Mat3 R = st.q_E1E2.toRotationMatrix();
      Mat3 info = -R * st.Bbb * R.transpose();
      info.diagonal().array() += st.Bbb.trace();
      st.info = info;
      st.P = (st.P.inverse() + info).inverse();
      st.P = 0.5 * (st.P + st.P.transpose()).eval();
      st.filtering = true;
    }
  } else {
    // The accelerations and the axis first, then the field judged against what they say.
    Pair inertial[2];
    int n = 0;
    if (o.w_acc > 0.0) inertial[n++] = {&o.a_acc, &o.b_acc, o.w_acc, p_.acc_noise_m_s2};
    if (o.w_axis > 0.0) inertial[n++] = {&o.a_axis, &o.b_axis, o.w_axis, p_.axis_noise_rad};
    Correct(inertial, n, p_, &st.q_E1E2, &st.P, &st.info);
    if (o.w_mag > 0.0) {
      const Pair field{&o.a_mag, &o.b_mag, o.w_mag, p_.mag_noise_rad};
      Correct(&field, 1, p_, &st.q_E1E2, &st.P, &st.info);
    }
  }
  if (s.t_s - st.t_first_s >= p_.observability_window_s && !ObservesEveryAxis(st.info))
    st.degenerate = true;
  return st.q_E1E2;
}

RfuResult MultiVectorSmooth(const PairData& d, const MultiVectorParams& params,
                            bool use_magnetometer) {
  d.Validate();
  const RfuContext context{d.j1_S1, d.j2_S2, d.together, d.hinge};
  MultiVectorMethod forward(context, params, use_magnetometer);
  MultiVectorMethod backward(context, params, use_magnetometer);
  const std::size_t n = d.t_s.size();
  RfuResult r;
  r.q_E1E2.resize(n);
  std::vector<MultiVectorObservations> obs(n);
  std::vector<Mat3> P_forward(n);
  auto sample = [&](std::size_t i, double t) {
    return PairSample{t,         d.q_E1S1[i], d.q_E2S2[i],  d.gyr1[i],   d.gyr2[i],
                      d.acc1[i], d.acc2[i],   d.mag1_uT[i], d.mag2_uT[i]};
  };
  for (std::size_t i = 0; i < n; ++i) {
    const PairSample s = sample(i, d.t_s[i]);
    obs[i] = forward.Observe(s);
    r.q_E1E2[i] = forward.Update(s, obs[i]);
    P_forward[i] = forward.state().P;
  }
  r.status = forward.status();
  // Backwards in time (t -> -t, so that the steps stay positive), each sample's backward estimate
  // from the samples after it and itself, fused with the forward one by their information:
  // d = (I_f + I_b)^-1 I_b log(q_b q_f*), q = exp(d) q_f.
  for (std::size_t k = n; k-- > 0;) {
    const Quat q_b = backward.Update(sample(k, -d.t_s[k]), obs[k]);
    const Quat& q_f = r.q_E1E2[k];
    const Mat3 I_f = P_forward[k].inverse(), I_b = backward.state().P.inverse();
    const Vec3 d_fb =
        RotationVector(methods::SameHemisphere(q_b * q_f.conjugate(), Quat::Identity()));
    const Vec3 step = (I_f + I_b).ldlt().solve(I_b * d_fb);
    const double angle = step.norm();
    if (angle > 0.0) r.q_E1E2[k] = (QuatFromRotationVector(step) * q_f).normalized();
  }
  return r;
}

RfuMethodInfo MultiVectorMethodInfo() {
  RfuMethodInfo m;
  m.name = "multi_vector";
  m.summary =
      "rfulab's own: a Kalman filter on the correction from every shared vector (joint-centre "
      "specific force, consistent field, optionally the hinge axis), robust weights, causal";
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
      "rfulab's own: multi_vector run forwards and backwards over the whole trial, fused by "
      "information (offline)";
  m.causal = false;  // the stream is multi_vector itself, the causal version
  m.batch = [](const PairData& d, const RfuParams& p) {
    return MultiVectorSmooth(AtJointCentre(d), p.multi_vector, p.use_magnetometer);
  };
  return m;
}

}  // namespace rfu
