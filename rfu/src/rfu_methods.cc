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

// Newton's method on SO(3) for the rotation maximising tr(R^T B), from a nearby R (a windowed
// method's previous estimate): with R = R0 exp([d]x) and M = R0^T B,
// tr(R^T B) = tr(M) + d.g - d^T H d / 2 + O(|d|^3), g = vee(M - M^T), H = tr(M) I - sym(M), so
// d = H^-1 g; quadratic convergence. Accepted where H stays positive definite and the steps fall
// below 1e-8 within a few: then g = 0 and H > 0, the conditions only the maximising proper
// rotation meets (every other stationary point U diag(+-1) V^T has a negative pair sum of M's
// eigenvalues, i.e. an H that is not positive semidefinite). False otherwise (the caller solves
// from scratch).
bool MaximiseFrom(const Mat3& B, const Quat& hint, Quat* q_out) {
  // From a previous sample's estimate (steps of about 1e-4 rad) two steps reach 1e-8; far more
  // means a poor start.
  constexpr int kMaxSteps = 6;
  // A step below this leaves an error of its square (quadratic convergence): rounding [rad].
  constexpr double kConvergedBelow = 1e-8;
  Quat q = hint.normalized();
  for (int k = 0; k < kMaxSteps; ++k) {
    const Mat3 R = q.toRotationMatrix();
    const Mat3 M = R.transpose() * B;
    const Vec3 g(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
    const Mat3 H = M.trace() * Mat3::Identity() - 0.5 * (M + M.transpose());
    // d = H^-1 g by H = L D L^T, unrolled (H symmetric); a pivot that is not positive: H is not
    // positive definite.
    const double d0 = H(0, 0);
    if (!(d0 > 0.0)) return false;
    const double l10 = H(1, 0) / d0, l20 = H(2, 0) / d0;
    const double d1 = H(1, 1) - l10 * l10 * d0;
    if (!(d1 > 0.0)) return false;
    const double l21 = (H(2, 1) - l20 * l10 * d0) / d1;
    const double d2 = H(2, 2) - l20 * l20 * d0 - l21 * l21 * d1;
    if (!(d2 > 0.0)) return false;
    const double y0 = g.x(), y1 = g.y() - l10 * y0, y2 = g.z() - l20 * y0 - l21 * y1;
    Vec3 d;
    d.z() = y2 / d2;
    d.y() = y1 / d1 - l21 * d.z();
    d.x() = y0 / d0 - l10 * d.y() - l20 * d.z();
    if (!d.allFinite()) return false;
    // The step's rotation to first order (q (1, d / 2), normalised): the iteration's fixed point,
    // g = 0, does not depend on the retraction, only its speed does.
    const Quat step(1.0, 0.5 * d.x(), 0.5 * d.y(), 0.5 * d.z());
    q = (q * step).normalized();
    if (d.norm() < kConvergedBelow) {
      *q_out = q;
      return true;
    }
  }
  return false;
}

// q or -q, as QuatFromMatrix(R(q)) would return it (Eigen's conversion: w > 0 where tr R > 0, i.e.
// w^2 > 1/4, else the component of the largest diagonal element of R, the largest of |x|, |y|, |z|,
// positive), without building R: the sign a solve from scratch gives.
Quat SignAsFromMatrix(const Quat& q) {
  double lead = q.w();
  if (q.w() * q.w() <= 0.25) {
    lead = q.x();
    if (std::abs(q.y()) > std::abs(lead)) lead = q.y();
    if (std::abs(q.z()) > std::abs(lead)) lead = q.z();
  }
  return lead < 0.0 ? Quat(-q.coeffs()) : q;
}

}  // namespace

Quat RotationFromProfile(const Mat3& B, const Quat& hint, ProfileSolve* how) {
  Quat q;
  if (B.allFinite() && B.norm() > 0.0 && hint.coeffs().allFinite() && MaximiseFrom(B, hint, &q)) {
    if (how) *how = ProfileSolve::kHinted;
    return SignAsFromMatrix(q);
  }
  return RotationFromProfile(B, nullptr, how);
}

