// Joint axis identification with the accelerometer residual (Olsson et al. 2020, on joint-centre
// accelerations; rfu/joint_axis.h). Independent answers: a knee-like two-segment chain with
// closed-form poses, the hinge axis planted in both (misaligned) sensor frames, lever arms from
// each sensor to the joint centre and gravity; the IMU signals are finite differences of the poses
// (not the lever-arm formula), moved to the joint centre with the planted lever arms. Where the
// gyroscope residual alone is ambiguous (the relative sign of a swing against the thigh) or biased
// (a gyroscope bias), the combined fit returns the planted axes.
//
// Not tested here: the knee's own wobble (a few degrees of ab/adduction and rotation with flexion).
// In this chain with a +-2.3 deg / +-4 deg wobble both fits miss j1 by ~10 deg (Seel 11.3,
// combined 10.6), and the accelerometer residual alone is no better: its benefit on the simulated
// walking knee (docs/rfu.md) is measured there, not shown in closed form.

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <vector>

#include "finite_difference.h"
#include "rfu/joint_axis.h"
#include "rfu/joint_center.h"
#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::Mat3;
using rfu::Quat;
using rfu::Vec3;

const Vec3 kGravity_W(0.0, 0.0, -9.81);

using rfutest::D1;
using rfutest::D2;

