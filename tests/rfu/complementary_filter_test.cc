// Tests of TriadInit, the complementary filter and the filter factory (rfu/filter.h,
// rfu/complementary_filter.h).
//
// Ideal sensor data follow docs/conventions.md: at rest acc = q_WS* (0, 0, g), mag = q_WS* m_W with
// the default field m_W = 50 (0, cos 60, -sin 60) uT. That field has no East component, so the
// filter's frame E (x East, y magnetic North, z Up) coincides with W and every estimate can be
// compared with q_WS directly.

#include "rfu/complementary_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rfu/filter.h"
#include "rfu/imu.h"
#include "rfu/quat.h"
#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::ComplementaryFilter;
using rfu::ComplementaryParams;
using rfu::kPi;
using rfu::Quat;
using rfu::TriadStatus;
using rfu::Vec3;
using rfutest::SameRotation;
using rfutest::VecNear;

// TRIAD from exact vectors: a few cross products, normalisations and a matrix-to-quaternion
// conversion, each a few ulps; 1e-12 rad is ~1e4 ulps and still 1e9 times below a one-degree
// mistake.
constexpr double kTriadTol = 1e-12;
// Perfect data for 20 s at 100 Hz: the strapdown step is exact for a constant body rate and the
// corrections see zero error, so only rounding accumulates (~2000 steps x ~1e-16 rad).
constexpr double kPerfectDataTol = 1e-9;
// The documented corrections shrink an error by exactly exp(-dt/tau) per sample; the measured decay
// may differ from the closed form only by rounding (2000 steps x ~1e-16).
constexpr double kDecayTol = 1e-9;
// An angle that must stay untouched (only rotations about other axes are applied): rounding only.
constexpr double kUntouchedTol = 1e-12;

constexpr double kDt = 0.01;  // 100 Hz

const Vec3 kUpForce(0.0, 0.0, rfu::kGravity);  // specific force at rest, in W [m/s^2]

Vec3 EarthField() {
  const double inc = rfu::DegToRad(60.0);
  return 50.0 * Vec3(0.0, std::cos(inc), -std::sin(inc));  // [uT]
}

Vec3 IdealAcc(const Quat& q_WS) { return q_WS.conjugate() * kUpForce; }
Vec3 IdealMag(const Quat& q_WS) { return q_WS.conjugate() * EarthField(); }

Quat Rz(double a) { return rfu::QuatFromAxisAngle(Vec3::UnitZ(), a); }
Quat Rx(double a) { return rfu::QuatFromAxisAngle(Vec3::UnitX(), a); }

// Angle between the estimated and the true up direction, both expressed in S [rad].
double InclinationError(const Quat& q_ES, const Quat& q_WS) {
  const Vec3 up_est = q_ES.conjugate() * Vec3::UnitZ();
  const Vec3 up_true = q_WS.conjugate() * Vec3::UnitZ();
  return std::atan2(up_est.cross(up_true).norm(), up_est.dot(up_true));
}

// Error rotation expressed in E (= W): q_ES = err * q_WS.
Vec3 ErrorRotationVector(const Quat& q_ES, const Quat& q_WS) {
  return rfu::RotationVector(q_ES * q_WS.conjugate());
}

// A sensor orientation that is tilted and yawed, so that no axis is special.
Quat StaticPose() {
  return rfu::QuatFromAxisAngle(Vec3(0.3, -0.4, 0.2), rfu::DegToRad(35.0)) *
         Rz(rfu::DegToRad(-70.0));
}

// ---------------------------------------------------------------------------------------------------------
// TRIAD
// ---------------------------------------------------------------------------------------------------------

TEST(TriadInit, IdealSamplesGiveTrueOrientation) {
  std::mt19937_64 rng(31);
  for (int i = 0; i < 200; ++i) {
    const Quat q_WS = rfutest::RandomQuat(rng);
    TriadStatus st = TriadStatus::kNoGravity;
    const Quat q = rfu::TriadInit(IdealAcc(q_WS), IdealMag(q_WS), &st);
    EXPECT_EQ(st, TriadStatus::kOk);
    EXPECT_TRUE(SameRotation(q, q_WS, kTriadTol));
  }
}

