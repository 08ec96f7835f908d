#pragma once
// Explicit complementary filter of Mahony, Hamel, Pflimlin 2008 (IEEE TAC 53:1203), with the usual
// magnetometer extension: the measured field is used for heading only, its reference direction in E
// being the measurement's own horizontal and vertical parts (so a field that dips differently
// cannot tilt the estimate). Correction (the paper's Eq. for vectorial measurements): w = gyr - b +
// kP e, db/dt = -kI e, e = k_acc (a x v) + k_mag (m x w), a / m the measured and v / w the
// predicted directions of gravity and the field's heading reference (unit vectors). This is also
// the parameterisation of Mahony's widely used C code (k_acc = k_mag = 1; its twoKp / twoKi are 2
// kP / 2 kI), so published gains carry over unchanged. Discretised as predict (gyr - b over dt)
// then correct (kP e over dt) with e from the predicted orientation.

#include <string_view>

#include "rfu/filter.h"

namespace rfu {

struct MahonyParams {
  // Defaults: the gains tuned on the BROAD benchmark (Laidig et al. 2021, Data 6:72; the single
  // parameter set minimising the mean total RMSE over its 39 trials, dlaidig/broad
  // example_code/out/ results_mahony_average_rmse.json: Kp 0.74, Ki 0.0012). docs/filters.md.
  double kp = 0.74;    // proportional gain kP on the direction error e [rad/s]
  double ki = 0.0012;  // integral gain kI (gyro bias estimation) [rad/s^2]
  double k_acc = 1.0;  // weight of the gravity direction in e [-]
  double k_mag = 1.0;  // weight of the heading direction in e [-] (0: no magnetometer)
  double max_bias =
      0.1;  // clamp of the bias estimate per axis [rad/s] (not in Mahony's code: a safeguard)
  void Validate() const;  // throws std::invalid_argument naming the field and value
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
  double mag_elapsed_s_ = 0.0;  // since the last field sample (finite magnetometer reading) [s]
};

}  // namespace rfu
