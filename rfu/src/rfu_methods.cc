#include "rfu/rfu_methods.h"

#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/units.h"

namespace rfu {
namespace {

Quat SameHemisphere(const Quat& q, const Quat& ref) {
  return q.coeffs().dot(ref.coeffs()) < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// Causal low-pass on the rotation group: q_s <- slerp(q_s, q, 1 - exp(-dt/tau)).
std::vector<Quat> Smooth(const std::vector<Quat>& q, const std::vector<double>& t, double tau) {
  std::vector<Quat> out(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (i == 0) {
      out[i] = q[i];
      continue;
    }
    const double f = 1.0 - std::exp(-(t[i] - t[i - 1]) / tau);
    out[i] = out[i - 1].slerp(f, SameHemisphere(q[i], out[i - 1])).normalized();
  }
  return out;
}

std::vector<std::size_t> IndicesIn(const std::vector<double>& t, const Interval& iv) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= iv.t_start_s && t[i] <= iv.t_end_s) out.push_back(i);
  }
  return out;
}

// static (Favre et al. 2008): while both segments rotate together their angular rates agree, and (a
// slow movement) both accelerometers measure gravity. A single-axis movement fixes only two of the
// three degrees of freedom through the rates; gravity fixes the rotation about the movement's axis.
// Directions are compared as unit vectors. Rate pairs are used only where the premise holds: both
// segments rotate (above kTogetherMinRate) at rates of similar size (within kTogetherRateRatio),
// weighted by the smaller rate relative to the largest such (slow samples are noisy). A segment
// that stays still during the movement (the pelvis while the hip abducts) gives no rate pairs: the
// heading about gravity is then unobservable, the result is the gravity-only shortest arc (no
// rotation about the vertical) and *ok is false.
constexpr double kTogetherMinRate = 0.3;    // [rad/s]
constexpr double kTogetherRateRatio = 0.7;  // min(|w1|, |w2|) / max(|w1|, |w2|) at least this
constexpr std::size_t kTogetherMinSamples = 10;

Quat RateWahba(const PairData& d, const Interval& iv, bool* ok) {
  std::vector<Vec3> a, b, ga, gb;
  std::vector<double> w;
  const auto idx = IndicesIn(d.t_s, iv);
  std::vector<std::size_t> together;
  double max_rate = 0.0;
  for (const std::size_t i : idx) {
    const double n1 = d.gyr1[i].norm(), n2 = d.gyr2[i].norm();
    if (!std::isfinite(n1) || !std::isfinite(n2)) continue;
    const double lo = std::min(n1, n2), hi = std::max(n1, n2);
    if (lo >= kTogetherMinRate && lo >= kTogetherRateRatio * hi) {
      together.push_back(i);
      max_rate = std::max(max_rate, lo);
    }
  }
  for (const std::size_t i : idx) {
    const Vec3 g1 = d.q_E1S1[i] * d.acc1[i], g2 = d.q_E2S2[i] * d.acc2[i];
    if (g1.allFinite() && g2.allFinite() && g1.norm() > 1e-9 && g2.norm() > 1e-9) {
      ga.push_back(g1.normalized());
      gb.push_back(g2.normalized());
    }
  }
  if (together.size() < kTogetherMinSamples) {
    *ok = false;
    Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero();
    for (std::size_t k = 0; k < ga.size(); ++k) m1 += ga[k], m2 += gb[k];
    ArcStatus st;
    const Quat q = ShortestArc(m2, m1, &st);
    return st == ArcStatus::kOk ? q : Quat::Identity();
  }
  for (const std::size_t i : together) {
    const Vec3 r1 = d.q_E1S1[i] * d.gyr1[i], r2 = d.q_E2S2[i] * d.gyr2[i];
    a.push_back(r1.normalized());
    b.push_back(r2.normalized());
    w.push_back(std::min(r1.norm(), r2.norm()) / max_rate);
  }
  a.insert(a.end(), ga.begin(), ga.end());
  b.insert(b.end(), gb.begin(), gb.end());
  w.insert(w.end(), ga.size(), 1.0);
  return WahbaSolve(a, b, w, ok);
}

