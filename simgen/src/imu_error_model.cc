#include "simgen/imu_error_model.h"

#include <cmath>
#include <stdexcept>

#include "rfu/units.h"

namespace simgen {
namespace {

void RequireNonNegative(const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(field + " = " + std::to_string(v) + ": must be finite and >= 0");
  }
}

rfu::Vec3 Draw(Rng& rng, const rfu::Vec3& sigma) {
  // Always draw three numbers so that the stream position never depends on which sigmas are zero.
  const double x = rng.Normal(), y = rng.Normal(), z = rng.Normal();
  return {sigma.x() * x, sigma.y() * y, sigma.z() * z};
}

constexpr double kStandardGravity = 9.80665;  // datasheets give accelerometer figures in g

}  // namespace

void ImuErrorParams::Validate() const {
  RequireNonNegative("gyr_noise_density", gyr_noise_density);
  RequireNonNegative("acc_noise_density", acc_noise_density);
  RequireNonNegative("mag_noise_rms_uT", mag_noise_rms_uT);
  for (int i = 0; i < 3; ++i) {
    RequireNonNegative("gyr_bias_sigma", gyr_bias_sigma[i]);
    RequireNonNegative("acc_bias_sigma", acc_bias_sigma[i]);
    RequireNonNegative("mag_hard_iron_sigma_uT", mag_hard_iron_sigma_uT[i]);
  }
}

ImuErrorParams ImuErrorParams::Ideal() { return {}; }

ImuErrorParams ImuErrorParams::Mpu9250() {
  ImuErrorParams p;
  p.gyr_noise_density = rfu::DegToRad(0.01);
  p.acc_noise_density = 300e-6 * kStandardGravity;
  p.mag_noise_rms_uT = 0.3;
  p.gyr_bias_sigma = rfu::Vec3::Constant(rfu::DegToRad(5.0) / 3.0);
  p.acc_bias_sigma = rfu::Vec3(0.060, 0.060, 0.080) * kStandardGravity / 3.0;
  p.mag_hard_iron_sigma_uT = rfu::Vec3::Constant(1.0);
  return p;
}

std::vector<std::string> ImuErrorParams::PresetNames() { return {"ideal", "mpu9250"}; }

ImuErrorParams ImuErrorParams::Preset(const std::string& name) {
  if (name == "ideal") return Ideal();
  if (name == "mpu9250") return Mpu9250();
  std::string known;
  for (const auto& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown IMU preset '" + name + "' (known: " + known + ")");
}

ImuErrorModel::ImuErrorModel(const ImuErrorParams& params, double sample_period_s, std::uint64_t seed)
    : params_(params),
      gyr_noise_(DeriveSeed(seed, "gyr_noise")),
      acc_noise_(DeriveSeed(seed, "acc_noise")),
      mag_noise_(DeriveSeed(seed, "mag_noise")) {
  params_.Validate();
  if (!(sample_period_s > 0.0)) throw std::invalid_argument("sample period must be > 0");
  const double sqrt_fs = std::sqrt(1.0 / sample_period_s);
  gyr_sigma_d_ = params_.gyr_noise_density * sqrt_fs;
  acc_sigma_d_ = params_.acc_noise_density * sqrt_fs;
  mag_sigma_d_ = params_.mag_noise_rms_uT;
  Rng gyr_bias(DeriveSeed(seed, "gyr_bias"));
  Rng acc_bias(DeriveSeed(seed, "acc_bias"));
  Rng mag_bias(DeriveSeed(seed, "mag_hard_iron"));
  device_.gyr_bias = Draw(gyr_bias, params_.gyr_bias_sigma);
  device_.acc_bias = Draw(acc_bias, params_.acc_bias_sigma);
  device_.mag_bias_uT = Draw(mag_bias, params_.mag_hard_iron_sigma_uT);
}

rfu::Vec3 ImuErrorModel::Noise(Rng& rng, double sigma) {
  const double x = rng.Normal(), y = rng.Normal(), z = rng.Normal();
  return sigma * rfu::Vec3(x, y, z);
}

void ImuErrorModel::Apply(const rfu::Vec3& gyr_true, const rfu::Vec3& acc_true,
                          const rfu::Vec3& mag_true_uT, rfu::Vec3* gyr, rfu::Vec3* acc,
                          rfu::Vec3* mag_uT) {
  *gyr = gyr_true + device_.gyr_bias + Noise(gyr_noise_, gyr_sigma_d_);
  *acc = acc_true + device_.acc_bias + Noise(acc_noise_, acc_sigma_d_);
  *mag_uT = mag_true_uT + device_.mag_bias_uT + Noise(mag_noise_, mag_sigma_d_);
}

}  // namespace simgen
