#pragma once
// Explicit complementary filter of Mahony, Hamel, Pflimlin 2008 (IEEE TAC 53:1203), with the usual
// magnetometer extension: the measured field is used for heading only, its reference direction in E being
// the measurement's own horizontal and vertical parts (so a field that dips differently cannot tilt the
// estimate). Correction: w = gyr - b + kP e, db/dt = -kI e, e = sum of (measured x predicted) directions,
// discretised as predict (gyr - b over dt) then correct (kP e over dt) with e from the predicted orientation.

#include <string_view>

#include "rfu/filter.h"

namespace rfu {

struct MahonyParams {
  double kp_acc = 1.0;     // proportional gain on the gravity direction error [rad/s]
  double kp_mag = 1.0;     // proportional gain on the heading direction error [rad/s]
  double ki = 0.01;        // integral gain (gyro bias estimation) [rad/s^2]
  double max_bias = 0.1;   // clamp of the bias estimate per axis [rad/s]
  void Validate() const;   // throws std::invalid_argument naming the field and value
};

class MahonyFilter final : public OrientationFilter {
 public:
  explicit MahonyFilter(MahonyParams params = {});
  std::string_view Name() const override { return "mahony"; }
  void Reset() override;
  void Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) override;
  Quat q_ES() const override { return q_ES_; }
  const Vec3& gyr_bias() const { return bias_; }

 private:
  MahonyParams params_;
  Quat q_ES_ = Quat::Identity();
  Vec3 bias_ = Vec3::Zero();
  bool initialized_ = false;
};

}  // namespace rfu