// Heading (about E1's vertical) that turns b onto a in the horizontal plane, weighted least
// squares: the sums over the window of each pair's terms s = (b x a)_z, c = b . a, w = |a| |b|
// (horizontal parts), computed once per sample when it enters the window; delta = atan2(S, C),
// rating in [0, 1] = hypot(S, C) / W, the resultant length of the weighted unit angle vectors.
void HeadingTerms(const Vec3& a, const Vec3& b, double* s, double* c, double* w) {
  const Eigen::Vector2d ah = a.head<2>(), bh = b.head<2>();
  *w = ah.norm() * bh.norm();
  *s = bh.x() * ah.y() - bh.y() * ah.x();  // (b x a)_z
  *c = bh.dot(ah);
}

struct YiCost {
  YiCost(const Quat& q_acc, const Quat& q_mag, const Vec3& axis1_E1, const Vec3& axis2_E2)
      : qa(q_acc), qm(q_mag), a1(axis1_E1), a2(axis2_E2) {}
  template <typename T>
  bool operator()(const T* const lambda, T* r) const {
    const T l = lambda[0];
    const T w = l * T(qm.w()) + (T(1) - l) * T(qa.w());
    const T x = l * T(qm.x()) + (T(1) - l) * T(qa.x());
    const T y = l * T(qm.y()) + (T(1) - l) * T(qa.y());
    const T z = l * T(qm.z()) + (T(1) - l) * T(qa.z());
    const T n = sqrt(w * w + x * x + y * y + z * z);
    const T qw = w / n, qx = x / n, qy = y / n, qz = z / n;
    // v' = q v q*: v + 2 qw (u x v) + 2 u x (u x v)
    const T v[3] = {T(a2.x()), T(a2.y()), T(a2.z())};
    const T c1[3] = {qy * v[2] - qz * v[1], qz * v[0] - qx * v[2], qx * v[1] - qy * v[0]};
    const T c2[3] = {qy * c1[2] - qz * c1[1], qz * c1[0] - qx * c1[2], qx * c1[1] - qy * c1[0]};
    for (int k = 0; k < 3; ++k) r[k] = T(a1[k]) - (v[k] + T(2) * qw * c1[k] + T(2) * c2[k]);
    return true;
  }
  Quat qa, qm;
  Vec3 a1, a2;
};

// Every sample of the yi2021 window as one cost: residuals 3k..3k+2 are sample k's YiCost.
struct YiWindowCost {
  std::vector<YiCost> terms;
  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    for (std::size_t k = 0; k < terms.size(); ++k) terms[k](params[0], r + 3 * k);
    return true;
  }
};

}  // namespace

void PairData::Validate() const {
  const std::size_t n = t_s.size();
  auto check = [n](const char* name, std::size_t m) {
    if (m != n) {
      throw std::invalid_argument(std::string("PairData.") + name + ": " + std::to_string(m) +
                                  " samples, t_s has " + std::to_string(n));
    }
  };
  check("q_E1S1", q_E1S1.size());
  check("q_E2S2", q_E2S2.size());
  check("gyr1", gyr1.size());
  check("gyr2", gyr2.size());
  check("acc1", acc1.size());
  check("acc2", acc2.size());
  check("mag1_uT", mag1_uT.size());
  check("mag2_uT", mag2_uT.size());
}