Quat RotationFromProfile(const Mat3& B, bool* rank_ok, ProfileSolve* how) {
  const double f = B.norm();
  Mat3 R;
  // det B = s0 s1 s2 <= s0^2 s1 and s0 <= |B|_F, so here s1 > 1e-6 s0: rank_ok.
  if (B.allFinite() && f > 0.0 && B.determinant() > 1e-6 * f * f * f && PolarFactor(B, &R)) {
    if (rank_ok) *rank_ok = true;
    if (how) *how = ProfileSolve::kPolar;
    return QuatFromMatrix(R);
  }
  // Near rank 2 (a strong pair of directions and a weak third, whose sign noise decides: a windowed
  // profile's usual case): with B = U S V^T and d = det(U V^T), the cofactor matrix is
  // cof B = d U diag(s1 s2, s0 s2, s0 s1) V^T (columns b1 x b2, b2 x b0, b0 x b1), so
  // X = B + cof(B) / |B|_F = U diag(s0 + d s1 s2 / f, s1 + d s0 s2 / f, s2 + d s0 s1 / f) V^T has
  // B's singular vectors and the signs (+, +, d) where s2 < s1 / sqrt(3): its orthogonal polar
  // factor, by the same Newton iteration, is U diag(1, 1, d) V^T, the SVD's proper rotation (to
  // rounding). Accepted where X is far from singular and proper (for d < 0 that is exactly the
  // signs (+, +, -): the first two are positive whatever s2 <= s1, so det X > 0 needs the third
  // negative), and, as a guard, where the result is the maximum: M = R^T B symmetric with
  // tr(M) I - M positive semidefinite, the second-order condition only the best proper rotation
  // meets. Otherwise the SVD.
  if (B.allFinite() && f > 0.0) {
    Mat3 cof;
    cof.col(0) = B.col(1).cross(B.col(2));
    cof.col(1) = B.col(2).cross(B.col(0));
    cof.col(2) = B.col(0).cross(B.col(1));
    const Mat3 X = B + cof / f;
    const double fx = X.norm();
    if (X.determinant() > 1e-6 * fx * fx * fx && PolarFactor(X, &R)) {
      bool best = B.determinant() >= 0.0;
      if (!best) {
        const Mat3 M = R.transpose() * B;
        const Mat3 N = M.trace() * Mat3::Identity() - 0.5 * (M + M.transpose());
        const double tol = -1e-12 * f;
        // Every principal minor of N non-negative (N positive semidefinite).
        best = N(0, 0) >= tol && N(1, 1) >= tol && N(2, 2) >= tol &&
               N(0, 0) * N(1, 1) - N(0, 1) * N(0, 1) >= tol * f &&
               N(0, 0) * N(2, 2) - N(0, 2) * N(0, 2) >= tol * f &&
               N(1, 1) * N(2, 2) - N(1, 2) * N(1, 2) >= tol * f && N.determinant() >= tol * f * f;
      }
      if (best) {
        // Its det test implies s1 > 1e-3 s0: rank_ok.
        if (rank_ok) *rank_ok = true;
        if (how) *how = ProfileSolve::kCofactor;
        return QuatFromMatrix(R);
      }
    }
  }
  if (how) *how = ProfileSolve::kSvd;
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
  return FitJointCenter(d.acc1, d.gyr1, d.acc2, d.gyr2, dt);
}

namespace {

// The pair's specific forces moved to the joint centre (the given one, else fitted); false where
// there are too few samples to fit it (the accelerations are then left as they are).
bool MoveToJointCentre(const PairData& d, std::vector<Vec3>* acc1, std::vector<Vec3>* acc2,
                       Vec3* r1_out, Vec3* r2_out) {
  const std::size_t n = d.t_s.size();
  *acc1 = d.acc1;
  *acc2 = d.acc2;
  if (n < 3) return false;
  // The angular accelerations once, for the fit (where the centre is not given) and the move.
  const double dt = MeanStep(d);
  const std::vector<Vec3> dw1 = AngularAcceleration(d.gyr1, dt);
  const std::vector<Vec3> dw2 = AngularAcceleration(d.gyr2, dt);
  Vec3 r1 = Vec3::Zero(), r2 = Vec3::Zero();
  if (d.r1_S1 && d.r2_S2) {
    r1 = *d.r1_S1;
    r2 = *d.r2_S2;
  } else {
    const JointCenterResult c = FitJointCenter(d.acc1, d.gyr1, d.acc2, d.gyr2, dt);
    if (c.status == JointCenterStatus::kTooFewSamples) return false;
    r1 = c.r1_S1;
    r2 = c.r2_S2;
  }
  for (std::size_t i = 0; i < n; ++i) {
    (*acc1)[i] = SpecificForceAt(d.acc1[i], d.gyr1[i], dw1[i], r1);
    (*acc2)[i] = SpecificForceAt(d.acc2[i], d.gyr2[i], dw2[i], r2);
  }
  *r1_out = r1;
  *r2_out = r2;
  return true;
}

}  // namespace

void JointCentreAccelerations(const PairData& d, std::vector<Vec3>* acc1, std::vector<Vec3>* acc2) {
  d.Validate();
  Vec3 r1, r2;
  MoveToJointCentre(d, acc1, acc2, &r1, &r2);
}

PairData AtJointCentre(const PairData& d) {
  d.Validate();
  PairData out = d;
  Vec3 r1, r2;
  if (MoveToJointCentre(d, &out.acc1, &out.acc2, &r1, &r2)) {
    out.r1_S1 = r1;
    out.r2_S2 = r2;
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
  // A causal method: its stream over the series (on joint-centre accelerations where it uses them:
  // those alone are moved, the rest of the pair is read where it is).
  const bool at_centre = info.uses_joint_centre != nullptr && info.uses_joint_centre(p);
  std::vector<Vec3> acc1_c, acc2_c;
  if (at_centre) JointCentreAccelerations(d, &acc1_c, &acc2_c);
  const std::vector<Vec3>& acc1 = at_centre ? acc1_c : d.acc1;
  const std::vector<Vec3>& acc2 = at_centre ? acc2_c : d.acc2;
  const std::unique_ptr<RfuMethod> stream = info.make({d.j1_S1, d.j2_S2, d.together, d.hinge}, p);
  const bool weighted = !std::isnan(stream->weight());
  if (weighted) r.weight.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    r.q_E1E2[i] = stream->Update({d.t_s[i], d.q_E1S1[i], d.q_E2S2[i], d.gyr1[i], d.gyr2[i], acc1[i],
                                  acc2[i], d.mag1_uT[i], d.mag2_uT[i]});
    if (weighted) r.weight[i] = stream->weight();
  }
  r.status = stream->status();
  return r;
}

}  // namespace rfu
