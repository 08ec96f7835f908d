// Madgwick, Mahony and the disturbance-rejecting filter: exactness on perfect data, convergence and
// the sign of every correction, bias estimation, disturbance rejection, and streaming = batch.

#include <cmath>
#include <functional>
#include <utility>

#include "rfu/euler.h"
#include "rfu/filter.h"
#include "rfu/madgwick_filter.h"
#include "rfu/mahony_filter.h"
#include "rfu/robust_filter.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;
using rfutest::SameRotation;

const Vec3 kG_E(0, 0, 9.81);
const Vec3 kM_E = 50.0 * Vec3(0, std::cos(M_PI / 3), -std::sin(M_PI / 3));

// Ideal readings of a sensor at q_ES rotating at w_S.
void Ideal(const Quat& q_ES, Vec3* acc, Vec3* mag) {
  *acc = q_ES.conjugate() * kG_E;
  *mag = q_ES.conjugate() * kM_E;
}

std::unique_ptr<rfu::OrientationFilter> Make(const std::string& n) { return rfu::MakeFilter(n); }

TEST(MadgwickJacobian, MatchesFiniteDifferences) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Quat q = rfutest::RandomQuat(rng);
    const Vec3 v(0.3, -0.7, 0.5);
    const auto J = rfu::RotateInverseJacobian(q, v);
    auto f = [&](const Eigen::Vector4d& wxyz) {
      const double w = wxyz(0);
      const Vec3 u = wxyz.tail<3>();
      return Vec3((w * w - u.dot(u)) * v + 2 * u * u.dot(v) - 2 * w * u.cross(v));
    };
    const Eigen::Vector4d p(q.w(), q.x(), q.y(), q.z());
    // Unit quaternion: the formula is R(q)^T v itself.
    EXPECT_TRUE(rfutest::VecNear(f(p), q.conjugate() * v, 1e-12));
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector4d dp = Eigen::Vector4d::Zero();
      dp(c) = 1e-6;
      const Vec3 fd = (f(p + dp) - f(p - dp)) / 2e-6;
      EXPECT_TRUE(rfutest::VecNear(J.col(c), fd, 1e-8)) << c;
    }
  }
}

class EveryFilter : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryFilter, PerfectDataOfAClosedFormRotationStaysOnTheTruth) {
  auto f = Make(GetParam());
  const Vec3 w_S = Vec3(0.3, -0.5, 0.8);  // rad/s, constant body rate
  Quat q = rfu::QuatFromCardanZXY(0.4, 0.2, -0.3);
  const double dt = 0.01;
  double worst = 0;
  for (int i = 0; i < 3000; ++i) {
    Vec3 acc, mag;
    Ideal(q, &acc, &mag);
    f->Update(w_S, acc, mag, i == 0 ? 0.0 : dt);
    worst = std::max(worst, rfu::AngleBetween(f->q_ES(), q));
    q = rfu::IntegrateBodyRate(q, w_S,
                               dt);  // the next sample's truth: exact for a constant body rate
  }
  // Filters integrate the gyro with the same exponential map, and every correction vanishes on
  // exact data.
  EXPECT_LT(rfu::RadToDeg(worst), 1e-6) << GetParam();
}

TEST_P(EveryFilter, HeadingAndTiltErrorsAtTheStartAreCorrected) {
  auto f = Make(GetParam());
  const Quat q = rfu::QuatFromCardanZXY(0.7, -0.2, 0.1);
  Vec3 acc, mag;
  Ideal(q, &acc, &mag);
  // First sample: wrong by 20 deg in heading and 10 deg in tilt.
  const Quat wrong = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(20)) *
                     rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(10)) * q;
  Vec3 acc0, mag0;
  Ideal(wrong, &acc0, &mag0);
  f->Update(Vec3::Zero(), acc0, mag0, 0.0);
  const double start = rfu::AngleBetween(f->q_ES(), q);
  EXPECT_NEAR(rfu::RadToDeg(start), 22.3, 0.5);
  // 200 s: Mahony's integral term winds up during the correction and unwinds with kp/ki = 100 s.
  for (int i = 0; i < 20000; ++i) f->Update(Vec3::Zero(), acc, mag, 0.01);
  EXPECT_LT(rfu::RadToDeg(rfu::AngleBetween(f->q_ES(), q)), 0.5) << GetParam();
}

