#include "simgen/sensors/imu_error_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rfu/units.h"

namespace simgen {
namespace {

void RequireNonNegative(const std::string& field, double v) {
  if (!(v >= 0.0) || std::isnan(v)) {
    throw std::invalid_argument(fmt::format("{} = {}: must be >= 0", field, v));
  }
}
void RequireFiniteNonNegative(const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(fmt::format("{} = {}: must be finite and >= 0", field, v));
  }
}

// Per-sample streams (noise, bias processes): the ziggurat.
rfu::Vec3 Normal3(Rng& rng) {
  const double x = rng.Normal(), y = rng.Normal(), z = rng.Normal();
  return {x, y, z};
}

// The device's own draws, once (biases, turn-on, matrices, clock): Box-Muller, generator version
// 1's values (simgen/core/rng.h).
rfu::Vec3 DeviceNormal3(Rng& rng) {
  const double x = rng.BoxMullerNormal(), y = rng.BoxMullerNormal(), z = rng.BoxMullerNormal();
  return {x, y, z};
}

// diag(1 + s) + off-diagonal cross-axis terms; `symmetric` for soft iron.
rfu::Mat3 DrawMatrix(Rng& rng, double scale_sigma, double cross_sigma, bool symmetric) {
  rfu::Mat3 M = rfu::Mat3::Identity();
  // Always draw 9 numbers so the stream never depends on which sigmas are zero.
  double draws[9];
  for (double& d : draws) d = rng.BoxMullerNormal();
  for (int i = 0; i < 3; ++i) M(i, i) += scale_sigma * draws[i];
  int k = 3;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      const double e = cross_sigma * draws[k++];
      if (symmetric) {
        if (j > i) M(i, j) = M(j, i) = e;
      } else {
        M(i, j) = e;
      }
    }
  }
  return M;
}

constexpr double kDps = rfu::kRadPerDeg;             // 1 deg/s in rad/s
constexpr double kMilliG = 1e-3 * kStandardGravity;  // 1 mg in m/s^2
constexpr double kMicroG = 1e-6 * kStandardGravity;

}  // namespace

void TriadErrorParams::Validate(const std::string& where) const {
  RequireFiniteNonNegative(where + ".noise_density", noise_density);
  RequireFiniteNonNegative(where + ".noise_rms", noise_rms);
  for (int i = 0; i < 3; ++i) {
    RequireFiniteNonNegative(where + ".bias_sigma", bias_sigma[i]);
    RequireFiniteNonNegative(where + ".turn_on_sigma", turn_on_sigma[i]);
  }
  RequireFiniteNonNegative(where + ".bias_instability", bias_instability);
  if (!(bias_correlation_time_s > 0.0) || !std::isfinite(bias_correlation_time_s)) {
    throw std::invalid_argument(fmt::format(
        "{}.bias_correlation_time_s = {}: must be finite and > 0", where, bias_correlation_time_s));
  }
  RequireFiniteNonNegative(where + ".bias_random_walk", bias_random_walk);
  RequireFiniteNonNegative(where + ".scale_sigma", scale_sigma);
  RequireFiniteNonNegative(where + ".cross_axis_sigma", cross_axis_sigma);
  RequireFiniteNonNegative(where + ".lsb", lsb);
  RequireNonNegative(where + ".range", range);
  if (!(range > 0.0))
    throw std::invalid_argument(fmt::format("{}.range = {}: must be > 0", where, range));
  if (lsb > 0.0 && range < lsb) {
    throw std::invalid_argument(
        fmt::format("{}.range = {}: must be at least one lsb ({})", where, range, lsb));
  }
}

void ImuErrorParams::Validate() const {
  gyr.Validate("gyr");
  acc.Validate("acc");
  mag.Validate("mag");
  RequireFiniteNonNegative("g_sensitivity_sigma", g_sensitivity_sigma);
  RequireFiniteNonNegative("clock_ppm_sigma", clock_ppm_sigma);
  RequireFiniteNonNegative("jitter_sigma_s", jitter_sigma_s);
}