Mat3 Rot(const Vec3& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  return rfu::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

// The knee-like chain. Segment frames as ISB (X anterior, Y superior, Z lateral); the thigh B1
// stands upright facing North (Z_B1 = East) and swings about its own Z by alpha(t), with small
// wobbles about X and Y; the knee is R_B1B2 = Rz(-theta) Rx(beta) Ry(rho) (flexion theta, the
// model's order), so the flexion axis is Z_B1 in B1; the joint centre moves (treadmill gait's bob
// and sway). Sensors are mounted off-axis and misaligned.
struct Chain {
  std::function<double(double)> alpha, theta, beta, rho;
  Mat3 R_S1B1 = Rot(Vec3(0.3, -0.8, 0.5), 0.9), R_S2B2 = Rot(Vec3(-0.6, 0.2, 0.7), 2.2);
  Vec3 r1_B1 = Vec3(0.03, 0.22, 0.07);                   // joint centre from sensor 1, in B1 [m]
  Vec3 r2_B2 = Vec3(0.04, 0.16, 0.05);                   // joint centre from sensor 2, in B2 [m]
  Vec3 j1_S1() const { return R_S1B1 * Vec3::UnitZ(); }  // the planted axis in S1
  Vec3 j2_S2() const { return R_S2B2 * Vec3::UnitZ(); }  // Z_B2: the axis at zero beta, rho
  Mat3 R_WB1(double t) const {
    Mat3 R_WB1_upright;  // columns: B1's axes in W (X North, Y Up, Z East)
    R_WB1_upright << 0, 0, 1, 1, 0, 0, 0, 1, 0;
    return R_WB1_upright * Rot(Vec3::UnitZ(), alpha(t)) *
           Rot(Vec3::UnitX(), 0.05 * std::sin(5.7 * t + 1.0)) *
           Rot(Vec3::UnitY(), 0.06 * std::sin(11.3 * t));
  }
  Mat3 R_B1B2(double t) const {
    return Rot(Vec3::UnitZ(), -theta(t)) * Rot(Vec3::UnitX(), beta(t)) * Rot(Vec3::UnitY(), rho(t));
  }
  Mat3 R_WS1(double t) const { return R_WB1(t) * R_S1B1.transpose(); }
  Mat3 R_WS2(double t) const { return R_WB1(t) * R_B1B2(t) * R_S2B2.transpose(); }
  static Vec3 p_WJ(double t) {
    return {0.04 * std::sin(5.7 * t), 0.02 * std::sin(11.3 * t + 0.3),
            0.5 + 0.03 * std::sin(11.3 * t)};
  }
};

constexpr double kW = 5.65;  // stride frequency 0.9 Hz [rad/s]

// A hinge (beta = rho = 0) with gait-like swings.
Chain KneeLike() {
  Chain c;
  c.alpha = [](double t) { return 0.35 * std::sin(kW * t); };
  c.theta = [](double t) { return 0.5 + 0.5 * std::sin(kW * t - 1.2); };
  c.beta = [](double) { return 0.0; };
  c.rho = [](double) { return 0.0; };
  return c;
}

struct Signals {
  std::vector<Vec3> g1, g2, a1_J, a2_J, a1, a2;
};

// Rates and specific forces from differences of the sensors' poses; a_J: the accelerations moved
// to the joint centre with the planted lever arms (rfu::SpecificForceAt, rfu::AngularAcceleration).
Signals Record(const Chain& c, double duration_s = 30.0, double dt_s = 0.01) {
  Signals s;
  const auto n = static_cast<int>(std::lround(duration_s / dt_s));
  const Vec3 r1_S1 = c.R_S1B1 * c.r1_B1, r2_S2 = c.R_S2B2 * c.r2_B2;
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt_s;
    const auto rate = [t](const std::function<Mat3(double)>& R_WS) {
      const Mat3 W = R_WS(t).transpose() * D1(R_WS, t);  // [w]x in S
      return Vec3(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
    };
    const std::function<Mat3(double)> R1 = [&c](double u) -> Mat3 { return c.R_WS1(u); };
    const std::function<Mat3(double)> R2 = [&c](double u) -> Mat3 { return c.R_WS2(u); };
    const auto p_WS1 = [&](double u) -> Vec3 { return Chain::p_WJ(u) - c.R_WS1(u) * r1_S1; };
    const auto p_WS2 = [&](double u) -> Vec3 { return Chain::p_WJ(u) - c.R_WS2(u) * r2_S2; };
    s.g1.push_back(rate(R1));
    s.g2.push_back(rate(R2));
    s.a1.push_back(c.R_WS1(t).transpose() * (D2(p_WS1, t) - kGravity_W));
    s.a2.push_back(c.R_WS2(t).transpose() * (D2(p_WS2, t) - kGravity_W));
  }
  const std::vector<Vec3> dw1 = rfu::AngularAcceleration(s.g1, dt_s);
  const std::vector<Vec3> dw2 = rfu::AngularAcceleration(s.g2, dt_s);
  for (std::size_t i = 0; i < s.g1.size(); ++i) {
    s.a1_J.push_back(rfu::SpecificForceAt(s.a1[i], s.g1[i], dw1[i], r1_S1));
    s.a2_J.push_back(rfu::SpecificForceAt(s.a2[i], s.g2[i], dw2[i], r2_S2));
  }
  return s;
}

// A perfect hinge: the accelerometer residual is zero at the planted axes up to the numerical
// angular acceleration (5-point Savitzky-Golay on 100 Hz samples of rates up to 11 rad/s, ~0.02
// m/s^2 through the lever arms), so the fit lands within this of them (measured 0.05-0.12) [deg].
constexpr double kHingeDeg = 0.2;

TEST(JointAxisAcc, APerfectHingeIsRecoveredWithItsSignFromTheAccelerometer) {
  const Chain c = KneeLike();
  const Signals s = Record(c);
  const rfu::JointAxisResult r = rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_EQ(r.residual, rfu::JointAxisResidual::kGyrAcc);
  // No hints: the relative sign is the fit's, the global one makes j1's largest component positive.
  Eigen::Index k;
  c.j1_S1().cwiseAbs().maxCoeff(&k);
  const double sign = c.j1_S1()[k] < 0 ? -1.0 : 1.0;
  EXPECT_LT(AngleDeg(r.j1_S1, sign * c.j1_S1()), kHingeDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, sign * c.j2_S2()), kHingeDeg);
  EXPECT_LT(r.rms_acc_residual_m_s2, 0.01);
  // With a hint for j1 both follow it.
  const rfu::JointAxisResult h = rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, {}, -c.j1_S1());
  EXPECT_LT(AngleDeg(h.j1_S1, -c.j1_S1()), kHingeDeg);
  EXPECT_LT(AngleDeg(h.j2_S2, -c.j2_S2()), kHingeDeg);
}

TEST(JointAxisAcc, ASwingAgainstTheThighGetsTheRelativeSignOnlyFromTheAccelerometer) {
  // The shank swings against the thigh (theta' > alpha': its rate along the axis, alpha' -
  // theta', has the opposite sign), so the axis components of the two rates anti-correlate: the
  // gyroscope residual is blind to the relative sign and its correlation rule flips j2. The
  // accelerometer residual is not blind to it.
  Chain c = KneeLike();
  c.theta = [](double t) { return 0.6 + 0.9 * std::sin(kW * t); };
  const Signals s = Record(c);
  const rfu::JointAxisResult gyr = rfu::IdentifyJointAxis(s.g1, s.g2, {}, c.j1_S1());
  EXPECT_LT(AngleDeg(gyr.j1_S1, c.j1_S1()), kHingeDeg);
  EXPECT_GT(AngleDeg(gyr.j2_S2, c.j2_S2()), 180.0 - kHingeDeg);  // the wrong relative sign
  const rfu::JointAxisResult acc =
      rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, {}, c.j1_S1());
  EXPECT_LT(AngleDeg(acc.j1_S1, c.j1_S1()), kHingeDeg);
  EXPECT_LT(AngleDeg(acc.j2_S2, c.j2_S2()), kHingeDeg);  // the right one
}