TEST_P(EveryFilter, StreamingEqualsBatch) {
  rfu::ImuSeries s;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0, 1);
  Quat q = Quat::Identity();
  for (int i = 0; i < 500; ++i) {
    const Vec3 w(0.5 * std::sin(0.01 * i), 0.3, -0.2 * std::cos(0.02 * i));
    Vec3 acc, mag;
    Ideal(q, &acc, &mag);
    s.t_s.push_back(0.01 * i);
    s.gyr.push_back(w + 0.01 * Vec3(n(rng), n(rng), n(rng)));
    s.acc.push_back(acc + 0.1 * Vec3(n(rng), n(rng), n(rng)));
    s.mag_uT.push_back(mag + Vec3(n(rng), n(rng), n(rng)));
    q = rfu::IntegrateBodyRate(q, w, 0.01);
  }
  auto a = Make(GetParam());
  const auto batch = rfu::EstimateBatch(*a, s);
  auto b = Make(GetParam());
  for (std::size_t i = 0; i < s.size(); ++i) {
    b->Update(s.gyr[i], s.acc[i], s.mag_uT[i], i ? s.t_s[i] - s.t_s[i - 1] : 0.0);
    ASSERT_EQ(batch[i].coeffs(), b->q_ES().coeffs()) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Filters, EveryFilter,
                         ::testing::Values("complementary", "madgwick", "mahony", "robust"));

TEST(MahonyFilter, EstimatesAConstantGyroBias) {
  rfu::MahonyParams p;
  p.ki = 0.05;
  rfu::MahonyFilter f(p);
  const Quat q = rfu::QuatFromCardanZXY(0.3, 0.1, 0.2);
  Vec3 acc, mag;
  Ideal(q, &acc, &mag);
  const Vec3 bias(0.01, -0.02, 0.015);
  for (int i = 0; i < 20000; ++i) f.Update(bias, acc, mag, i ? 0.01 : 0.0);
  EXPECT_TRUE(rfutest::VecNear(f.gyr_bias(), bias, 1e-4));
  EXPECT_LT(rfu::RadToDeg(rfu::AngleBetween(f.q_ES(), q)), 0.05);
}

// Mahony's parameterisation (Mahony et al. 2008; the C code BROAD tuned): w = gyr - b + kP e, db/dt
// = -kI e with e = a x v, the raw direction error. One step from the truth with the accelerometer
// tilted by theta about S's x axis: e = sin(theta) x_S (sign: the correction turns the estimate
// toward the measurement), so the bias moves by -kI sin(theta) dt and the estimate turns by kP
// sin(theta) dt, each independently of the other gain. This is what lets published (kP, kI) pairs
// be used unchanged.
TEST(MahonyFilter, GainsActAsInMahonysEquationsSoPublishedValuesCarryOver) {
  const double theta = rfu::DegToRad(2.0), dt = 0.01;
  for (const auto& [kp, ki] : {std::pair{0.74, 0.0012}, std::pair{2.0, 0.3}}) {
    rfu::MahonyParams p;
    p.kp = kp;
    p.ki = ki;
    p.k_mag = 0.0;  // gravity only
    rfu::MahonyFilter f(p);
    const Quat q = Quat::Identity();
    Vec3 acc, mag;
    Ideal(q, &acc, &mag);
    f.Update(Vec3::Zero(), acc, mag, 0.0);  // initialises at the truth
    const Vec3 tilted = rfu::QuatFromAxisAngle(Vec3::UnitX(), theta) * acc;
    f.Update(Vec3::Zero(), tilted, mag, dt);
    const Vec3 e = tilted.normalized().cross(Vec3::UnitZ());  // a x v, v = the predicted up in S
    ASSERT_NEAR(e.norm(), std::sin(theta), 1e-15);
    EXPECT_TRUE(rfutest::VecNear(f.gyr_bias(), -ki * dt * e, 1e-15)) << kp << " " << ki;
    const Quat expected = rfu::IntegrateBodyRate(q, kp * e, dt);
    EXPECT_LT(rfu::AngleBetween(f.q_ES(), expected), 1e-15) << kp << " " << ki;
    // Toward the measurement: the estimated up direction in S moved by kP sin(theta) dt toward
    // `tilted`.
    const Vec3 up_S = f.q_ES().conjugate() * Vec3::UnitZ();
    const double before = std::acos(tilted.normalized().dot(Vec3::UnitZ()));
    EXPECT_NEAR(before - std::acos(tilted.normalized().dot(up_S)), kp * std::sin(theta) * dt,
                1e-12);
  }
  // The defaults are BROAD's tuned gains (docs/filters.md).
  EXPECT_EQ(rfu::MahonyParams{}.kp, 0.74);
  EXPECT_EQ(rfu::MahonyParams{}.ki, 0.0012);
}

