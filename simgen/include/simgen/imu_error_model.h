#pragma once
// Virtual IMU error model (docs/simulation.md §3). This version has, per IMU and axis:
//   white noise (continuous-time density, discretised here and only here: sigma_d = ND * sqrt(f_s)),
//   a turn-on bias drawn once per device (gyro, accelerometer; hard iron for the magnetometer).
// Every IMU draws its own device parameters from the preset's distributions with its own seeded streams.

#include <cstdint>
#include <string>
#include <vector>

#include "rfu/quat.h"
#include "simgen/rng.h"

namespace simgen {

struct ImuErrorParams {
  // White noise densities.
  double gyr_noise_density = 0.0;  // [rad/s/sqrt(Hz)]
  double acc_noise_density = 0.0;  // [m/s^2/sqrt(Hz)]
  double mag_noise_rms_uT = 0.0;   // per-axis RMS per sample [uT] (magnetometers are specified so)
  // Turn-on bias, 1-sigma per axis of the per-device draw.
  rfu::Vec3 gyr_bias_sigma = rfu::Vec3::Zero();      // [rad/s]
  rfu::Vec3 acc_bias_sigma = rfu::Vec3::Zero();      // [m/s^2]
  rfu::Vec3 mag_hard_iron_sigma_uT = rfu::Vec3::Zero();  // [uT]

  // Throws std::invalid_argument naming the field and value.
  void Validate() const;

  // Presets (sources in docs/simulation.md).
  static ImuErrorParams Ideal();
  // InvenSense MPU-9250 datasheet PS-MPU-9250A-01: gyro 0.01 dps/sqrt(Hz), ZRO +-5 dps (taken as 3 sigma),
  // accel 300 ug/sqrt(Hz), zero-g offset +-60 mg (x, y) and +-80 mg (z) (3 sigma), magnetometer noise
  // 0.3 uT RMS, residual hard iron 1 uT (1 sigma) after a user calibration.
  static ImuErrorParams Mpu9250();
  // Names the presets know, and lookup by name (throws std::invalid_argument with the known names).
  static std::vector<std::string> PresetNames();
  static ImuErrorParams Preset(const std::string& name);
};

// What one device drew: the truth a user needs to attribute an error to its cause.
struct ImuDevice {
  rfu::Vec3 gyr_bias = rfu::Vec3::Zero();       // [rad/s]
  rfu::Vec3 acc_bias = rfu::Vec3::Zero();       // [m/s^2]
  rfu::Vec3 mag_bias_uT = rfu::Vec3::Zero();    // hard iron [uT]
};

// Applies the error model of one IMU to exact signals, sample by sample.
class ImuErrorModel {
 public:
  // `seed` is this IMU's own seed (one per trial and IMU); `sample_period_s` fixes the discretisation.
  ImuErrorModel(const ImuErrorParams& params, double sample_period_s, std::uint64_t seed);
  const ImuDevice& device() const { return device_; }
  // Measured = true + bias + white noise, each from its own stream.
  void Apply(const rfu::Vec3& gyr_true, const rfu::Vec3& acc_true, const rfu::Vec3& mag_true_uT,
             rfu::Vec3* gyr, rfu::Vec3* acc, rfu::Vec3* mag_uT);

 private:
  rfu::Vec3 Noise(Rng& rng, double sigma);
  ImuErrorParams params_;
  double gyr_sigma_d_ = 0.0;
  double acc_sigma_d_ = 0.0;
  double mag_sigma_d_ = 0.0;
  ImuDevice device_;
  Rng gyr_noise_, acc_noise_, mag_noise_;
};

}  // namespace simgen
