#pragma once
// Virtual IMU error model (docs/scenarios.md, "IMU error model").
//
// Per IMU, per channel triad (gyroscope, accelerometer, magnetometer) and axis, with
// continuous-time parameters discretised here and only here (Gazebo/Kalibr/OpenVINS convention):
//   white noise          sigma_d = ND * sqrt(f_s)                (magnetometer: RMS per sample)
//   constant bias        b_dev ~ N(0, bias_sigma^2), drawn once per device (device-to-device
//   spread) turn-on bias         b_on ~ N(0, turn_on_sigma^2), drawn per device and trial
//   (run-to-run repeatability) bias instability     first-order Gauss-Markov: b[k+1] = phi b[k] +
//   sigma_gm sqrt(1 - phi^2) w, phi = exp(-dt/tau) bias random walk     b[k+1] = b[k] + sigma_rw
//   sqrt(dt) w scale and cross-axis M = diag(1 + s) + E (E: off-diagonal cross-axis sensitivities),
//   drawn per device g-sensitivity        gyro += G f (G drawn per device) [rad/s per m/s^2]
//   quantisation and saturation (applied last): a signed ADC with step lsb and full scale range,
//   codes -N..N-1
//                        with N = range / lsb (16 bit: N = 32768, so +range itself is one LSB out
//                        of reach)
//   magnetometer         hard iron (the turn-on bias) and soft iron (symmetric I + S) instead of
//   scale/cross-axis timing               device clock error (ppm, per device) and white timing
//   jitter of the sampling instants
// The measurement is
//   gyr = Q(Sat(M_g w + G f + b_g(t) + n_g)),  acc = Q(Sat(M_a f + b_a(t) + n_a)),  mag = Q(Sat(S_m
//   m + h + n_m)).
// Every source has its own seeded stream, so switching one effect off never changes another's
// draws. Device parameters (matrices, constant biases, g-sensitivity, clock) come from the device
// seed, the same for every trial of a scenario (the paper used the same two IMUs throughout);
// power-up biases, bias processes, noise and jitter come from the trial seed.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rfu/quat.h"
#include "simgen/core/rng.h"

namespace simgen {

inline constexpr double kStandardGravity = 9.80665;  // datasheets give accelerometer figures in g
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// One sensor triad. Units: gyro rad/s, accelerometer m/s^2, magnetometer uT ("unit" below).
struct TriadErrorParams {
  double noise_density = 0.0;  // [unit/sqrt(Hz)] (magnetometer: unused, see noise_rms)
  double noise_rms = 0.0;      // [unit] RMS per sample (magnetometer)
  rfu::Vec3 bias_sigma =
      rfu::Vec3::Zero();  // constant bias / hard iron of a device, 1 sigma per axis [unit]
  rfu::Vec3 turn_on_sigma =
      rfu::Vec3::Zero();          // run-to-run (power-up) bias repeatability, 1 sigma [unit]
  double bias_instability = 0.0;  // Gauss-Markov steady-state 1 sigma [unit]
  double bias_correlation_time_s = 100.0;  // Gauss-Markov correlation time [s]
  double bias_random_walk = 0.0;           // random-walk density [unit/sqrt(s)]
  double scale_sigma = 0.0;  // scale-factor error, 1 sigma [-] (magnetometer: soft-iron diagonal)
  double cross_axis_sigma =
      0.0;  // cross-axis sensitivity, 1 sigma [-] (magnetometer: soft-iron off-diagonal, symmetric)
  double lsb = 0.0;     // quantisation step [unit]; 0: none
  double range = kInf;  // full scale [unit], the datasheet's +-range: outputs lie in
                        // [-range, range - lsb] (range with lsb 0); inf: none
  void Validate(
      const std::string& where) const;  // throws std::invalid_argument naming where.field and value
};

struct ImuErrorParams {
  TriadErrorParams gyr;
  TriadErrorParams acc;
  TriadErrorParams mag;
  double g_sensitivity_sigma =
      0.0;                       // gyro g-sensitivity, 1 sigma per matrix element [rad/s per m/s^2]
  double clock_ppm_sigma = 0.0;  // device clock rate error, 1 sigma [ppm]
  double jitter_sigma_s = 0.0;   // white jitter of the sampling instants, 1 sigma [s]

  // Throws std::invalid_argument naming the field and value.
  void Validate() const;