// Without a field (6D, or a magnetometer slower than the gyroscope between its samples) the tilt
// correction keeps its gain: after 10 s without a field sample, one step toward an accelerometer
// tilted by theta turns the estimate by exactly kP sin(theta) dt, as with the field (the step cap
// once counted the ever-growing field span: BROAD trial 01 in 6D went from 0.6 to 10.5 deg).
TEST(MahonyFilter, WithoutAFieldTheTiltCorrectsAtItsOwnGain) {
  const double theta = rfu::DegToRad(2.0), dt = 0.01;
  const Vec3 no_field = Vec3::Constant(std::nan(""));
  rfu::MahonyParams p;
  p.ki = 0.0;
  rfu::MahonyFilter f(p);  // k_mag at its default
  const Quat q = Quat::Identity();
  Vec3 acc, mag;
  Ideal(q, &acc, &mag);
  f.Update(Vec3::Zero(), acc, mag, 0.0);  // initialises at the truth
  for (int i = 0; i < 1000; ++i) f.Update(Vec3::Zero(), acc, no_field, dt);
  ASSERT_LT(rfu::AngleBetween(f.q_ES(), q), 1e-15);
  const Vec3 tilted = rfu::QuatFromAxisAngle(Vec3::UnitX(), theta) * acc;
  f.Update(Vec3::Zero(), tilted, no_field, dt);
  const Vec3 e = p.k_acc * tilted.normalized().cross(Vec3::UnitZ());
  EXPECT_LT(rfu::AngleBetween(f.q_ES(), rfu::IntegrateBodyRate(q, p.kp * e, dt)), 1e-15);
}

TEST(RobustFilter, EstimatesTheGyroBiasAtRest) {
  rfu::RobustFilter f;
  const Quat q = rfu::QuatFromCardanZXY(-0.5, 0.1, 0.0);
  Vec3 acc, mag;
  Ideal(q, &acc, &mag);
  const Vec3 bias = rfu::DegToRad(1.0) * Vec3(1, -0.5, 0.3);  // below the 2 dps rest threshold
  // 60 s: rest is detected after 1.5 s, then the estimate converges with a 3-s time constant
  // (e^-19).
  for (int i = 0; i < 6000; ++i) f.Update(bias, acc, mag, i ? 0.01 : 0.0);
  EXPECT_TRUE(f.at_rest());
  EXPECT_TRUE(rfutest::VecNear(f.gyr_bias(), bias, 1e-6));
}