ImuErrorParams ImuErrorParams::Ideal() { return {}; }

ImuErrorParams ImuErrorParams::Mpu9250() {
  // InvenSense PS-MPU-9250A-01 rev 1.1: gyro 0.01 dps/sqrt(Hz), ZRO +-5 dps, sensitivity tolerance
  // +-3 %, cross-axis +-2 %, linear-acceleration sensitivity 0.1 dps/g, +-2000 dps 16-bit;
  // accelerometer 300 ug/sqrt(Hz), zero-g +-60 mg (x, y) +-80 mg (z), +-3 %, +-2 %, +-16 g 16-bit;
  // AK8963 magnetometer 0.15 uT/LSB, +-4800 uT. Datasheet tolerances are taken as 3 sigma. Not in
  // the datasheet (recall, see docs): bias instability 0.005 dps with 100 s correlation,
  // magnetometer noise 0.3 uT RMS, residual hard iron 1 uT and soft iron 1 % after a user
  // calibration, 50 ppm clock.
  ImuErrorParams p;
  p.gyr.noise_density = 0.01 * kDps;
  p.gyr.bias_sigma = rfu::Vec3::Constant(5.0 / 3.0 * kDps);
  p.gyr.bias_instability = 0.005 * kDps;
  p.gyr.bias_correlation_time_s = 100.0;
  p.gyr.scale_sigma = 0.03 / 3.0;
  p.gyr.cross_axis_sigma = 0.02 / 3.0;
  p.gyr.range = 2000.0 * kDps;
  p.gyr.lsb = p.gyr.range / 32768.0;
  p.acc.noise_density = 300.0 * kMicroG;
  p.acc.bias_sigma = rfu::Vec3(60.0, 60.0, 80.0) * kMilliG / 3.0;
  p.acc.scale_sigma = 0.03 / 3.0;
  p.acc.cross_axis_sigma = 0.02 / 3.0;
  p.acc.range = 16.0 * kStandardGravity;
  p.acc.lsb = p.acc.range / 32768.0;
  p.mag.noise_rms = 0.3;
  p.mag.bias_sigma = rfu::Vec3::Constant(1.0);
  p.mag.scale_sigma = 0.01;
  p.mag.cross_axis_sigma = 0.01;
  p.mag.lsb = 0.15;
  p.mag.range = 4800.0;
  p.g_sensitivity_sigma = 0.1 * kDps / kStandardGravity;
  p.clock_ppm_sigma = 50.0;
  return p;
}

ImuErrorParams ImuErrorParams::XsensMtw() {
  // Xsens MTw Awinda class (factory calibrated; figures partly from the MTi-1/MTi-300 datasheets,
  // recall): gyro 0.01 dps/sqrt(Hz), in-run bias stability 10 deg/h, residual turn-on bias 0.2 dps,
  // +-2000 dps; accelerometer 200 ug/sqrt(Hz), +-160 m/s^2, residual bias 5 mg; calibrated
  // scale/cross-axis 0.1 %; magnetometer 0.1 uT RMS, +-190 uT; 10 ppm clock.
  ImuErrorParams p;
  p.gyr.noise_density = 0.01 * kDps;
  p.gyr.bias_sigma = rfu::Vec3::Constant(0.2 * kDps);
  p.gyr.bias_instability = 10.0 / 3600.0 * kDps;
  p.gyr.bias_correlation_time_s = 100.0;
  p.gyr.scale_sigma = 0.001;
  p.gyr.cross_axis_sigma = 0.001;
  p.gyr.range = 2000.0 * kDps;
  p.gyr.lsb = p.gyr.range / 32768.0;
  p.acc.noise_density = 200.0 * kMicroG;
  p.acc.bias_sigma = rfu::Vec3::Constant(5.0 * kMilliG);
  p.acc.bias_instability = 0.04 * kMilliG;
  p.acc.bias_correlation_time_s = 100.0;
  p.acc.scale_sigma = 0.001;
  p.acc.cross_axis_sigma = 0.001;
  p.acc.range = 160.0;
  p.acc.lsb = p.acc.range / 32768.0;
  p.mag.noise_rms = 0.1;
  p.mag.bias_sigma = rfu::Vec3::Constant(0.5);
  p.mag.scale_sigma = 0.005;
  p.mag.cross_axis_sigma = 0.005;
  p.mag.range = 190.0;
  p.mag.lsb = p.mag.range / 32768.0;
  p.g_sensitivity_sigma = 0.05 * kDps / kStandardGravity;
  p.clock_ppm_sigma = 10.0;
  return p;
}