void RfuParams::Validate() const {
  auto positive = [](const char* f, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("RfuParams.") + f + " = " + std::to_string(v) +
                                  ": must be > 0");
  };
  positive("smoothing_time_s", smoothing_time_s);
  positive("joint_axis_min_rate_rad_s", joint_axis_min_rate_rad_s);
  positive("heading_window_s", heading_window_s);
  positive("heading_time_constant_s", heading_time_constant_s);
  if (!(fixed_weight >= 0.0 && fixed_weight <= 1.0))
    throw std::invalid_argument("RfuParams.fixed_weight = " + std::to_string(fixed_weight) +
                                ": must be in [0, 1]");
  if (!(yi_initial_weight >= 0.0 && yi_initial_weight <= 1.0))
    throw std::invalid_argument("RfuParams.yi_initial_weight = " +
                                std::to_string(yi_initial_weight) + ": must be in [0, 1]");
  if (!(yi_smoothing_time_s >= 0.0) || !std::isfinite(yi_smoothing_time_s))
    throw std::invalid_argument("RfuParams.yi_smoothing_time_s = " +
                                std::to_string(yi_smoothing_time_s) + ": must be >= 0");
  if (yi_window < 2)
    throw std::invalid_argument("RfuParams.yi_window = " + std::to_string(yi_window) +
                                ": must be >= 2");
  if (gravity_acc_source != "joint_centre" && gravity_acc_source != "raw") {
    throw std::invalid_argument("RfuParams.gravity_acc_source = '" + gravity_acc_source +
                                "': must be joint_centre or raw");
  }
  if (yi_interval < 1)
    throw std::invalid_argument("RfuParams.yi_interval = " + std::to_string(yi_interval) +
                                ": must be >= 1");
}

RfuStream::RfuStream(std::string method, const Vec3& j1_S1, const Vec3& j2_S2, RfuParams params,
                     std::vector<Interval> together)
    : method_(std::move(method)),
      j1_(j1_S1.normalized()),
      j2_(j2_S2.normalized()),
      p_(params),
      together_(std::move(together)),
      lambda_(params.yi_initial_weight) {
  p_.Validate();
  const auto names = RfuMethodNames();
  if (std::find(names.begin(), names.end(), method_) == names.end()) {
    throw std::invalid_argument("unknown RFU method '" + method_ + "'");
  }
  if ((method_ == "static" || method_ == "linear") && together_.empty())
    status_ = RfuStatus::kNoCalibration;
  if (method_ == "linear" && together_.size() == 1) status_ = RfuStatus::kOneCalibration;
  // 6D orientations: the methods that fuse the field use gravity alone (q_acc, weight 0) and say
  // so.
  yi_ = method_ == "yi2021" || method_ == "yi2021_jc";
  if (!p_.use_magnetometer && (method_ == "fixed_fusion" || yi_)) {
    status_ = RfuStatus::kNoMagnetometer;
    lambda_ = 0.0;
  }
}