TEST(TriadInit, TextbookPoses) {
  // Level, x East: identity.
  EXPECT_TRUE(SameRotation(rfu::TriadInit(kUpForce, EarthField()), Quat::Identity(), kTriadTol));
  // Level, sensor x pointing North (yawed +90 deg): the field (North, down) reads along +x_S and
  // -z_S.
  const Vec3 mag_S =
      50.0 * Vec3(std::cos(rfu::DegToRad(60.0)), 0.0, -std::sin(rfu::DegToRad(60.0)));
  EXPECT_TRUE(SameRotation(rfu::TriadInit(kUpForce, mag_S), Rz(kPi / 2.0), kTriadTol));
  // Upside down (rotated 180 deg about x_W): the accelerometer reads -g on z.
  const Quat flipped = Rx(kPi);
  EXPECT_TRUE(SameRotation(rfu::TriadInit(-kUpForce, IdealMag(flipped)), flipped, kTriadTol));
}

TEST(TriadInit, UsesDirectionsOnly) {
  // Scaled acc (a moving sensor's norm differs from g) and a weaker field give the same
  // orientation.
  const Quat q_WS = StaticPose();
  EXPECT_TRUE(
      SameRotation(rfu::TriadInit(1.7 * IdealAcc(q_WS), 0.4 * IdealMag(q_WS)), q_WS, kTriadTol));
}

TEST(TriadInit, ZeroAccGivesNoGravityIdentity) {
  TriadStatus st = TriadStatus::kOk;
  const Quat q = rfu::TriadInit(Vec3::Zero(), EarthField(), &st);
  EXPECT_EQ(st, TriadStatus::kNoGravity);
  EXPECT_TRUE(q.coeffs().allFinite());
  EXPECT_TRUE(SameRotation(q, Quat::Identity(), 0.0));
}

TEST(TriadInit, FieldParallelToGravityGivesNoHeadingButCorrectGravity) {
  const Quat q_WS = StaticPose();
  const Vec3 acc = IdealAcc(q_WS);
  for (const Vec3& mag :
       {Vec3(30.0 * acc.normalized()), Vec3(-45.0 * acc.normalized()), Vec3(Vec3::Zero())}) {
    TriadStatus st = TriadStatus::kOk;
    const Quat q = rfu::TriadInit(acc, mag, &st);
    EXPECT_EQ(st, TriadStatus::kNoHeading) << mag.transpose();
    ASSERT_TRUE(q.coeffs().allFinite()) << mag.transpose();
    // Gravity is still right: the measured up direction maps onto z_E.
    EXPECT_TRUE(VecNear(q * acc.normalized(), Vec3::UnitZ(), kTriadTol)) << mag.transpose();
    EXPECT_NEAR(InclinationError(q, q_WS), 0.0, kTriadTol) << mag.transpose();
  }
}

// ---------------------------------------------------------------------------------------------------------
// Filter on perfect data
// ---------------------------------------------------------------------------------------------------------

TEST(ComplementaryFilter, FirstSampleInitialisesByTriad) {
  const Quat q_WS = StaticPose();
  ComplementaryFilter f;
  EXPECT_FALSE(f.initialized());
  // A huge gyro value on the first sample must not be integrated.
  f.Update(Vec3(5.0, -3.0, 2.0), IdealAcc(q_WS), IdealMag(q_WS), 1.0);
  EXPECT_TRUE(f.initialized());
  EXPECT_TRUE(SameRotation(f.q_ES(), q_WS, kTriadTol));
  EXPECT_NEAR(f.mag_ref_norm_uT(), 50.0, 1e-12);
  EXPECT_NEAR(f.mag_ref_dip_rad(), rfu::DegToRad(60.0), kTriadTol);
}

