#pragma once
// Gradient-descent orientation filter of Madgwick, Harrison, Vaidyanathan 2011 (IEEE ICORR), MARG
// form:
//   dq/dt = 1/2 q (x) (0, gyr) - beta * grad / |grad|,   grad = J^T F,
//   F = [R^T g_E - a; R^T b_E - m] with unit vectors, g_E = (0, 0, 1), b_E = (0, |h_xy|, h_z), h =
//   R m.
// This is the *corrected* magnetometer reference: the widely copied C implementation uses 2*bx and
// 2*bz where the paper's equations have bx and bz (the factor-2 bug reported as BROAD issue #1).
// The Jacobian is the analytic derivative of R(q)^T v with respect to the four quaternion
// components; E is ENU (x East, y magnetic North, z Up), so the field reference lies in the y-z
// plane. Written from the paper's equations. Discretisation: the gyro step is the exact exponential
// map, and the gradient step is taken at the predicted orientation (predict, then correct), so
// exact data are tracked exactly.

#include <string_view>

#include "rfu/filter.h"

namespace rfu {

struct MadgwickParams {
  // Default: betaDef = 0.1 of Madgwick's reference implementation (MadgwickAHRS.c). BROAD's tuned
  // 0.12 (Laidig et al. 2021) belongs to that code's factor-2 field reference, not to this
  // corrected one: here it is worse on the BROAD trials at hand (docs/filters.md).
  double beta = 0.1;      // gradient step gain [rad/s]
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

class MadgwickFilter final : public OrientationFilter {
 public:
  explicit MadgwickFilter(MadgwickParams params = {});
  std::string_view Name() const override { return "madgwick"; }
  void Reset() override;
  void Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) override;
  Quat q_ES() const override { return q_ES_; }

 private:
  MadgwickParams params_;
  Quat q_ES_ = Quat::Identity();
  bool initialized_ = false;
};

// d(R(q)^T v)/dq for q = (w, x, y, z) (any norm): a 3x4 matrix, columns w, x, y, z.
Eigen::Matrix<double, 3, 4> RotateInverseJacobian(const Quat& q, const Vec3& v);

}  // namespace rfu