Quat RfuStream::Update(const PairSample& s) {
  const double dt = first_ ? 0.0 : s.t_s - t_prev_;
  const bool was_first = first_;
  first_ = false;
  t_prev_ = s.t_s;
  if (method_ == "none") return q_;
  const Vec3 a1 = s.q_E1S1 * j1_, a2 = s.q_E2S2 * j2_;
  // Pointwise arcs; a zero, non-finite or antiparallel pair is unobservable: the last good arc is
  // held (identity before the first good one). A magnetometer without a new sample (NaN: one
  // sampled at a lower rate) is not unobservable, only not yet updated: its last arc is held
  // without marking the result degenerate; without the magnetometer (6D) it is never used.
  ArcStatus st_acc, st_mag = ArcStatus::kOk;
  const Quat arc_acc = ShortestArc(s.q_E2S2 * s.acc2, s.q_E1S1 * s.acc1, &st_acc);
  if (st_acc == ArcStatus::kOk) last_acc_ = arc_acc;
  if (p_.use_magnetometer && s.mag1_uT.allFinite() && s.mag2_uT.allFinite()) {
    const Quat arc_mag = ShortestArc(s.q_E2S2 * s.mag2_uT, s.q_E1S1 * s.mag1_uT, &st_mag);
    if (st_mag == ArcStatus::kOk) last_mag_ = arc_mag;
  }
  const Quat q_acc = last_acc_, q_mag = last_mag_;
  const bool vec_degenerate = st_acc != ArcStatus::kOk || st_mag != ArcStatus::kOk;
  if (method_ == "gravity") {
    if (st_acc != ArcStatus::kOk) MarkDegenerate();
    q_ = was_first ? q_acc
                   : q_.slerp(1.0 - std::exp(-dt / p_.smoothing_time_s), SameHemisphere(q_acc, q_))
                         .normalized();
    return q_;
  }
  if (method_ == "fixed_fusion") {
    if (vec_degenerate) MarkDegenerate();
    q_ = p_.use_magnetometer ? FuseCorrections(q_acc, q_mag, p_.fixed_weight) : q_acc;
    return q_;
  }
  if (method_ == "heading") {
    Buffered entry{s.t_s, q_acc, q_mag, a1, a2};
    HeadingTerms(a1, a2, &entry.heading_s, &entry.heading_c, &entry.heading_w);
    window_.push_back(entry);
    while (!window_.empty() && window_.front().t < s.t_s - p_.heading_window_s) window_.pop_front();
    double hs = 0.0, hc = 0.0, wsum = 0.0;
    for (const auto& w : window_) {
      hs += w.heading_s;
      hc += w.heading_c;
      wsum += w.heading_w;
    }
    const double delta = std::atan2(hs, hc);
    const double rating = wsum > 1e-12 ? std::hypot(hs, hc) / wsum : 0.0;
    if (rating > 0.1) {
      if (!have_delta_) {
        delta_f_ = delta;
        have_delta_ = true;
      } else {
        delta_f_ +=
            rating * (1.0 - std::exp(-dt / p_.heading_time_constant_s)) * WrapPi(delta - delta_f_);
      }
    } else {
      MarkDegenerate();  // a (nearly) vertical joint axis: the heading offset is held
    }
    q_ = QuatFromAxisAngle(Vec3::UnitZ(), delta_f_);
    return q_;
  }
  if (yi_) {
    if (vec_degenerate) MarkDegenerate();
    // Coefficients fitted on the last N samples are used for the following interval I_n (Fig. 9);
    // in 6D the weight stays 0 (gravity alone).
    const auto N = static_cast<std::size_t>(p_.yi_window),
               I = static_cast<std::size_t>(p_.yi_interval);
    if (p_.use_magnetometer && count_ >= N && (count_ - N) % I == 0 && !window_.empty()) {
      double x = lambda_;
      ceres::Problem problem;
      auto* window_cost =
          new YiWindowCost;  // one residual block for the window: Ceres's per-block overhead once
      window_cost->terms.reserve(window_.size());
      for (const auto& w : window_)
        window_cost->terms.emplace_back(w.q_acc, SameHemisphere(w.q_mag, w.q_acc), w.a1, w.a2);
      auto* cost = new ceres::DynamicAutoDiffCostFunction<YiWindowCost, 4>(window_cost);
      cost->AddParameterBlock(1);
      cost->SetNumResiduals(static_cast<int>(3 * window_.size()));
      problem.AddResidualBlock(cost, nullptr, &x);
      problem.SetParameterLowerBound(&x, 0, 0.0);
      problem.SetParameterUpperBound(&x, 0, 1.0);
      ceres::Solver::Options opts;
      opts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
      opts.linear_solver_type = ceres::DENSE_QR;
      opts.max_num_iterations = 50;
      opts.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(opts, &problem, &summary);
      if (std::isfinite(x)) lambda_ = std::clamp(x, 0.0, 1.0);
    }
    if (!vec_degenerate) {  // unobservable samples stay out of the fit window
      window_.push_back({s.t_s, q_acc, q_mag, a1, a2});
      if (window_.size() > N) window_.pop_front();
    }
    ++count_;
    const Quat q_corr = FuseCorrections(q_acc, q_mag, lambda_);
    q_ = was_first || p_.yi_smoothing_time_s == 0.0
             ? q_corr
             : q_.slerp(1.0 - std::exp(-dt / p_.yi_smoothing_time_s), SameHemisphere(q_corr, q_))
                   .normalized();
    return q_;
  }
  if (method_ == "joint_axis") {
    const double hinge_rate = s.gyr2.dot(j2_) - s.gyr1.dot(j1_);
    ArcStatus st;
    const Quat arc = ShortestArc(a2, a1, &st);
    if (std::isfinite(hinge_rate) && std::abs(hinge_rate) >= p_.joint_axis_min_rate_rad_s &&
        st == ArcStatus::kOk) {
      q_ = was_first || !have_delta_
               ? arc
               : q_.slerp(1.0 - std::exp(-dt / p_.smoothing_time_s), SameHemisphere(arc, q_))
                     .normalized();
      have_delta_ = true;
    }
    return q_;
  }
  // static, linear: buffer the calibration movement; when it ends, solve and hold.
  if (next_interval_ < together_.size()) {
    const Interval& iv = together_[next_interval_];
    if (s.t_s >= iv.t_start_s && s.t_s <= iv.t_end_s) calib_.push_back(s);
    const bool last = next_interval_ + 1 == together_.size();
    if (s.t_s > iv.t_end_s && (next_interval_ == 0 || (method_ == "linear" && last))) {
      PairData d;
      for (const auto& c : calib_) {
        d.t_s.push_back(c.t_s);
        d.q_E1S1.push_back(c.q_E1S1);
        d.q_E2S2.push_back(c.q_E2S2);
        d.gyr1.push_back(c.gyr1);
        d.gyr2.push_back(c.gyr2);
        d.acc1.push_back(c.acc1);
        d.acc2.push_back(c.acc2);
        d.mag1_uT.push_back(c.mag1_uT);
        d.mag2_uT.push_back(c.mag2_uT);
      }
      bool ok = true;
      q_ = RateWahba(d, iv, &ok);
      if (!ok) status_ = RfuStatus::kDegenerate;
      calib_.clear();
      next_interval_ = method_ == "linear" && !last ? together_.size() - 1 : together_.size();
    } else if (s.t_s > iv.t_end_s) {
      calib_.clear();
      ++next_interval_;
    }
  }
  return q_;
}