TEST(ComplementaryFilter, PerfectDataAlongConstantRateMotionStaysExact) {
  // Constant body rate about a tilted axis: q_WS(t) = q0 * exp(w_S t) (a fixed body axis is fixed
  // in the world too). Ideal acc and mag are generated from the exact orientation.
  const Quat q0 = StaticPose();
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  const double rate = 1.2;  // rad/s: 24 rad over the run, several full turns
  const Vec3 w_S = rate * axis;
  ComplementaryFilter f;
  double max_err = 0.0;
  const int n = 2001;  // 20 s
  for (int i = 0; i < n; ++i) {
    const double t = i * kDt;
    const Quat q_WS = q0 * Quat(Eigen::AngleAxisd(rate * t, axis));
    f.Update(w_S, IdealAcc(q_WS), IdealMag(q_WS), kDt);
    max_err = std::max(max_err, rfu::AngleBetween(f.q_ES(), q_WS));
    if (i > 0) {
      // Ideal data: both sensors fully trusted.
      EXPECT_NEAR(f.last_acc_weight(), 1.0, 1e-9);
      EXPECT_NEAR(f.last_mag_weight(), 1.0, 1e-9);
    }
  }
  EXPECT_LT(max_err, kPerfectDataTol);
}

TEST(ComplementaryFilter, PerfectDataWithGyroOnlyWhenAccAndMagAreUnusable) {
  // Rates alone over 2 s with acc far from g (weight 0) and mag far from the reference (weight 0):
  // the result is the pure strapdown integration, still exact for a constant body rate.
  const Quat q0 = StaticPose();
  const Vec3 axis = Vec3(-0.6, 0.2, 0.5).normalized();
  const double rate = 0.8;
  ComplementaryFilter f;
  f.Update(Vec3::Zero(), IdealAcc(q0), IdealMag(q0), kDt);
  for (int i = 1; i <= 200; ++i) {
    const Quat q_WS = q0 * Quat(Eigen::AngleAxisd(rate * i * kDt, axis));
    f.Update(rate * axis, 3.0 * IdealAcc(q_WS), 3.0 * IdealMag(q_WS), kDt);
    EXPECT_EQ(f.last_acc_weight(), 0.0);
    EXPECT_EQ(f.last_mag_weight(), 0.0);
  }
  const Quat q_end = q0 * Quat(Eigen::AngleAxisd(rate * 200 * kDt, axis));
  EXPECT_TRUE(SameRotation(f.q_ES(), q_end, kPerfectDataTol));
}

// ---------------------------------------------------------------------------------------------------------
// Heading and inclination corrections
// ---------------------------------------------------------------------------------------------------------

TEST(ComplementaryFilter, HeadingErrorDecaysWithMagTimeConstant) {
  const ComplementaryParams params;  // defaults: mag_time_constant_s = 4 s
  const double tau = params.mag_time_constant_s;
  const double delta = rfu::DegToRad(20.0);
  const Quat q_WS = StaticPose();
  ComplementaryFilter f(params);
  // First sample: the field is turned 20 deg in heading (about the vertical). TRIAD then believes
  // the sensor is yawed by -20 deg: q_ES = Rz(-20 deg) q_WS.
  f.Update(Vec3::Zero(), IdealAcc(q_WS), q_WS.conjugate() * (Rz(delta) * EarthField()), kDt);
  ASSERT_TRUE(VecNear(ErrorRotationVector(f.q_ES(), q_WS), Vec3(0.0, 0.0, -delta), kTriadTol));

  const int n = static_cast<int>(std::lround(5.0 * tau / kDt));  // five time constants
  double previous = delta;
  for (int k = 1; k <= n; ++k) {
    f.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
    const Vec3 err = ErrorRotationVector(f.q_ES(), q_WS);
    // The error stays a pure rotation about the vertical, with the same sign, shrinking every
    // sample.
    EXPECT_NEAR(err.x(), 0.0, kUntouchedTol) << k;
    EXPECT_NEAR(err.y(), 0.0, kUntouchedTol) << k;
    const double e = -err.z();
    ASSERT_GT(e, 0.0) << k;
    ASSERT_LT(e, previous) << k;
    previous = e;
    EXPECT_NEAR(e, delta * std::exp(-k * kDt / tau), kDecayTol) << k;
    EXPECT_NEAR(InclinationError(f.q_ES(), q_WS), 0.0, kUntouchedTol) << k;
  }
  // After five time constants: exp(-5) = 0.67 % of the initial error remains.
  EXPECT_LT(previous, 0.01 * delta);
  EXPECT_GT(previous, 0.005 * delta);
}