TEST(JointAxisAcc, AGyroscopeBiasTiltsSeelsFitButNotTheCombinedOne) {
  // A constant bias on the thigh's gyroscope (0.05 rad/s, within a MEMS gyroscope's turn-on bias)
  // enters Seel's residual directly; the accelerometer residual does not contain it (only the
  // lever-arm transfer sees it, through w x (w x r)).
  const Chain c = KneeLike();
  Signals s = Record(c);
  for (auto& g : s.g1) g += Vec3(0.03, -0.02, 0.04);
  const std::vector<Vec3> dw1 = rfu::AngularAcceleration(s.g1, 0.01);
  for (std::size_t i = 0; i < s.g1.size(); ++i)
    s.a1_J[i] = rfu::SpecificForceAt(s.a1[i], s.g1[i], dw1[i], c.R_S1B1 * c.r1_B1);
  const rfu::JointAxisResult gyr = rfu::IdentifyJointAxis(s.g1, s.g2, {}, c.j1_S1(), c.j2_S2());
  const rfu::JointAxisResult acc =
      rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, {}, c.j1_S1(), c.j2_S2());
  // Measured: Seel 0.16 / 0.34 deg, combined 0.02 / 0.12 deg.
  EXPECT_GT(AngleDeg(gyr.j2_S2, c.j2_S2()), kHingeDeg);
  EXPECT_LT(AngleDeg(acc.j1_S1, c.j1_S1()), kHingeDeg);
  EXPECT_LT(AngleDeg(acc.j2_S2, c.j2_S2()), kHingeDeg);
}

TEST(JointAxisAcc, AccelerationsThatBreakTheConstraintFallBackToSeelsFit) {
  // Sensor 2's accelerations turned by 60 deg in S2 (as if its centre or its frame were wrong):
  // a1_J.j1 = a2_J.j2 no longer holds anywhere near the hinge, the combined fit leaves the
  // gyroscope's valley (its relative residual grows past max_gyr_residual_ratio) and Seel's fit
  // is returned.
  const Chain c = KneeLike();
  Signals s = Record(c);
  const Mat3 turn = Rot(Vec3(1.0, 0.4, -0.3), rfu::DegToRad(60.0));
  for (auto& a : s.a2_J) a = turn * a;
  const rfu::JointAxisResult r =
      rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, {}, c.j1_S1(), c.j2_S2());
  EXPECT_EQ(r.residual, rfu::JointAxisResidual::kGyr);
  EXPECT_GT(r.gyr_residual_ratio, rfu::JointAxisParams{}.max_gyr_residual_ratio);
  EXPECT_LT(AngleDeg(r.j1_S1, c.j1_S1()), kHingeDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, c.j2_S2()), kHingeDeg);
  // Never rejecting keeps the combined fit, whatever it found.
  rfu::JointAxisParams always;
  always.max_gyr_residual_ratio = HUGE_VAL;
  const rfu::JointAxisResult k =
      rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, always, c.j1_S1(), c.j2_S2());
  EXPECT_EQ(k.residual, rfu::JointAxisResidual::kGyrAcc);
}

TEST(JointAxisAcc, ParamsAndInputsAreChecked) {
  const Signals s = Record(KneeLike(), 3.0);
  rfu::JointAxisParams bad;
  bad.acc_scale_m_s2 = 0.0;
  EXPECT_THROW(rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, bad), std::invalid_argument);
  bad = {};
  bad.max_gyr_residual_ratio = 0.5;
  EXPECT_THROW(rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, bad), std::invalid_argument);
  std::vector<Vec3> short_acc(s.a2_J.begin(), s.a2_J.end() - 1);
  EXPECT_THROW(rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, short_acc), std::invalid_argument);
  rfu::JointAxisParams gyr_only;
  gyr_only.residual = rfu::JointAxisResidual::kGyr;
  EXPECT_THROW(rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, short_acc, gyr_only),
               std::invalid_argument);
  // kGyr keeps Seel's fit selectable: the accelerations are not read.
  const auto g = rfu::IdentifyJointAxis(s.g1, s.g2, s.a1_J, s.a2_J, gyr_only);
  EXPECT_EQ(g.residual, rfu::JointAxisResidual::kGyr);
  EXPECT_EQ(g.rms_acc_residual_m_s2, 0.0);
  EXPECT_EQ(rfu::JointAxisResidualFromString("gyr_acc"), rfu::JointAxisResidual::kGyrAcc);
  EXPECT_STREQ(rfu::ToString(rfu::JointAxisResidual::kGyr), "gyr");
  EXPECT_THROW(rfu::JointAxisResidualFromString("acc"), std::invalid_argument);
}

}  // namespace
