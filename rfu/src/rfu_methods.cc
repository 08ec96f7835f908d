#include "rfu/rfu_methods.h"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

#include "methods/common.h"

namespace rfu {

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

RfuStream::RfuStream(std::string method, const Vec3& j1_S1, const Vec3& j2_S2, RfuParams params,
                     std::vector<Interval> together) {
  params.Validate();
  method_ = FindRfuMethod(method).make({j1_S1, j2_S2, std::move(together)}, params);
}

std::vector<std::string> RfuMethodNames() {
  std::vector<std::string> names;
  for (const RfuMethodInfo& m : RfuMethods()) names.push_back(m.name);
  return names;
}

Quat WahbaSolve(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                const std::vector<double>& w, bool* rank_ok) {
  Mat3 B = Mat3::Zero();
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const double wi = i < w.size() ? w[i] : 1.0;
    if (a[i].allFinite() && b[i].allFinite()) B += wi * a[i] * b[i].transpose();
  }
  return RotationFromProfile(B, rank_ok);
}

namespace {

// The orthogonal polar factor of B (det B > 0) by Newton's iteration X <- (g X + X^-T / g) / 2,
// with Higham's scaling g = sqrt(|X^-1|_F / |X|_F) until the steps are small, then unscaled;
// false where it did not converge (the caller falls back to the SVD).
bool PolarFactor(const Mat3& B, Mat3* R) {
  // Scaled Newton takes about six steps for condition numbers up to 1e6 (the caller's bound); far
  // more means something is wrong and the SVD decides.
  constexpr int kMaxSteps = 50;
  // Below this step (Frobenius) the iterate is near orthogonal and scaling no longer helps.
  constexpr double kUnscaledBelow = 1e-3;
  // Below this step, one more (quadratic) step takes the error to rounding: (1e-9)^2 << 1e-16.
  constexpr double kConvergedBelow = 1e-9;
  Mat3 X = B;
  bool scaled = true;
  for (int k = 0; k < kMaxSteps; ++k) {
    const Mat3 Y = X.inverse().transpose();
    const double g = scaled ? std::sqrt(Y.norm() / X.norm()) : 1.0;
    const Mat3 next = 0.5 * (g * X + Y / g);
    const double step = (next - X).norm();
    X = next;
    if (step < kUnscaledBelow) scaled = false;
    if (step < kConvergedBelow) {
      // Convergence is quadratic: one more step takes it to rounding.
      *R = 0.5 * (X + Mat3(X.inverse().transpose()));
      return R->allFinite();
    }
  }
  return false;
}

}  // namespace

Quat RotationFromProfile(const Mat3& B, bool* rank_ok) {
  const double f = B.norm();
  Mat3 R;
  // det B = s0 s1 s2 <= s0^2 s1 and s0 <= |B|_F, so here s1 > 1e-6 s0: rank_ok.
  if (B.allFinite() && f > 0.0 && B.determinant() > 1e-6 * f * f * f && PolarFactor(B, &R)) {
    if (rank_ok) *rank_ok = true;
    return QuatFromMatrix(R);
  }
  const Eigen::JacobiSVD<Mat3> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (rank_ok) *rank_ok = s(0) > 0.0 && s(1) > 1e-6 * s(0);
  if (!(s(0) > 0.0) || !B.allFinite()) return Quat::Identity();
  Mat3 M = Mat3::Identity();
  M(2, 2) = (svd.matrixU().determinant() * svd.matrixV().determinant()) < 0 ? -1.0 : 1.0;
  return QuatFromMatrix(svd.matrixU() * M * svd.matrixV().transpose());
}

Quat FuseCorrections(const Quat& q_acc, const Quat& q_mag, double lambda) {
  const Quat m = methods::SameHemisphere(q_mag, q_acc);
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
  for (const RfuMethodInfo& m : RfuMethods()) {
    if (m.name == method) return m.uses_joint_centre != nullptr && m.uses_joint_centre(p);
  }
  return false;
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
  const RfuMethodInfo& info = FindRfuMethod(method);
  const std::size_t n = d.t_s.size();
  RfuResult r;
  r.q_E1E2.assign(n, Quat::Identity());
  if (n == 0) return r;
  if (info.batch) return info.batch(d, p);
  // A causal method: its stream over the series (on joint-centre accelerations where it uses them).
  const bool at_centre = info.uses_joint_centre != nullptr && info.uses_joint_centre(p);
  const PairData moved = at_centre ? AtJointCentre(d) : PairData();
  const PairData& in = at_centre ? moved : d;
  const std::unique_ptr<RfuMethod> stream =
      info.make({in.j1_S1, in.j2_S2, in.together, in.hinge}, p);
  const bool weighted = !std::isnan(stream->weight());
  if (weighted) r.weight.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    r.q_E1E2[i] = stream->Update({in.t_s[i], in.q_E1S1[i], in.q_E2S2[i], in.gyr1[i], in.gyr2[i],
                                  in.acc1[i], in.acc2[i], in.mag1_uT[i], in.mag2_uT[i]});
    if (weighted) r.weight[i] = stream->weight();
  }
  r.status = stream->status();
  return r;
}

}  // namespace rfu
