#include "rfu/quat.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rfu/units.h"

namespace rfu {

double WrapPi(double angle_rad) {
  // Already in (-pi, pi]: remainder would return it unchanged (its quotient rounds to 0), without
  // the division's cost.
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Quat QuatFromWxyz(double w, double x, double y, double z) {
  Quat q(w, x, y, z);  // Eigen's constructor takes w first; its storage order is x, y, z, w.
  if (!q.coeffs().allFinite()) return Quat::Identity();
  double n = q.norm();
  if (!(n > 1e-150 && n < 1e150)) {
    // The squares of tiny (denormal) components underflow and those of huge ones overflow: rescale
    // first.
    const double m = q.coeffs().cwiseAbs().maxCoeff();
    if (!(m > 0.0)) return Quat::Identity();
    q.coeffs() /= m;
    n = q.norm();
  }
  q.coeffs() /= n;
  return q;
}

Quat QuatFromWxyz(const std::array<double, 4>& wxyz) {
  return QuatFromWxyz(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

std::array<double, 4> QuatToWxyz(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Quat Canonical(const Quat& q) {
  if (q.w() < 0.0) return Quat(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

double RotationAngle(const Quat& q) {
  // NaN, not 0: a non-finite quaternion must never compare as "the same rotation" as anything.
  if (!q.coeffs().allFinite()) return std::numeric_limits<double>::quiet_NaN();
  // atan2 form: accurate for small angles where acos(|w|) loses half the digits (and all below 2e-8
  // rad).
  double s = q.vec().norm();
  if (s < 1e-150) s = q.vec().stableNorm();  // squares of components below ~1e-154 underflow
  return 2.0 * std::atan2(s, std::abs(q.w()));
}

double AngleBetween(const Quat& q1, const Quat& q2) { return RotationAngle(q1.conjugate() * q2); }

Quat QuatFromAxisAngle(const Vec3& axis, double angle_rad) {
  const double n = axis.norm();
  if (!(n > 0.0)) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(angle_rad, axis / n));
}

Quat QuatFromRotationVector(const Vec3& rotvec) {
  const double angle = rotvec.norm();
  // NaN: no rotation known. A norm that overflows (> 1e154 rad) has no digit left modulo 2 pi
  // either.
  if (!std::isfinite(angle)) return Quat::Identity();
  const double half = 0.5 * angle;
  // sin(half)/angle with its Taylor series near zero.
  const double k = angle < 1e-6 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  Quat q(std::cos(half), k * rotvec.x(), k * rotvec.y(), k * rotvec.z());
  q.normalize();
  return q;
}

Vec3 RotationVector(const Quat& q_in) {
  const Quat q = Canonical(q_in.normalized());
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();  // first-order
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() * (angle / s);
}

Quat ShortestArc(const Vec3& from, const Vec3& to, ArcStatus* status) {
  constexpr double kTinyNorm = 1e-12;
  const double nf = from.norm();
  const double nt = to.norm();
  if (!(nf > kTinyNorm) || !(nt > kTinyNorm) || !std::isfinite(nf) || !std::isfinite(nt)) {
    if (status) *status = ArcStatus::kZeroVector;
    return Quat::Identity();
  }
  const Vec3 f = from / nf;
  const Vec3 t = to / nt;
  const double c = f.dot(t);
  // The part of t orthogonal to f, projected twice: when t is nearly +-f the first projection
  // leaves a component along f of ~1e-16, large next to the remainder (f x t / |f x t| would be off
  // by 1e-16 / |f x t|, 5e-8 at 1e-9 rad from antiparallel). The arc then takes f onto t to an ulp
  // at any angle.
  Vec3 p = t - c * f;
  p -= f.dot(p) * f;
  const double s = p.norm();
  // Within 1e-9 of opposite the axis is ill-conditioned (a change of t by d turns it by d / s):
  // flagged.
  if (status) *status = c < 0.0 && s < 1e-9 ? ArcStatus::kAntiparallel : ArcStatus::kOk;
  if (s < 1e-15) {  // (anti)parallel to rounding: no direction left in p
    if (c > 0.0) return Quat::Identity();
    // Opposite: any axis orthogonal to f works; take the one from the smallest component of f.
    Eigen::Index i;
    f.cwiseAbs().minCoeff(&i);
    return QuatFromAxisAngle(f.cross(Vec3::Unit(i)), kPi);
  }
  return QuatFromAxisAngle(f.cross(p / s), std::atan2(s, c));
}

Quat IntegrateBodyRate(const Quat& q_ES, const Vec3& w_ES_S, double dt_s) {
  const Vec3 rotvec = w_ES_S * dt_s;
  if (!rotvec.allFinite())
    return q_ES;  // a missing (NaN) rate or step: hold (docs/filters.md, "Edge cases")
  Quat q = q_ES * QuatFromRotationVector(rotvec);
  q.normalize();
  return q;
}

Quat QuatFromMatrix(const Mat3& R) {
  Quat q(R);
  q.normalize();
  return q;
}

}  // namespace rfu