std::vector<std::string> RfuMethodNames() {
  return {"none",         "static",  "linear", "joint_axis", "gravity",
          "fixed_fusion", "heading", "yi2021", "yi2021_jc"};
}

Quat WahbaSolve(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                const std::vector<double>& w, bool* rank_ok) {
  Mat3 B = Mat3::Zero();
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const double wi = i < w.size() ? w[i] : 1.0;
    if (a[i].allFinite() && b[i].allFinite()) B += wi * a[i] * b[i].transpose();
  }
  const Eigen::JacobiSVD<Mat3> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (rank_ok) *rank_ok = s(0) > 0.0 && s(1) > 1e-6 * s(0);
  if (!(s(0) > 0.0)) return Quat::Identity();
  Mat3 M = Mat3::Identity();
  M(2, 2) = (svd.matrixU().determinant() * svd.matrixV().determinant()) < 0 ? -1.0 : 1.0;
  return QuatFromMatrix(svd.matrixU() * M * svd.matrixV().transpose());
}

Quat FuseCorrections(const Quat& q_acc, const Quat& q_mag, double lambda) {
  const Quat m = SameHemisphere(q_mag, q_acc);
  Quat q;
  q.coeffs() = lambda * m.coeffs() + (1.0 - lambda) * q_acc.coeffs();
  const double n = q.norm();
  return n > 1e-12 ? Quat(q.coeffs() / n)
                   : q_acc;  // |q| >= 1/sqrt(2) after the hemisphere alignment; a guard only
}