TEST(ComplementaryFilter, InclinationErrorDecaysWithAccTimeConstant) {
  const ComplementaryParams params;  // defaults: acc_time_constant_s = 2 s
  const double tau = params.acc_time_constant_s;
  const double delta = rfu::DegToRad(20.0);
  const Quat q_WS = StaticPose();
  // First sample as if the world were tilted by 20 deg about East: both acc and mag turned by Rx(20
  // deg) in W. TRIAD then gives q_ES = Rx(-20 deg) q_WS: a pure tilt error, no heading error.
  const Quat tilt = Rx(delta);
  ComplementaryFilter f(params);
  f.Update(Vec3::Zero(), q_WS.conjugate() * (tilt * kUpForce),
           q_WS.conjugate() * (tilt * EarthField()), kDt);
  ASSERT_TRUE(VecNear(ErrorRotationVector(f.q_ES(), q_WS), Vec3(-delta, 0.0, 0.0), kTriadTol));
  ASSERT_NEAR(InclinationError(f.q_ES(), q_WS), delta, kTriadTol);

  const int n = static_cast<int>(std::lround(5.0 * tau / kDt));
  double previous = delta;
  for (int k = 1; k <= n; ++k) {
    f.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
    const double e = InclinationError(f.q_ES(), q_WS);
    ASSERT_LT(e, previous) << k;
    previous = e;
    EXPECT_NEAR(e, delta * std::exp(-k * kDt / tau), kDecayTol) << k;
    // The correction turns about East only: no heading error appears.
    const Vec3 err = ErrorRotationVector(f.q_ES(), q_WS);
    EXPECT_NEAR(err.y(), 0.0, kUntouchedTol) << k;
    EXPECT_NEAR(err.z(), 0.0, kUntouchedTol) << k;
    EXPECT_LT(err.x(), 0.0) << k;
  }
  EXPECT_LT(previous, 0.01 * delta);
  EXPECT_GT(previous, 0.005 * delta);
}

TEST(ComplementaryFilter, DisturbedFieldNormGetsZeroWeightAndLeavesHeading) {
  const Quat q_WS = StaticPose();
  // A field turned 30 deg in heading: with the right norm it would pull the heading away...
  const Vec3 turned = q_WS.conjugate() * (Rz(rfu::DegToRad(30.0)) * EarthField());
  {
    ComplementaryFilter control;
    control.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
    for (int k = 0; k < 500; ++k) control.Update(Vec3::Zero(), IdealAcc(q_WS), turned, kDt);
    EXPECT_NEAR(control.last_mag_weight(), 1.0, 1e-9);
    EXPECT_GT(rfu::AngleBetween(control.q_ES(), q_WS), rfu::DegToRad(10.0));
  }
  // ...but at twice the reference norm it gets weight 0 and the heading does not move.
  ComplementaryFilter f;
  f.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
  for (int k = 0; k < 1000; ++k) {
    f.Update(Vec3::Zero(), IdealAcc(q_WS), 2.0 * turned, kDt);
    EXPECT_EQ(f.last_mag_weight(), 0.0) << k;
    EXPECT_NEAR(f.last_acc_weight(), 1.0, 1e-9) << k;
  }
  EXPECT_TRUE(SameRotation(f.q_ES(), q_WS, kUntouchedTol));
}

