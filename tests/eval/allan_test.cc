// Noise statistics of the simulated IMU recover the configured continuous-time parameters: Allan
// deviation gives the white-noise density and the rate random walk; the autocorrelation of the
// Gauss-Markov bias gives its correlation time.

#include "eval/allan.h"

#include <cmath>

#include "simgen/sensors/imu_error_model.h"
#include "test_util.h"

namespace {

using simgen::ImuErrorModel;
using simgen::ImuErrorParams;

std::vector<double> StaticGyroX(const ImuErrorParams& p, double dt, std::size_t n,
                                std::uint64_t seed, std::vector<double>* bias = nullptr) {
  ImuErrorModel m(p, dt, seed);
  std::vector<double> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto r = m.Apply({rfu::Vec3::Zero(), rfu::Vec3::Zero(), rfu::Vec3::Zero()});
    out.push_back(r.gyr.x());
    if (bias) bias->push_back(r.gyr_bias.x());
  }
  return out;
}

TEST(Allan, ExactOnAKnownSequence) {
  // Rate alternating +1, -1: theta = 1, 0, 1, 0 ... ; at m = 1 every second difference is +-2, so
  // AVAR = 4 / (2 tau^2) = 2 with tau = 1 -> ADEV = sqrt(2). At m = 2 the differences vanish.
  std::vector<double> x;
  for (int i = 0; i < 100; ++i) x.push_back(i % 2 ? -1.0 : 1.0);
  const auto a = eval::AllanDeviation(x, 1.0, {1.0, 2.0});
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a[0].adev, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(a[1].adev, 0.0);
}

TEST(Allan, RecoversWhiteNoiseDensityAndRateRandomWalk) {
  ImuErrorParams p;
  p.gyr.noise_density = rfu::DegToRad(0.01);  // 0.01 dps/sqrt(Hz)
  p.gyr.bias_random_walk =
      rfu::DegToRad(0.003);  // 0.003 dps/sqrt(s): crossover at sqrt(3) N/K = 6 s
  const double dt = 0.01;
  const std::size_t n = 2'000'000;  // 20000 s at 100 Hz
  const auto x = StaticGyroX(p, dt, n, 3);
  const auto points = eval::AllanDeviation(x, dt, eval::LogTaus(0.05, 1000, 5));
  // At tau = 0.1 s white noise dominates: sigma = N / sqrt(tau) (the RW adds K^2 tau / 3 = 1e-4 of
  // it).
  const auto at = eval::AllanDeviation(x, dt, {0.1});
  ASSERT_EQ(at.size(), 1u);
  // Statistical tolerance: ~200000 independent clusters -> 0.2 % (1 sigma); 3 % covers it with
  // margin.
  EXPECT_NEAR(at[0].adev * std::sqrt(0.1), p.gyr.noise_density, 0.03 * p.gyr.noise_density);
  const auto fit = eval::FitWhiteAndRandomWalk(points);
  EXPECT_NEAR(fit.white_density, p.gyr.noise_density, 0.03 * p.gyr.noise_density);
  // K comes from the long taus (hundreds of independent clusters at 30-100 s, tens at 1000 s): 15
  // %.
  EXPECT_NEAR(fit.random_walk, p.gyr.bias_random_walk, 0.15 * p.gyr.bias_random_walk);
}

TEST(Allan, GaussMarkovCorrelationTimeFromTheAutocorrelation) {
  ImuErrorParams p;
  p.gyr.bias_instability = rfu::DegToRad(0.05);
  p.gyr.bias_correlation_time_s = 5.0;
  const double dt = 0.05;
  const std::size_t n = 400'000;  // 20000 s = 4000 correlation times
  std::vector<double> bias;
  StaticGyroX(p, dt, n, 8, &bias);
  const auto acf = eval::Autocorrelation(bias, 400);
  // First lag at which the ACF drops below 1/e: tau_c (exp(-L dt / tau_c) = 1/e).
  std::size_t lag = 0;
  while (lag < acf.size() && acf[lag] > std::exp(-1.0)) ++lag;
  const double tau_est = static_cast<double>(lag) * dt;
  // The ACF estimate at lag tau_c from 4000 correlation times has SD ~ 0.015 -> ~4 % in tau; 12 %
  // bound.
  EXPECT_NEAR(tau_est, 5.0, 0.6);
  // The process is stationary with the configured SD (relative SE ~ sqrt(tau_c / T) = 1.6 %; 6 %
  // bound).
  double s2 = 0;
  for (const double b : bias) s2 += b * b;
  EXPECT_NEAR(std::sqrt(s2 / static_cast<double>(n)), p.gyr.bias_instability,
              0.06 * p.gyr.bias_instability);
}

}  // namespace
