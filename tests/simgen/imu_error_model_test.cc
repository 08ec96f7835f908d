// The IMU error model: noise statistics match the continuous-time parameters, biases are what the device
// drew, streams are independent, and the ideal preset changes nothing.

#include <cmath>
#include <vector>

#include "simgen/imu_error_model.h"
#include "simgen/rng.h"
#include "test_util.h"

namespace {

using rfu::Vec3;
using simgen::ImuErrorModel;
using simgen::ImuErrorParams;

TEST(Rng, NormalHasZeroMeanUnitVarianceAndIsReproducible) {
  simgen::Rng a(123), b(123);
  double s = 0, s2 = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Normal();
    ASSERT_EQ(x, b.Normal());
    s += x;
    s2 += x * x;
  }
  // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032; bounds are ~4.5 sigma.
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.015);
}

TEST(Rng, DerivedSeedsDifferPerName) {
  EXPECT_NE(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(1, "acc_noise"));
  EXPECT_NE(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(2, "gyr_noise"));
  EXPECT_EQ(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(1, "gyr_noise"));
}

TEST(ImuErrorModel, IdealPresetReturnsTheTrueSignalsExactly) {
  ImuErrorModel m(ImuErrorParams::Ideal(), 0.0135, 5);
  Vec3 g, a, mag;
  m.Apply(Vec3(0.1, -0.2, 0.3), Vec3(0, 0, 9.81), Vec3(0, 25, -43), &g, &a, &mag);
  EXPECT_EQ(g, Vec3(0.1, -0.2, 0.3));
  EXPECT_EQ(a, Vec3(0, 0, 9.81));
  EXPECT_EQ(mag, Vec3(0, 25, -43));
}

TEST(ImuErrorModel, WhiteNoiseStdIsDensityTimesSqrtRateAndMeanIsTheDrawnBias) {
  const ImuErrorParams p = ImuErrorParams::Mpu9250();
  const double period = 0.0135;
  ImuErrorModel m(p, period, 77);
  constexpr int n = 100000;
  std::vector<Vec3> g(n), a(n), mg(n);
  Vec3 sg = Vec3::Zero(), sa = Vec3::Zero(), sm = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    m.Apply(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &g[i], &a[i], &mg[i]);
    sg += g[i];
    sa += a[i];
    sm += mg[i];
  }
  const Vec3 mean_g = sg / n, mean_a = sa / n, mean_m = sm / n;
  Vec3 vg = Vec3::Zero(), va = Vec3::Zero(), vm = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    vg += (g[i] - mean_g).cwiseAbs2();
    va += (a[i] - mean_a).cwiseAbs2();
    vm += (mg[i] - mean_m).cwiseAbs2();
  }
  const double sg_expected = p.gyr_noise_density / std::sqrt(period);
  const double sa_expected = p.acc_noise_density / std::sqrt(period);
  // The sample SD of n normal values has relative standard error 1/sqrt(2n) = 0.22%; 1.5% is ~7 sigma.
  constexpr double kSdRelTol = 0.015;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::sqrt(vg[k] / (n - 1)), sg_expected, kSdRelTol * sg_expected);
    EXPECT_NEAR(std::sqrt(va[k] / (n - 1)), sa_expected, kSdRelTol * sa_expected);
    EXPECT_NEAR(std::sqrt(vm[k] / (n - 1)), p.mag_noise_rms_uT, kSdRelTol * p.mag_noise_rms_uT);
    // Means: the device's bias, within 5 standard errors of the mean.
    EXPECT_NEAR(mean_g[k], m.device().gyr_bias[k], 5 * sg_expected / std::sqrt(n));
    EXPECT_NEAR(mean_a[k], m.device().acc_bias[k], 5 * sa_expected / std::sqrt(n));
    EXPECT_NEAR(mean_m[k], m.device().mag_bias_uT[k], 5 * p.mag_noise_rms_uT / std::sqrt(n));
  }
  EXPECT_GT(m.device().gyr_bias.norm(), 0.0);
}

TEST(ImuErrorModel, TurningOneEffectOffLeavesTheOthersDrawsUnchanged) {
  ImuErrorParams full = ImuErrorParams::Mpu9250();
  ImuErrorParams no_gyro_noise = full;
  no_gyro_noise.gyr_noise_density = 0.0;
  ImuErrorParams no_acc_bias = full;
  no_acc_bias.acc_bias_sigma = Vec3::Zero();
  ImuErrorModel a(full, 0.01, 9), b(no_gyro_noise, 0.01, 9), c(no_acc_bias, 0.01, 9);
  for (int i = 0; i < 100; ++i) {
    Vec3 ga, aa, ma, gb, ab, mb, gc, ac, mc;
    a.Apply(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &ga, &aa, &ma);
    b.Apply(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &gb, &ab, &mb);
    c.Apply(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &gc, &ac, &mc);
    EXPECT_EQ(aa, ab);                                 // accelerometer untouched by the gyro change
    EXPECT_EQ(ma, mb);
    EXPECT_EQ(gb, a.device().gyr_bias);                // gyro: bias only
    EXPECT_EQ(ga, gc);                                 // gyro untouched by the accelerometer change
    EXPECT_TRUE(rfutest::VecNear(ac - aa, -a.device().acc_bias, 1e-12));  // only the bias left (rounding)
  }
}

TEST(ImuErrorModel, PresetsAndValidation) {
  EXPECT_NO_THROW(ImuErrorParams::Preset("ideal"));
  try {
    ImuErrorParams::Preset("bogus");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bogus"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("mpu9250"));
  }
  ImuErrorParams p;
  p.gyr_noise_density = -1;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  // Datasheet figures in SI: 0.01 dps/sqrt(Hz), 300 ug/sqrt(Hz).
  EXPECT_NEAR(ImuErrorParams::Mpu9250().gyr_noise_density, 0.01 * M_PI / 180, 1e-15);
  EXPECT_NEAR(ImuErrorParams::Mpu9250().acc_noise_density, 300e-6 * 9.80665, 1e-15);
}

}  // namespace
