#include "rfu/euler.h"

#include <algorithm>
#include <cmath>

namespace rfu {
namespace {

// |sin(middle angle)| above this counts as gimbal lock (middle angle within ~0.0026 deg of +-90 deg).
constexpr double kLockSine = 1.0 - 1e-9;

double ClampedAsin(double s) { return std::asin(std::clamp(s, -1.0, 1.0)); }

}  // namespace

Cardan CardanZXY(const Quat& q) {
  // R = Rz(a) Rx(b) Ry(c):
  //   R(2,1) = sin b, R(0,1) = -sin a cos b, R(1,1) = cos a cos b,
  //   R(2,0) = -cos b sin c, R(2,2) = cos b cos c.
  const Mat3 R = q.normalized().toRotationMatrix();
  Cardan out;
  out.a2_rad = ClampedAsin(R(2, 1));
  if (std::abs(R(2, 1)) > kLockSine) {
    out.gimbal_lock = true;
    out.a3_rad = 0.0;
    out.a1_rad = std::atan2(R(1, 0), R(0, 0));  // with c = 0: R(0,0) = cos a, R(1,0) = sin a
  } else {
    out.a1_rad = std::atan2(-R(0, 1), R(1, 1));
    out.a3_rad = std::atan2(-R(2, 0), R(2, 2));
  }
  return out;
}

Quat QuatFromCardanZXY(double a1_rad, double a2_rad, double a3_rad) {
  return Quat(Eigen::AngleAxisd(a1_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(a2_rad, Vec3::UnitX()) *
              Eigen::AngleAxisd(a3_rad, Vec3::UnitY()));
}

Cardan CardanXYZ(const Quat& q) {
  // R = Rx(a) Ry(b) Rz(c):
  //   R(0,2) = sin b, R(1,2) = -sin a cos b, R(2,2) = cos a cos b,
  //   R(0,1) = -cos b sin c, R(0,0) = cos b cos c.
  const Mat3 R = q.normalized().toRotationMatrix();
  Cardan out;
  out.a2_rad = ClampedAsin(R(0, 2));
  if (std::abs(R(0, 2)) > kLockSine) {
    out.gimbal_lock = true;
    out.a3_rad = 0.0;
    out.a1_rad = std::atan2(R(2, 1), R(1, 1));  // with c = 0: R(1,1) = cos a, R(2,1) = sin a
  } else {
    out.a1_rad = std::atan2(-R(1, 2), R(2, 2));
    out.a3_rad = std::atan2(-R(0, 1), R(0, 0));
  }
  return out;
}

Quat QuatFromCardanXYZ(double a1_rad, double a2_rad, double a3_rad) {
  return Quat(Eigen::AngleAxisd(a1_rad, Vec3::UnitX()) * Eigen::AngleAxisd(a2_rad, Vec3::UnitY()) *
              Eigen::AngleAxisd(a3_rad, Vec3::UnitZ()));
}

JointAngles JointAnglesFromQuat(Joint joint, const Quat& q_BpBd) {
  const Cardan c = CardanZXY(q_BpBd);
  JointAngles out;
  // +Z rotation is hip flexion and ankle dorsiflexion but knee extension.
  out.flexion_rad = joint == Joint::kKnee ? -c.a1_rad : c.a1_rad;
  out.adduction_rad = c.a2_rad;
  out.rotation_rad = c.a3_rad;
  out.gimbal_lock = c.gimbal_lock;
  return out;
}

Quat QuatFromJointAngles(Joint joint, const JointAngles& angles) {
  const double z = joint == Joint::kKnee ? -angles.flexion_rad : angles.flexion_rad;
  return QuatFromCardanZXY(z, angles.adduction_rad, angles.rotation_rad);
}

}  // namespace rfu