TEST(ComplementaryFilter, DisturbedFieldDipGetsZeroWeight) {
  // Same norm, dip 80 deg instead of 60 deg (beyond the 10 deg tolerance) and turned 30 deg in
  // heading.
  const Quat q_WS = StaticPose();
  const double dip = rfu::DegToRad(80.0);
  const Vec3 steep_W = Rz(rfu::DegToRad(30.0)) * (50.0 * Vec3(0.0, std::cos(dip), -std::sin(dip)));
  ComplementaryFilter f;
  f.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
  for (int k = 0; k < 1000; ++k) {
    f.Update(Vec3::Zero(), IdealAcc(q_WS), q_WS.conjugate() * steep_W, kDt);
    EXPECT_EQ(f.last_mag_weight(), 0.0) << k;
  }
  EXPECT_TRUE(SameRotation(f.q_ES(), q_WS, kUntouchedTol));
}

TEST(ComplementaryFilter, HeadingCorrectionNeverChangesInclination) {
  // Start exact; then the accelerometer is unusable (|acc| = 2 g: weight 0) and the field is wrong:
  // turned 40 deg in heading and 5 deg less steep (within the dip tolerance, so it is used). Only
  // the heading correction acts; whatever it does, the estimated up direction must stay the true
  // one.
  const Quat q_WS = StaticPose();
  const Vec3 wrong_W = Rz(rfu::DegToRad(40.0)) * (Rx(rfu::DegToRad(5.0)) * EarthField());
  ComplementaryFilter f;
  f.Update(Vec3::Zero(), IdealAcc(q_WS), IdealMag(q_WS), kDt);
  for (int k = 0; k < 2000; ++k) {
    f.Update(Vec3::Zero(), 2.0 * IdealAcc(q_WS), q_WS.conjugate() * wrong_W, kDt);
    ASSERT_EQ(f.last_acc_weight(), 0.0) << k;
    ASSERT_GT(f.last_mag_weight(), 0.0) << k;
    EXPECT_NEAR(InclinationError(f.q_ES(), q_WS), 0.0, kUntouchedTol) << k;
  }
  // The heading did move (by most of the 40 deg after 20 s = 5 time constants), about the vertical
  // only.
  const Vec3 err = ErrorRotationVector(f.q_ES(), q_WS);
  EXPECT_GT(std::abs(err.z()), rfu::DegToRad(30.0));
  EXPECT_NEAR(err.head<2>().norm(), 0.0, kUntouchedTol);
}

// ---------------------------------------------------------------------------------------------------------
// Streaming vs batch, reset
// ---------------------------------------------------------------------------------------------------------

rfu::ImuSeries NoisyRecording() {
  // Varying motion with noise and jittered sampling (13.5 ms nominal), all from a fixed seed.
  std::mt19937_64 rng(41);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  rfu::ImuSeries imu;
  Quat q_WS = StaticPose();
  double t = 0.0;
  for (int i = 0; i < 1500; ++i) {
    const Vec3 w_S(std::sin(0.7 * t), 0.5 * std::cos(1.3 * t), 0.8 * std::sin(0.4 * t + 1.0));
    imu.t_s.push_back(t);
    imu.gyr.push_back(w_S + 0.01 * Vec3(n(rng), n(rng), n(rng)));
    imu.acc.push_back(IdealAcc(q_WS) + 0.3 * Vec3(n(rng), n(rng), n(rng)));
    imu.mag_uT.push_back(IdealMag(q_WS) + 2.0 * Vec3(n(rng), n(rng), n(rng)));
    const double dt = 0.0135 + jitter(rng);
    q_WS = rfu::IntegrateBodyRate(q_WS, w_S, dt);
    t += dt;
  }
  return imu;
}