  // Presets (sources in docs/scenarios.md).
  static ImuErrorParams Ideal();
  static ImuErrorParams Mpu9250();   // InvenSense MPU-9250 datasheet, raw consumer MEMS
  static ImuErrorParams XsensMtw();  // Xsens MTw Awinda class, factory calibrated research wearable
  static ImuErrorParams
  TrignoAvanti();  // Delsys Trigno Avanti (the paper's IMU), calibrated to the paper
  static std::vector<std::string> PresetNames();
  // Lookup by name; throws std::invalid_argument naming the value and the known presets.
  static ImuErrorParams Preset(const std::string& name);
};

// What one device drew and its biases' current state: the truth a user needs to attribute an error.
struct ImuDevice {
  rfu::Mat3 gyr_matrix = rfu::Mat3::Identity();  // M_g (scale + cross-axis)
  rfu::Mat3 acc_matrix = rfu::Mat3::Identity();  // M_a
  rfu::Mat3 mag_matrix = rfu::Mat3::Identity();  // soft iron S_m
  rfu::Mat3 g_sensitivity = rfu::Mat3::Zero();   // G [rad/s per m/s^2]
  rfu::Vec3 gyr_bias0 = rfu::Vec3::Zero();  // constant + this trial's turn-on bias [rad/s], [m/s^2]
  rfu::Vec3 acc_bias0 = rfu::Vec3::Zero();
  rfu::Vec3 mag_bias_uT = rfu::Vec3::Zero();
  double clock_ppm = 0.0;  // clock rate error [ppm]
};

// The exact signals at one sample, and what the device reports.
struct ImuTruth {
  rfu::Vec3 gyr;     // w_WS_S [rad/s]
  rfu::Vec3 acc;     // specific force [m/s^2]
  rfu::Vec3 mag_uT;  // m in S [uT]
};
struct ImuReading {
  rfu::Vec3 gyr, acc, mag_uT;
  rfu::Vec3 gyr_bias, acc_bias, mag_bias_uT;  // the total additive bias in effect (truth)
};

class ImuErrorModel {
 public:
  // `device_seed`: this IMU's own seed (the same in every trial); `trial_seed`: this IMU in this
  // trial. `sample_period_s` is the nominal period.
  ImuErrorModel(const ImuErrorParams& params, double sample_period_s, std::uint64_t device_seed,
                std::uint64_t trial_seed);
  // One seed for both (tests, single-trial use).
  ImuErrorModel(const ImuErrorParams& params, double sample_period_s, std::uint64_t seed)
      : ImuErrorModel(params, sample_period_s, seed, seed) {}
  const ImuDevice& device() const { return device_; }
  const ImuErrorParams& params() const { return params_; }

  // Physical sampling instant of sample k [s]: k T (1 + ppm 1e-6) + jitter_k. The device stamps it
  // k T. Call once per k, in order (the jitter stream advances).
  double SampleInstant(std::uint64_t k);
  // The device's timestamp of sample k [s].
  double Timestamp(std::uint64_t k) const { return static_cast<double>(k) * period_s_; }

  // A field that moves with the sensor (a magnet on the housing), constant in S [uT]: it adds to
  // the hard iron, and the reported mag bias includes it.
  void SetBodyFixedField(const rfu::Vec3& m_S_uT) { body_fixed_uT_ = m_S_uT; }

  // Applies the model to the exact signals of the next sample (advances bias processes and noise).
  ImuReading Apply(const ImuTruth& truth);

  // The pieces, public for tests that check each transform exactly.
  static double Quantise(double v, double lsb);
  static double Saturate(double v, double range);
  // The ADC: v rounded to a code of step `lsb` and clamped to the codes -N..N-1 of full scale
  // `range` (N = range / lsb, e.g. 32768 for 16 bit: two's complement has one code more below zero
  // than above); with lsb 0, Saturate(v, range).
  static double Digitise(double v, double lsb, double range);

 private:
  struct BiasProcess {
    rfu::Vec3 gm = rfu::Vec3::Zero();
    rfu::Vec3 rw = rfu::Vec3::Zero();
  };
  // What a triad's per-sample steps use, computed once from its parameters and the period: the
  // ADC's codes per sign, the Gauss-Markov factor and weight, the random walk's weight.
  struct TriadConstants {
    double lsb = 0.0, range = kInf;
    double codes = 0.0;  // floor(range / lsb + 1e-9) (lsb > 0)
    bool gm_on = false, rw_on = false;
    double gm_phi = 0.0, gm_weight = 0.0, rw_weight = 0.0;
    TriadConstants() = default;
    TriadConstants(const TriadErrorParams& p, double dt);
  };
  static rfu::Vec3 Finish(const rfu::Vec3& v, const TriadConstants& c);
  static void StepBias(BiasProcess& b, const TriadConstants& c, Rng& gm, Rng& rw);

  ImuErrorParams params_;
  double period_s_;
  TriadConstants gyr_c_, acc_c_, mag_c_;
  double gyr_sigma_d_ = 0.0, acc_sigma_d_ = 0.0, mag_sigma_d_ = 0.0;
  ImuDevice device_;
  BiasProcess gyr_bias_, acc_bias_;
  rfu::Vec3 body_fixed_uT_ = rfu::Vec3::Zero();
  bool first_ = true;
  Rng gyr_noise_, acc_noise_, mag_noise_;
  Rng gyr_gm_, gyr_rw_, acc_gm_, acc_rw_;
  Rng jitter_;
};

}  // namespace simgen
