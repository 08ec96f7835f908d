#include "rfu/quat.h"

#include <algorithm>
#include <cmath>

#include "rfu/units.h"

namespace rfu {

double WrapPi(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

Quat QuatFromWxyz(double w, double x, double y, double z) {
  Quat q(w, x, y, z);  // Eigen's constructor takes w first; its storage order is x, y, z, w.
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return Quat::Identity();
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
  const double n = q.norm();
  if (!(n > 0.0)) return 0.0;
  // atan2 form: accurate for small angles where acos(|w|) loses half the digits.
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double AngleBetween(const Quat& q1, const Quat& q2) { return RotationAngle(q1.conjugate() * q2); }

Quat QuatFromAxisAngle(const Vec3& axis, double angle_rad) {
  const double n = axis.norm();
  if (!(n > 0.0)) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(angle_rad, axis / n));
}

Quat QuatFromRotationVector(const Vec3& rotvec) {
  const double angle = rotvec.norm();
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
  const Vec3 axis = f.cross(t);
  const double s = axis.norm();
  const double c = f.dot(t);
  const double angle = std::atan2(s, c);
  if (s < 1e-9) {
    if (c > 0.0) {
      if (status) *status = ArcStatus::kOk;
      return Quat::Identity();
    }
    // Antiparallel: any axis orthogonal to f works; take the one from the smallest component of f.
    Eigen::Index i;
    f.cwiseAbs().minCoeff(&i);
    const Vec3 ortho = f.cross(Vec3::Unit(i)).normalized();
    if (status) *status = ArcStatus::kAntiparallel;
    return QuatFromAxisAngle(ortho, kPi);
  }
  if (status) *status = ArcStatus::kOk;
  return QuatFromAxisAngle(axis / s, angle);
}

Quat IntegrateBodyRate(const Quat& q_ES, const Vec3& w_ES_S, double dt_s) {
  Quat q = q_ES * QuatFromRotationVector(w_ES_S * dt_s);
  q.normalize();
  return q;
}

Quat QuatFromMatrix(const Mat3& R) {
  Quat q(R);
  q.normalize();
  return q;
}

}  // namespace rfu