Quat IdealCorrection(const Quat& q_E1S1, const Quat& q_WS1, const Quat& q_WS2, const Quat& q_E2S2) {
  return (q_E1S1 * q_WS1.conjugate() * q_WS2 * q_E2S2.conjugate()).normalized();
}

bool UsesJointCentre(std::string_view method, const RfuParams& p) {
  return method == "yi2021_jc" || (method == "gravity" && p.gravity_acc_source == "joint_centre");
}

namespace {
double MeanStep(const PairData& d) {
  return (d.t_s.back() - d.t_s.front()) / static_cast<double>(d.t_s.size() - 1);
}
}  // namespace

JointCenterResult PairJointCenter(const PairData& d) {
  d.Validate();
  if (d.t_s.size() < 3) return {};
  const double dt = MeanStep(d);
  return EstimateJointCenter(d.acc1, d.gyr1, AngularAcceleration(d.gyr1, dt), d.acc2, d.gyr2,
                             AngularAcceleration(d.gyr2, dt));
}

PairData AtJointCentre(const PairData& d) {
  d.Validate();
  const std::size_t n = d.t_s.size();
  if (n < 3) return d;
  Vec3 r1 = Vec3::Zero(), r2 = Vec3::Zero();
  if (d.r1_S1 && d.r2_S2) {
    r1 = *d.r1_S1;
    r2 = *d.r2_S2;
  } else {
    const JointCenterResult c = PairJointCenter(d);
    if (c.status == JointCenterStatus::kTooFewSamples) return d;
    r1 = c.r1_S1;
    r2 = c.r2_S2;
  }
  const double dt = MeanStep(d);
  const std::vector<Vec3> dw1 = AngularAcceleration(d.gyr1, dt);
  const std::vector<Vec3> dw2 = AngularAcceleration(d.gyr2, dt);
  PairData out = d;
  out.r1_S1 = r1;
  out.r2_S2 = r2;
  for (std::size_t i = 0; i < n; ++i) {
    out.acc1[i] = SpecificForceAt(d.acc1[i], d.gyr1[i], dw1[i], r1);
    out.acc2[i] = SpecificForceAt(d.acc2[i], d.gyr2[i], dw2[i], r2);
  }
  return out;
}

