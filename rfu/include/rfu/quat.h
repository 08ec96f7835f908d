#pragma once
// Quaternion helpers (docs/conventions.md, "Quaternions").
//
// - Hamilton convention; q_AB is the orientation of frame B in frame A: v_A = q_AB * v_B.
// - Compose only when inner letters match: q_AC = q_AB * q_BC.
// - Raw numbers are always scalar first [w, x, y, z]. Eigen stores x, y, z, w in memory, so raw
// arrays
//   go through QuatFromWxyz / QuatToWxyz and are never Eigen::Map-ped.
// - q and -q are the same rotation: compare with AngleBetween, never coefficient by coefficient.

#include <Eigen/Geometry>
#include <array>

namespace rfu {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// [w, x, y, z] -> quaternion (normalised at any scale, denormal and huge included; a zero or
// non-finite input gives identity).
Quat QuatFromWxyz(double w, double x, double y, double z);
Quat QuatFromWxyz(const std::array<double, 4>& wxyz);
// quaternion -> [w, x, y, z] (as stored, no sign change).
std::array<double, 4> QuatToWxyz(const Quat& q);

// The same rotation with w >= 0 (the canonical hemisphere).
Quat Canonical(const Quat& q);

// Rotation angle of q in [0, pi]: 2 atan2(|v|, |w|) (full precision near 0 and pi; any scale; 0 for
// the zero quaternion; NaN for a non-finite one, so that it never passes as "the same rotation").
double RotationAngle(const Quat& q);
// Angle between two orientations: RotationAngle(q1* q2), sign-aware, in [0, pi].
double AngleBetween(const Quat& q1, const Quat& q2);

// Rotation by `angle_rad` about `axis` (normalised here; a zero axis gives identity).
Quat QuatFromAxisAngle(const Vec3& axis, double angle_rad);
// Exponential map: rotation vector (axis * angle, rad) -> quaternion; accurate near zero. A
// non-finite vector, or one whose norm overflows, gives identity.
Quat QuatFromRotationVector(const Vec3& rotvec);
// Logarithm: quaternion -> rotation vector with angle in [0, pi].
Vec3 RotationVector(const Quat& q);

// Outcome of a shortest-arc construction.
enum class ArcStatus {
  kOk,
  kZeroVector,    // one of the vectors has norm below 1e-12 (denormal, zero) or is non-finite:
                  // identity returned
  kAntiparallel,  // vectors within 1e-9 rad of opposite: the axis is ill-conditioned. The rotation
                  // returned still takes `from` onto `to`; exactly opposite vectors give pi about
                  // an axis orthogonal to `from`
};

// Shortest-arc rotation q with q * from ∥ to (directions only), to an ulp at any angle, nearly
// parallel and nearly opposite vectors included. Never NaN: see ArcStatus.
Quat ShortestArc(const Vec3& from, const Vec3& to, ArcStatus* status = nullptr);

// Strapdown step with a constant body rate over dt: q_ES(t+dt) = q_ES(t) * exp(w_ES_S * dt / 2). A
// non-finite w_ES_S * dt (a NaN rate or step) returns q_ES unchanged.
Quat IntegrateBodyRate(const Quat& q_ES, const Vec3& w_ES_S, double dt_s);

// Rotation-matrix <-> quaternion with a proper (det +1) check left to the caller.
Quat QuatFromMatrix(const Mat3& R);

}  // namespace rfu