TEST(ComplementaryFilter, StreamingEqualsBatchBitForBit) {
  const rfu::ImuSeries imu = NoisyRecording();
  ComplementaryFilter streaming;
  std::vector<Quat> stream;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    // The first sample only initialises, so any dt may be passed with it.
    const double dt = i == 0 ? 0.0135 : imu.t_s[i] - imu.t_s[i - 1];
    streaming.Update(imu.gyr[i], imu.acc[i], imu.mag_uT[i], dt);
    stream.push_back(streaming.q_ES());
  }
  // A filter that has already run on other data: EstimateBatch resets it first.
  const auto batch_filter = rfu::MakeFilter("complementary");
  for (int k = 0; k < 50; ++k)
    batch_filter->Update(Vec3(1.0, 0.0, 0.0), kUpForce, EarthField(), kDt);
  const std::vector<Quat> batch = rfu::EstimateBatch(*batch_filter, imu);
  ASSERT_EQ(batch.size(), stream.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    ASSERT_EQ(batch[i].w(), stream[i].w()) << i;
    ASSERT_EQ(batch[i].x(), stream[i].x()) << i;
    ASSERT_EQ(batch[i].y(), stream[i].y()) << i;
    ASSERT_EQ(batch[i].z(), stream[i].z()) << i;
  }
  // And a second batch run over the same filter repeats itself.
  const std::vector<Quat> again = rfu::EstimateBatch(*batch_filter, imu);
  for (std::size_t i = 0; i < batch.size(); ++i)
    ASSERT_EQ(again[i].coeffs(), batch[i].coeffs()) << i;
}

TEST(ComplementaryFilter, ResetReinitialisesOnNextSample) {
  const Quat q_a = StaticPose();
  const Quat q_b = Rz(rfu::DegToRad(120.0)) * Rx(rfu::DegToRad(-30.0));
  ComplementaryFilter f;
  f.Update(Vec3::Zero(), IdealAcc(q_a), IdealMag(q_a), kDt);
  f.Update(Vec3::Zero(), IdealAcc(q_a), IdealMag(q_a), kDt);
  f.Reset();
  EXPECT_FALSE(f.initialized());
  f.Update(Vec3::Zero(), IdealAcc(q_b), IdealMag(q_b), kDt);
  EXPECT_TRUE(SameRotation(f.q_ES(), q_b, kTriadTol));
}

// ---------------------------------------------------------------------------------------------------------
// Parameters and factory
// ---------------------------------------------------------------------------------------------------------

TEST(ComplementaryParams, DefaultsValidate) { EXPECT_NO_THROW(ComplementaryParams{}.Validate()); }

TEST(ComplementaryParams, NonPositiveTimeConstantsThrow) {
  const double bad_values[] = {0.0, -1.0, -0.0, std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()};
  for (const double bad : bad_values) {
    ComplementaryParams acc;
    acc.acc_time_constant_s = bad;
    EXPECT_THROW(acc.Validate(), std::invalid_argument) << bad;
    EXPECT_THROW(ComplementaryFilter{acc}, std::invalid_argument) << bad;
    try {
      acc.Validate();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("acc_time_constant_s"), std::string::npos) << e.what();
    }
    ComplementaryParams mag;
    mag.mag_time_constant_s = bad;
    EXPECT_THROW(mag.Validate(), std::invalid_argument) << bad;
    EXPECT_THROW(ComplementaryFilter{mag}, std::invalid_argument) << bad;
    try {
      mag.Validate();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("mag_time_constant_s"), std::string::npos) << e.what();
    }
  }
}

TEST(ComplementaryFilterFactory, KnownNamesAreMade) {
  const std::vector<std::string> names = rfu::FilterNames();
  ASSERT_FALSE(names.empty());
  EXPECT_NE(std::find(names.begin(), names.end(), "complementary"), names.end());
  for (const std::string& name : names) {
    const auto f = rfu::MakeFilter(name);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->Name(), name);
  }
}

TEST(ComplementaryFilterFactory, UnknownNameThrowsNamingIt) {
  EXPECT_THROW(rfu::MakeFilter("nope"), std::invalid_argument);
  try {
    rfu::MakeFilter("nope");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
}

}  // namespace
