#pragma once
// Complementary filter with magnetic-disturbance rejection and rest bias estimation, in the spirit
// of VQF (Laidig & Seel 2023, Information Fusion 91:187), implemented from the paper's description:
//  - inclination: the specific force is rotated into E and low-passed there (movement accelerations
//  average out,
//    gravity stays; VQF filters in an almost-inertial frame), then a fraction 1 - exp(-dt/tau) of
//    the angle to the vertical is corrected;
//  - rest detection: |gyr| below rest_gyr_dps and |acc| within rest_acc of its low-pass for
//  rest_time_s; while at
//    rest the gyro bias estimate follows the gyro (time constant bias_time_constant_s);
//  - magnetic disturbance: the field is "undisturbed" while its norm and dip stay within
//  mag_norm_tolerance and
//    mag_dip_tolerance_deg of the reference; only then does it correct the heading. A disturbed but
//    steady field (candidate norm and dip unchanged within the same tolerances) becomes the new
//    reference after mag_accept_time_s (the "new reference acceptance" of VQF).

#include <string_view>

#include "rfu/filter.h"

namespace rfu {

struct RobustParams {
  double acc_time_constant_s = 3.0;  // inclination correction [s]
  double mag_time_constant_s = 9.0;  // heading correction [s]
  // Relative | |acc| - g | / g at which the acc weight reaches 0. The default (10) means no gating:
  // with the low-pass below, movement accelerations average out, while gating stops the correction
  // for whole fast movements (BROAD trial 21: 12 deg with gating at 0.2 against 3.9 deg without).
  double acc_norm_tolerance = 10.0;
  double acc_lowpass_s =
      1.0;                // first-order low-pass of the specific force in E before correcting [s]
  double gravity = 9.81;  // [m/s^2]
  double rest_gyr_dps = 2.0;            // rest: |gyr| below this [deg/s]
  double rest_acc = 0.5;                // rest: |acc - low-pass acc| below this [m/s^2]
  double rest_time_s = 1.5;             // rest: for this long [s]
  double bias_time_constant_s = 3.0;    // bias estimation at rest [s]
  double mag_norm_tolerance = 0.1;      // disturbance: relative norm deviation (VQF: 10 %)
  double mag_dip_tolerance_deg = 10.0;  // disturbance: dip deviation (VQF: 10 deg)
  double mag_accept_time_s =
      20.0;               // a steady disturbed field becomes the new reference after this [s]
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

class RobustFilter final : public OrientationFilter {
 public:
  explicit RobustFilter(RobustParams params = {});
  std::string_view Name() const override { return "robust"; }
  void Reset() override;
  void Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) override;
  Quat q_ES() const override { return q_ES_; }

  // Inspectable state.
  const Vec3& gyr_bias() const { return bias_; }
  bool at_rest() const { return rest_time_ >= params_.rest_time_s; }
  bool mag_disturbed() const { return disturbed_; }
  double mag_ref_norm_uT() const { return ref_norm_; }
  double mag_ref_dip_rad() const { return ref_dip_; }

 private:
  RobustParams params_;
  Quat q_ES_ = Quat::Identity();
  bool initialized_ = false;
  Vec3 bias_ = Vec3::Zero();
  Vec3 acc_lp_ = Vec3::Zero();
  Vec3 acc_E_lp_ = Vec3::Zero();
  double rest_time_ = 0.0;
  double ref_norm_ = 0.0, ref_dip_ = 0.0;
  bool disturbed_ = false;
  double cand_norm_ = 0.0, cand_dip_ = 0.0, cand_time_ = 0.0;
  double mag_elapsed_s_ = 0.0;  // since the last field sample (finite magnetometer reading) [s]
};

}  // namespace rfu