ImuErrorParams ImuErrorParams::TrignoAvanti() {
  // Delsys Trigno Avanti (the paper's IMU): +-2000 dps, +-16 g, 16-bit, sampled every 13.5 ms (the
  // sample period is a scenario field). Delsys publishes no noise figures: an MPU-9250-class part,
  // factory calibrated, is the proxy; the bias and stability figures are the calibration of
  // docs/calibration.md (the paper's gimbal deviations), not datasheet values.
  ImuErrorParams p = Mpu9250();
  p.gyr.bias_sigma = rfu::Vec3::Constant(0.1 * kDps);
  p.gyr.bias_instability = 0.01 * kDps;
  p.gyr.bias_correlation_time_s = 30.0;
  p.gyr.scale_sigma = 0.005;
  p.gyr.cross_axis_sigma = 0.005;
  p.acc.bias_sigma = rfu::Vec3::Constant(15.0 * kMilliG);
  p.mag.bias_sigma = rfu::Vec3::Constant(0.3);
  p.acc.scale_sigma = 0.005;
  p.acc.cross_axis_sigma = 0.005;
  // The paper synchronised its IMUs and reference systems by trigger and time stamps (Section 3.2):
  // no clock error relative to the encoders by default (mpu9250 and xsens_mtw keep theirs).
  p.clock_ppm_sigma = 0.0;
  return p;
}

std::vector<std::string> ImuErrorParams::PresetNames() {
  return {"ideal", "mpu9250", "xsens_mtw", "trigno_avanti"};
}

