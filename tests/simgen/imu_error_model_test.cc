// The IMU error model: each effect transforms a known input exactly as specified, noise statistics
// match the continuous-time parameters, each effect alone changes only what it should, and streams
// are independent.

#include "simgen/sensors/imu_error_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "simgen/core/rng.h"
#include "test_util.h"

namespace {

using rfu::Mat3;
using rfu::Vec3;
using simgen::ImuErrorModel;
using simgen::ImuErrorParams;
using simgen::ImuReading;
using simgen::ImuTruth;

const ImuTruth kTruth{Vec3(0.3, -0.2, 0.1), Vec3(1.0, -2.0, 9.5), Vec3(5.0, 20.0, -40.0)};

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

// The ziggurat's layers, wedges and tail against the normal distribution itself: the empirical CDF
// at 41 points in [-5, 5] against 0.5 erfc(-x / sqrt 2) (the Kolmogorov-Smirnov bound 1.95 / sqrt n
// is the 0.1 % level), and the two-sided tail shares beyond 1, 2, 3 and 4 sigma within 4 binomial
// standard errors. A wrong table entry, a lost sign or a missing tail fails one of them.
TEST(Rng, NormalFollowsTheNormalCdfThroughItsTails) {
  simgen::Rng rng(2026);
  constexpr int n = 1'000'000;
  std::vector<double> x(n);
  for (double& v : x) v = rng.Normal();
  std::sort(x.begin(), x.end());
  double ks = 0.0;
  for (int k = -20; k <= 20; ++k) {
    const double at = 0.25 * k;
    const double empirical =
        static_cast<double>(std::upper_bound(x.begin(), x.end(), at) - x.begin()) / n;
    ks = std::max(ks, std::abs(empirical - 0.5 * std::erfc(-at / std::sqrt(2.0))));
  }
  EXPECT_LT(ks, 1.95 / std::sqrt(static_cast<double>(n)));
  for (const double sigma : {1.0, 2.0, 3.0, 4.0}) {
    const double p = std::erfc(sigma / std::sqrt(2.0));
    const auto beyond = static_cast<double>(
        std::count_if(x.begin(), x.end(), [&](double v) { return std::abs(v) > sigma; }));
    EXPECT_NEAR(beyond / n, p, 4.0 * std::sqrt(p * (1 - p) / n)) << sigma << " sigma";
  }
  EXPECT_GT(x.back(), 4.4);  // 1e6 draws reach beyond 4.4 sigma with probability 0.99
  EXPECT_LT(x.front(), -4.4);
}

TEST(Rng, DerivedSeedsDifferPerName) {
  EXPECT_NE(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(1, "acc_noise"));
  EXPECT_NE(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(2, "gyr_noise"));
  EXPECT_EQ(simgen::DeriveSeed(1, "gyr_noise"), simgen::DeriveSeed(1, "gyr_noise"));
}

TEST(ImuErrorModel, IdealPresetReturnsTheTrueSignalsExactly) {
  ImuErrorModel m(ImuErrorParams::Ideal(), 0.0135, 5);
  const ImuReading r = m.Apply(kTruth);
  EXPECT_EQ(r.gyr, kTruth.gyr);
  EXPECT_EQ(r.acc, kTruth.acc);
  EXPECT_EQ(r.mag_uT, kTruth.mag_uT);
  EXPECT_EQ(m.SampleInstant(7), 7 * 0.0135);
}

TEST(ImuErrorModel, QuantisationAndSaturationAreExact) {
  EXPECT_EQ(ImuErrorModel::Quantise(0.26, 0.1), std::round(2.6) * 0.1);
  EXPECT_EQ(ImuErrorModel::Quantise(-0.26, 0.1), -3 * 0.1);
  EXPECT_EQ(ImuErrorModel::Quantise(0.123, 0.0), 0.123);
  EXPECT_EQ(ImuErrorModel::Saturate(40.0, 34.9), 34.9);
  EXPECT_EQ(ImuErrorModel::Saturate(-40.0, 34.9), -34.9);
  EXPECT_EQ(ImuErrorModel::Saturate(3.0, simgen::kInf), 3.0);
  // Through the model: a +-2000 dps gyro with a 1 dps LSB has the codes -2000..1999 (a signed ADC),
  // so it clamps 2500 dps to 1999 dps and -2500 to -2000, and rounds 10.4 dps.
  ImuErrorParams p;
  p.gyr.range = rfu::DegToRad(2000);
  p.gyr.lsb = rfu::DegToRad(1);
  ImuErrorModel m(p, 0.01, 1);
  const auto r = m.Apply({Vec3(rfu::DegToRad(2500), rfu::DegToRad(10.4), rfu::DegToRad(-0.6)),
                          Vec3::Zero(), Vec3::Zero()});
  EXPECT_NEAR(r.gyr.x(), rfu::DegToRad(1999), 1e-15);
  EXPECT_NEAR(r.gyr.y(), rfu::DegToRad(10), 1e-15);
  EXPECT_NEAR(r.gyr.z(), rfu::DegToRad(-1), 1e-15);
  const auto neg = m.Apply({Vec3::Constant(rfu::DegToRad(-2500)), Vec3::Zero(), Vec3::Zero()});
  EXPECT_NEAR(neg.gyr.x(), rfu::DegToRad(-2000), 1e-15);
  // Without quantisation the clamp is symmetric.
  EXPECT_EQ(ImuErrorModel::Digitise(40.0, 0.0, 34.9), 34.9);
  EXPECT_EQ(ImuErrorModel::Digitise(-40.0, 0.0, 34.9), -34.9);
  EXPECT_EQ(ImuErrorModel::Digitise(3.0, 0.0, simgen::kInf), 3.0);
  EXPECT_EQ(ImuErrorModel::Digitise(0.26, 0.1, simgen::kInf), std::round(2.6) * 0.1);
}

// The 16-bit presets' gyroscopes and accelerometers give int16 codes: anything beyond full scale
// reads INT16_MAX or INT16_MIN LSB, never +32768 (which int16 cannot hold).
TEST(ImuErrorModel, SixteenBitPresetsSaturateAtTheInt16Codes) {
  for (const auto& [name, params] : {std::pair{"mpu9250", ImuErrorParams::Mpu9250()},
                                     std::pair{"xsens_mtw", ImuErrorParams::XsensMtw()},
                                     std::pair{"trigno_avanti", ImuErrorParams::TrignoAvanti()}}) {
    for (const simgen::TriadErrorParams* t : {&params.gyr, &params.acc}) {
      const double hi = ImuErrorModel::Digitise(10.0 * t->range, t->lsb, t->range) / t->lsb;
      const double lo = ImuErrorModel::Digitise(-10.0 * t->range, t->lsb, t->range) / t->lsb;
      EXPECT_NEAR(hi, std::numeric_limits<std::int16_t>::max(), 1e-6) << name;
      EXPECT_NEAR(lo, std::numeric_limits<std::int16_t>::min(), 1e-6) << name;
    }
  }
  // The range must hold at least one code.
  ImuErrorParams bad;
  bad.acc.lsb = 1.0;
  bad.acc.range = 0.5;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(ImuErrorModel, ScaleAndCrossAxisApplyTheDrawnMatrixExactly) {
  ImuErrorParams p;
  p.acc.scale_sigma = 0.02;
  p.acc.cross_axis_sigma = 0.01;
  p.mag.scale_sigma = 0.03;
  p.mag.cross_axis_sigma = 0.02;
  ImuErrorModel m(p, 0.01, 2);
  const Mat3 A = m.device().acc_matrix;
  const Mat3 S = m.device().mag_matrix;
  // Drawn around identity with the configured spreads; soft iron is symmetric.
  EXPECT_GT((A - Mat3::Identity()).norm(), 0.0);
  EXPECT_LT((A - Mat3::Identity()).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_EQ(S, S.transpose());
  const auto r = m.Apply(kTruth);
  EXPECT_TRUE(rfutest::VecNear(r.acc, A * kTruth.acc, 1e-14));
  EXPECT_TRUE(rfutest::VecNear(r.mag_uT, S * kTruth.mag_uT, 1e-12));
  EXPECT_EQ(r.gyr, kTruth.gyr);  // the gyro was not configured
}

TEST(ImuErrorModel, GSensitivityAddsTheDrawnMatrixTimesSpecificForce) {
  ImuErrorParams p;
  p.g_sensitivity_sigma = rfu::DegToRad(0.1) / 9.80665;
  ImuErrorModel m(p, 0.01, 3);
  const auto r = m.Apply(kTruth);
  EXPECT_TRUE(rfutest::VecNear(r.gyr, kTruth.gyr + m.device().g_sensitivity * kTruth.acc, 1e-15));
  EXPECT_GT(m.device().g_sensitivity.norm(), 0.0);
}

TEST(ImuErrorModel, WhiteNoiseStdIsDensityTimesSqrtRateAndMeanIsTheDrawnBias) {
  ImuErrorParams p = ImuErrorParams::Ideal();
  p.gyr.noise_density = rfu::DegToRad(0.01);
  p.gyr.bias_sigma = Vec3::Constant(rfu::DegToRad(1.0));
  p.acc.noise_density = 300e-6 * 9.80665;
  p.acc.bias_sigma = Vec3::Constant(0.2);
  p.mag.noise_rms = 0.3;
  p.mag.bias_sigma = Vec3::Constant(2.0);
  const double period = 0.0135;
  ImuErrorModel m(p, period, 77);
  constexpr int n = 100000;
  std::vector<ImuReading> rs;
  rs.reserve(n);
  for (int i = 0; i < n; ++i) rs.push_back(m.Apply({Vec3::Zero(), Vec3::Zero(), Vec3::Zero()}));
  const double expected[3] = {p.gyr.noise_density / std::sqrt(period),
                              p.acc.noise_density / std::sqrt(period), p.mag.noise_rms};
  const Vec3 bias[3] = {m.device().gyr_bias0, m.device().acc_bias0, m.device().mag_bias_uT};
  for (int ch = 0; ch < 3; ++ch) {
    auto get = [ch](const ImuReading& r) { return ch == 0 ? r.gyr : ch == 1 ? r.acc : r.mag_uT; };
    Vec3 mean = Vec3::Zero();
    for (const auto& r : rs) mean += get(r);
    mean /= n;
    Vec3 var = Vec3::Zero();
    for (const auto& r : rs) var += (get(r) - mean).cwiseAbs2();
    var /= (n - 1);
    for (int k = 0; k < 3; ++k) {
      // Sample SD of n normals: relative SE 1/sqrt(2n) = 0.22 %; 1.5 % is ~7 sigma.
      EXPECT_NEAR(std::sqrt(var[k]), expected[ch], 0.015 * expected[ch]) << ch;
      // Mean = the drawn bias within 5 standard errors.
      EXPECT_NEAR(mean[k], bias[ch][k], 5 * expected[ch] / std::sqrt(n)) << ch;
    }
    EXPECT_GT(bias[ch].norm(), 0.0);
  }
}

TEST(ImuErrorModel, ClockErrorAndJitterMoveOnlyTheSamplingInstants) {
  ImuErrorParams p;
  p.clock_ppm_sigma = 100;
  p.jitter_sigma_s = 1e-5;
  ImuErrorModel m(p, 0.01, 4);
  const double ppm = m.device().clock_ppm;
  EXPECT_NE(ppm, 0.0);
  double max_dev = 0;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const double t = m.SampleInstant(k);
    EXPECT_EQ(m.Timestamp(k), static_cast<double>(k) * 0.01);
    max_dev = std::max(max_dev, std::abs(t - static_cast<double>(k) * 0.01 * (1 + ppm * 1e-6)));
  }
  EXPECT_GT(max_dev, 1e-5);  // jitter is there
  EXPECT_LT(max_dev, 6e-5);  // and of the configured size (6 sigma)
  EXPECT_EQ(m.Apply(kTruth).gyr, kTruth.gyr);
}

TEST(ImuErrorModel, EachEffectOnAloneChangesOnlyWhatItShould) {
  struct Effect {
    const char* name;
    void (*set)(ImuErrorParams&);
    bool gyr, acc, mag;
  };
  const Effect effects[] = {
      {"gyr noise", [](ImuErrorParams& p) { p.gyr.noise_density = 1e-3; }, true, false, false},
      {"gyr bias", [](ImuErrorParams& p) { p.gyr.bias_sigma = Vec3::Constant(1e-2); }, true, false,
       false},
      {"gyr instability", [](ImuErrorParams& p) { p.gyr.bias_instability = 1e-3; }, true, false,
       false},
      {"gyr random walk", [](ImuErrorParams& p) { p.gyr.bias_random_walk = 1e-3; }, true, false,
       false},
      {"gyr scale", [](ImuErrorParams& p) { p.gyr.scale_sigma = 0.01; }, true, false, false},
      {"gyr cross-axis", [](ImuErrorParams& p) { p.gyr.cross_axis_sigma = 0.01; }, true, false,
       false},
      {"g-sensitivity", [](ImuErrorParams& p) { p.g_sensitivity_sigma = 1e-4; }, true, false,
       false},
      {"acc noise", [](ImuErrorParams& p) { p.acc.noise_density = 1e-3; }, false, true, false},
      {"acc bias", [](ImuErrorParams& p) { p.acc.bias_sigma = Vec3::Constant(0.1); }, false, true,
       false},
      {"acc scale", [](ImuErrorParams& p) { p.acc.scale_sigma = 0.01; }, false, true, false},
      {"mag noise", [](ImuErrorParams& p) { p.mag.noise_rms = 0.2; }, false, false, true},
      {"hard iron", [](ImuErrorParams& p) { p.mag.bias_sigma = Vec3::Constant(2.0); }, false, false,
       true},
      {"soft iron", [](ImuErrorParams& p) { p.mag.cross_axis_sigma = 0.02; }, false, false, true},
  };
  for (const auto& e : effects) {
    ImuErrorParams p;
    e.set(p);
    ImuErrorModel m(p, 0.01, 21);
    bool changed_g = false, changed_a = false, changed_m = false;
    for (int i = 0; i < 50; ++i) {
      const auto r = m.Apply(kTruth);
      changed_g |= r.gyr != kTruth.gyr;
      changed_a |= r.acc != kTruth.acc;
      changed_m |= r.mag_uT != kTruth.mag_uT;
    }
    EXPECT_EQ(changed_g, e.gyr) << e.name;
    EXPECT_EQ(changed_a, e.acc) << e.name;
    EXPECT_EQ(changed_m, e.mag) << e.name;
  }
}

TEST(ImuErrorModel, TurningOneEffectOffLeavesTheOthersDrawsUnchanged) {
  const ImuErrorParams full = ImuErrorParams::Mpu9250();
  ImuErrorParams no_gyro_noise = full;
  no_gyro_noise.gyr.noise_density = 0.0;
  ImuErrorParams no_acc_bias = full;
  no_acc_bias.acc.bias_sigma = Vec3::Zero();
  ImuErrorModel a(full, 0.01, 9), b(no_gyro_noise, 0.01, 9), c(no_acc_bias, 0.01, 9);
  EXPECT_EQ(a.device().gyr_bias0, b.device().gyr_bias0);
  EXPECT_EQ(a.device().gyr_matrix, c.device().gyr_matrix);
  EXPECT_EQ(a.device().mag_matrix, b.device().mag_matrix);
  for (int i = 0; i < 100; ++i) {
    const auto ra = a.Apply(kTruth), rb = b.Apply(kTruth), rc = c.Apply(kTruth);
    EXPECT_EQ(ra.acc, rb.acc);  // accelerometer untouched by the gyro change
    EXPECT_EQ(ra.mag_uT, rb.mag_uT);
    EXPECT_EQ(ra.gyr_bias, rb.gyr_bias);
    EXPECT_EQ(ra.gyr, rc.gyr);  // gyro untouched by the accelerometer change
    EXPECT_TRUE(rfutest::VecNear(ra.acc_bias - rc.acc_bias, a.device().acc_bias0, 1e-15));
  }
}

TEST(ImuErrorModel, PresetsAndValidation) {
  for (const auto& name : ImuErrorParams::PresetNames())
    EXPECT_NO_THROW(ImuErrorParams::Preset(name).Validate()) << name;
  try {
    ImuErrorParams::Preset("bogus");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bogus"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("trigno_avanti"));
  }
  ImuErrorParams p;
  p.gyr.noise_density = -1;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("gyr.noise_density"));
  }
  // Datasheet figures in SI: 0.01 dps/sqrt(Hz), 300 ug/sqrt(Hz), 16-bit at +-2000 dps.
  const auto mpu = ImuErrorParams::Mpu9250();
  EXPECT_NEAR(mpu.gyr.noise_density, 0.01 * M_PI / 180, 1e-15);
  EXPECT_NEAR(mpu.acc.noise_density, 300e-6 * 9.80665, 1e-15);
  EXPECT_NEAR(mpu.gyr.lsb, 2000.0 / 32768.0 * M_PI / 180, 1e-15);
}

}  // namespace