TEST(RobustFilter, RejectsADisturbedFieldAndAcceptsASteadyNewOne) {
  rfu::RobustParams p;
  // The acceptance at rest and an immediate flag: by default a new field is accepted only under
  // rotation and the norm is low-passed over 0.05 s (robust_filter_test.cc tests those).
  p.mag_accept_min_rate_dps = 0.0;
  p.mag_lowpass_s = 0.0;
  rfu::RobustFilter f(p);
  const Quat q = rfu::QuatFromCardanZXY(0.2, 0.0, 0.0);
  Vec3 acc, mag;
  Ideal(q, &acc, &mag);
  for (int i = 0; i < 500; ++i) f.Update(Vec3::Zero(), acc, mag, i ? 0.01 : 0.0);
  const double ref = f.mag_ref_norm_uT();
  // A disturbance that turns the field by 30 deg and makes it 30 % stronger: rejected, heading
  // unchanged.
  const Vec3 disturbed =
      1.3 * (rfu::QuatFromAxisAngle(q.conjugate() * Vec3::UnitZ(), rfu::DegToRad(30)) * mag);
  for (int i = 0; i < 1000; ++i)
    f.Update(Vec3::Zero(), acc, disturbed, 0.01);  // 10 s < acceptance time
  EXPECT_TRUE(f.mag_disturbed());
  EXPECT_LT(rfu::RadToDeg(rfu::AngleBetween(f.q_ES(), q)), 1e-6);
  // Steady for longer than mag_accept_time_s: accepted as the new reference, then it corrects the
  // heading.
  for (int i = 0; i < 1500; ++i) f.Update(Vec3::Zero(), acc, disturbed, 0.01);
  EXPECT_FALSE(f.mag_disturbed());
  EXPECT_NEAR(f.mag_ref_norm_uT(), 1.3 * ref, 0.01 * ref);
  // A complementary filter without rejection follows the disturbance at once.
  auto plain = rfu::MakeFilter("complementary");
  for (int i = 0; i < 500; ++i) plain->Update(Vec3::Zero(), acc, mag, i ? 0.01 : 0.0);
  for (int i = 0; i < 1000; ++i)
    plain->Update(
        Vec3::Zero(), acc,
        1.05 * (rfu::QuatFromAxisAngle(q.conjugate() * Vec3::UnitZ(), rfu::DegToRad(30)) * mag),
        0.01);
  EXPECT_GT(rfu::RadToDeg(rfu::AngleBetween(plain->q_ES(), q)), 20.0);
}

TEST(Filters, ParamsValidateAndTheFactoryKnowsThemAll) {
  rfu::MadgwickParams m;
  m.beta = -1;
  EXPECT_THROW(m.Validate(), std::invalid_argument);
  rfu::MahonyParams h;
  h.ki = std::nan("");
  EXPECT_THROW(rfu::MahonyFilter{h}, std::invalid_argument);
  rfu::RobustParams r;
  r.mag_accept_time_s = 0;
  EXPECT_THROW(rfu::RobustFilter{r}, std::invalid_argument);
  for (const auto& n : rfu::FilterNames()) EXPECT_EQ(rfu::MakeFilter(n)->Name(), n);
}

}  // namespace

namespace {

// Movement accelerations: a still sensor shaken horizontally (+-3 m/s^2 at 1 Hz). Low-passing the
// specific force in E averages the shaking out; correcting toward the raw specific force tilts the
// estimate.
TEST(RobustFilter, TheLowPassInEAveragesMovementAccelerationsOut) {
  const Quat q = rfu::QuatFromCardanZXY(0.4, 0.0, 0.0);
  auto run = [&](double lowpass_s) {
    rfu::RobustParams p;
    p.acc_lowpass_s = lowpass_s;
    rfu::RobustFilter f(p);
    double worst = 0;
    for (int i = 0; i < 6000; ++i) {
      const double t = 0.01 * i;
      const Vec3 shake_E(3.0 * std::sin(2 * M_PI * t), 0, 0);
      const Vec3 acc = q.conjugate() * (kG_E + shake_E), mag = q.conjugate() * kM_E;
      f.Update(Vec3::Zero(), acc, mag, i ? 0.01 : 0.0);
      if (t > 20) worst = std::max(worst, rfu::AngleBetween(f.q_ES(), q));
    }
    return rfu::RadToDeg(worst);
  };
  const double with = run(1.0), without = run(1e-9);
  EXPECT_LT(with, 0.5);
  EXPECT_GT(without, 2.0 * with);
}

}  // namespace