ImuErrorParams ImuErrorParams::Preset(const std::string& name) {
  if (name == "ideal") return Ideal();
  if (name == "mpu9250") return Mpu9250();
  if (name == "xsens_mtw") return XsensMtw();
  if (name == "trigno_avanti") return TrignoAvanti();
  std::string known;
  for (const auto& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown IMU preset '" + name + "' (known: " + known + ")");
}

ImuErrorModel::ImuErrorModel(const ImuErrorParams& params, double sample_period_s,
                             std::uint64_t device_seed, std::uint64_t seed)
    : params_(params),
      period_s_(sample_period_s),
      gyr_noise_(DeriveSeed(seed, "gyr_noise")),
      acc_noise_(DeriveSeed(seed, "acc_noise")),
      mag_noise_(DeriveSeed(seed, "mag_noise")),
      gyr_gm_(DeriveSeed(seed, "gyr_bias_instability")),
      gyr_rw_(DeriveSeed(seed, "gyr_bias_random_walk")),
      acc_gm_(DeriveSeed(seed, "acc_bias_instability")),
      acc_rw_(DeriveSeed(seed, "acc_bias_random_walk")),
      jitter_(DeriveSeed(seed, "timing_jitter")) {
  params_.Validate();
  if (!(sample_period_s > 0.0) || !std::isfinite(sample_period_s)) {
    throw std::invalid_argument(
        fmt::format("sample period {} s: must be finite and > 0", sample_period_s));
  }
  const double sqrt_fs = std::sqrt(1.0 / sample_period_s);
  gyr_sigma_d_ = params_.gyr.noise_density * sqrt_fs;
  acc_sigma_d_ = params_.acc.noise_density * sqrt_fs;
  mag_sigma_d_ = params_.mag.noise_rms;
  gyr_c_ = TriadConstants(params_.gyr, sample_period_s);
  acc_c_ = TriadConstants(params_.acc, sample_period_s);
  mag_c_ = TriadConstants(params_.mag, sample_period_s);
  // Per-device draws (device seed), each from its own stream.
  Rng gyr_bias(DeriveSeed(device_seed, "gyr_bias"));
  Rng acc_bias(DeriveSeed(device_seed, "acc_bias"));
  Rng mag_bias(DeriveSeed(device_seed, "mag_hard_iron"));
  device_.gyr_bias0 = params_.gyr.bias_sigma.cwiseProduct(DeviceNormal3(gyr_bias));
  device_.acc_bias0 = params_.acc.bias_sigma.cwiseProduct(DeviceNormal3(acc_bias));
  device_.mag_bias_uT = params_.mag.bias_sigma.cwiseProduct(DeviceNormal3(mag_bias));
  // Power-up repeatability (trial seed).
  Rng gyr_on(DeriveSeed(seed, "gyr_turn_on"));
  Rng acc_on(DeriveSeed(seed, "acc_turn_on"));
  Rng mag_on(DeriveSeed(seed, "mag_turn_on"));
  device_.gyr_bias0 += params_.gyr.turn_on_sigma.cwiseProduct(DeviceNormal3(gyr_on));
  device_.acc_bias0 += params_.acc.turn_on_sigma.cwiseProduct(DeviceNormal3(acc_on));
  device_.mag_bias_uT += params_.mag.turn_on_sigma.cwiseProduct(DeviceNormal3(mag_on));
  Rng gyr_m(DeriveSeed(device_seed, "gyr_scale_cross_axis"));
  Rng acc_m(DeriveSeed(device_seed, "acc_scale_cross_axis"));
  Rng mag_m(DeriveSeed(device_seed, "mag_soft_iron"));
  device_.gyr_matrix =
      DrawMatrix(gyr_m, params_.gyr.scale_sigma, params_.gyr.cross_axis_sigma, false);
  device_.acc_matrix =
      DrawMatrix(acc_m, params_.acc.scale_sigma, params_.acc.cross_axis_sigma, false);
  device_.mag_matrix =
      DrawMatrix(mag_m, params_.mag.scale_sigma, params_.mag.cross_axis_sigma, true);
  Rng gsens(DeriveSeed(device_seed, "gyr_g_sensitivity"));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      device_.g_sensitivity(i, j) = params_.g_sensitivity_sigma * gsens.BoxMullerNormal();
  }
  Rng clock(DeriveSeed(device_seed, "clock"));
  device_.clock_ppm = params_.clock_ppm_sigma * clock.BoxMullerNormal();
  // Gauss-Markov processes start in their stationary distribution.
  gyr_bias_.gm = params_.gyr.bias_instability * Normal3(gyr_gm_);
  acc_bias_.gm = params_.acc.bias_instability * Normal3(acc_gm_);
}

double ImuErrorModel::SampleInstant(std::uint64_t k) {
  // Without jitter the draw is skipped (its stream feeds nothing else): 0 * N is a zero, and adding
  // a zero of either sign to the instant changes no bit of it (k = 0 gives +0 either way).
  const double jitter =
      params_.jitter_sigma_s > 0.0 ? params_.jitter_sigma_s * jitter_.Normal() : 0.0;
  return static_cast<double>(k) * period_s_ * (1.0 + device_.clock_ppm * 1e-6) + jitter;
}

double ImuErrorModel::Quantise(double v, double lsb) {
  return lsb > 0.0 ? std::round(v / lsb) * lsb : v;
}

double ImuErrorModel::Saturate(double v, double range) { return std::clamp(v, -range, range); }