RfuResult EstimateCorrection(std::string_view method, const PairData& d, const RfuParams& p) {
  d.Validate();
  p.Validate();
  const auto names = RfuMethodNames();
  if (std::find(names.begin(), names.end(), method) == names.end()) {
    std::string known;
    for (const auto& m : names) known += (known.empty() ? "" : ", ") + m;
    throw std::invalid_argument("unknown RFU method '" + std::string(method) +
                                "' (known: " + known + ")");
  }
  const std::size_t n = d.t_s.size();
  RfuResult r;
  r.q_E1E2.assign(n, Quat::Identity());
  if (n == 0) return r;
  if (method == "none") return r;

  if (method == "static" || method == "linear") {
    if (d.together.empty()) {
      r.status = RfuStatus::kNoCalibration;
      return r;
    }
    bool ok1 = true, ok2 = true;
    const Quat q1 = RateWahba(d, d.together.front(), &ok1);
    if (method == "static" || d.together.size() < 2) {
      r.q_E1E2.assign(n, q1);
      r.status = !ok1 ? RfuStatus::kDegenerate
                      : (method == "linear" ? RfuStatus::kOneCalibration : RfuStatus::kOk);
      return r;
    }
    Quat q2 = SameHemisphere(RateWahba(d, d.together.back(), &ok2), q1);
    // A failed calibration (no samples, no rotation) must not pull the interpolation: use the other
    // one.
    if (!ok2 && ok1) q2 = q1;
    Quat q1_used = q1;
    if (!ok1 && ok2) q1_used = q2;
    // Each calibration's correction holds at its movement; between the end of the first and the
    // start of the last the correction is interpolated (slerp, linear in time), outside it is held.
    const double m1 = d.together.front().t_end_s, m2 = d.together.back().t_start_s;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = m2 > m1 ? std::clamp((d.t_s[i] - m1) / (m2 - m1), 0.0, 1.0) : 0.0;
      r.q_E1E2[i] = q1_used.slerp(u, q2).normalized();
    }
    if (!ok1 || !ok2) r.status = RfuStatus::kDegenerate;
    return r;
  }

  // Joint axis and vector directions in each estimate's frame.
  std::vector<Vec3> ax1(n), ax2(n);
  for (std::size_t i = 0; i < n; ++i) {
    ax1[i] = d.q_E1S1[i] * d.j1_S1.normalized();
    ax2[i] = d.q_E2S2[i] * d.j2_S2.normalized();
  }

  if (method == "joint_axis") {
    // After Vitali et al. 2017: the joint axis seen from both estimates must coincide, j1_E1 =
    // q_E1E2 j2_E2. Pointwise shortest arc where the hinge assumption holds (the joint rotates: the
    // hinge rate above joint_axis_min_rate_rad_s), slerp-interpolated (held at the ends) elsewhere,
    // then low-passed like gravity.
    std::vector<std::size_t> good;
    std::vector<Quat> arc;
    for (std::size_t i = 0; i < n; ++i) {
      // The hinge rate, frame-free: the difference of the two rates' components along each sensor's
      // axis.
      const double hinge_rate =
          d.gyr2[i].dot(d.j2_S2.normalized()) - d.gyr1[i].dot(d.j1_S1.normalized());
      if (!std::isfinite(hinge_rate) || !(std::abs(hinge_rate) >= p.joint_axis_min_rate_rad_s))
        continue;
      ArcStatus st;
      const Quat q = ShortestArc(ax2[i], ax1[i], &st);
      if (st != ArcStatus::kOk) continue;
      good.push_back(i);
      arc.push_back(arc.empty() ? q : SameHemisphere(q, arc.back()));
    }
    if (good.empty()) {
      r.status = RfuStatus::kDegenerate;
      return r;
    }
    std::vector<Quat> filled(n);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      while (k + 1 < good.size() && good[k + 1] <= i) ++k;
      if (i <= good.front())
        filled[i] = arc.front();
      else if (k + 1 >= good.size())
        filled[i] = arc.back();
      else {
        const double u = (d.t_s[i] - d.t_s[good[k]]) / (d.t_s[good[k + 1]] - d.t_s[good[k]]);
        filled[i] = arc[k].slerp(u, arc[k + 1]).normalized();
      }
    }
    r.q_E1E2 = Smooth(filled, d.t_s, p.smoothing_time_s);
    return r;
  }

  const bool yi = method == "yi2021" || method == "yi2021_jc";
  if (method == "gravity" || method == "fixed_fusion" || method == "heading" || yi) {
    const bool at_centre = UsesJointCentre(method, p);
    const PairData moved = at_centre ? AtJointCentre(d) : PairData();
    const PairData& in = at_centre ? moved : d;
    RfuStream stream(std::string(method), in.j1_S1, in.j2_S2, p, in.together);
    if (yi) r.weight.assign(n, p.yi_initial_weight);
    for (std::size_t i = 0; i < n; ++i) {
      r.q_E1E2[i] = stream.Update({in.t_s[i], in.q_E1S1[i], in.q_E2S2[i], in.gyr1[i], in.gyr2[i],
                                   in.acc1[i], in.acc2[i], in.mag1_uT[i], in.mag2_uT[i]});
      if (yi) r.weight[i] = stream.weight();
    }
    if (stream.status() != RfuStatus::kOk) r.status = stream.status();
    return r;
  }
  std::string known;
  for (const auto& m : RfuMethodNames()) known += (known.empty() ? "" : ", ") + m;
  throw std::invalid_argument("unknown RFU method '" + std::string(method) + "' (known: " + known +
                              ")");
}

}  // namespace rfu