namespace {

// Codes per sign of an ADC of step lsb > 0 and full scale range; 1e-9 keeps a range that is a whole
// number of LSBs whole despite the division's rounding.
double Codes(double lsb, double range) { return std::floor(range / lsb + 1e-9); }

double DigitiseWith(double v, double lsb, double range, double codes) {
  if (!(lsb > 0.0)) return ImuErrorModel::Saturate(v, range);
  return std::clamp(std::round(v / lsb), -codes, codes - 1.0) * lsb;
}

}  // namespace

double ImuErrorModel::Digitise(double v, double lsb, double range) {
  return DigitiseWith(v, lsb, range, lsb > 0.0 ? Codes(lsb, range) : 0.0);
}

ImuErrorModel::TriadConstants::TriadConstants(const TriadErrorParams& p, double dt)
    : lsb(p.lsb),
      range(p.range),
      codes(p.lsb > 0.0 ? Codes(p.lsb, p.range) : 0.0),
      gm_on(p.bias_instability != 0.0),
      rw_on(p.bias_random_walk != 0.0) {
  // The same expressions, in the same order, as a per-sample evaluation would use.
  gm_phi = std::exp(-dt / p.bias_correlation_time_s);
  gm_weight = p.bias_instability * std::sqrt(1.0 - gm_phi * gm_phi);
  rw_weight = p.bias_random_walk * std::sqrt(dt);
}

rfu::Vec3 ImuErrorModel::Finish(const rfu::Vec3& v, const TriadConstants& c) {
  rfu::Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = DigitiseWith(v[i], c.lsb, c.range, c.codes);
  return out;
}

void ImuErrorModel::StepBias(BiasProcess& b, const TriadConstants& c, Rng& gm, Rng& rw) {
  // A process whose sigma is zero stays exactly zero, so its draws are skipped (each process has
  // its own stream). The random walk stays +0 either way; a zero Gauss-Markov state may differ from
  // the full update only in the sign of its zeros, which no output can see: the bias in effect is
  // (b0 + gm) + rw, and a zero gm leaves a nonzero b0 unchanged, while (+-0) + rw is rw (+0 when
  // the walk is off too).
  if (c.gm_on) {
    const rfu::Vec3 wg = Normal3(gm);
    b.gm = c.gm_phi * b.gm + c.gm_weight * wg;
  }
  if (c.rw_on) {
    const rfu::Vec3 wr = Normal3(rw);
    b.rw += c.rw_weight * wr;
  }
}

ImuReading ImuErrorModel::Apply(const ImuTruth& t) {
  if (!first_) {
    StepBias(gyr_bias_, gyr_c_, gyr_gm_, gyr_rw_);
    StepBias(acc_bias_, acc_c_, acc_gm_, acc_rw_);
  }
  first_ = false;
  ImuReading r;
  r.gyr_bias = device_.gyr_bias0 + gyr_bias_.gm + gyr_bias_.rw;
  r.acc_bias = device_.acc_bias0 + acc_bias_.gm + acc_bias_.rw;
  r.mag_bias_uT = device_.mag_bias_uT + body_fixed_uT_;
  const rfu::Vec3 ng = gyr_sigma_d_ * Normal3(gyr_noise_);
  const rfu::Vec3 na = acc_sigma_d_ * Normal3(acc_noise_);
  const rfu::Vec3 nm = mag_sigma_d_ * Normal3(mag_noise_);
  r.gyr =
      Finish(device_.gyr_matrix * t.gyr + device_.g_sensitivity * t.acc + r.gyr_bias + ng, gyr_c_);
  r.acc = Finish(device_.acc_matrix * t.acc + r.acc_bias + na, acc_c_);
  r.mag_uT = Finish(device_.mag_matrix * t.mag_uT + r.mag_bias_uT + nm, mag_c_);
  return r;
}

}  // namespace simgen
