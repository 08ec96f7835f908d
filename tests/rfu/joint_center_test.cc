// Joint centre estimation (rfu/joint_center.h). Independent answers: two segments with closed-form
// poses about a known centre; the IMU signals come from finite differences of those poses (not
// from the lever-arm formula the method uses), and the fit must return the planted centre.

#include "rfu/joint_center.h"

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <iostream>

#include "finite_difference.h"
#include "rfu/rfu_methods.h"
#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::Mat3;
using rfu::Vec3;

const Vec3 kGravity_W(0.0, 0.0, -9.81);

using rfutest::D1;
using rfutest::D2;

Mat3 Rzxy(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Vec3::UnitZ()) * Eigen::AngleAxisd(b, Vec3::UnitX()) *
          Eigen::AngleAxisd(c, Vec3::UnitY()))
      .toRotationMatrix();
}

// A segment: its orientation R_WS(t) and the centre's position relative to its sensor, in S.
struct Segment {
  std::function<Mat3(double)> R_WS;
  Vec3 r_S;
};

Vec3 p_WJ(double t) {
  return {0.3 * std::sin(1.1 * t), 0.2 * std::cos(0.7 * t), 0.9 + 0.1 * std::sin(1.9 * t)};
}

using Centre = std::function<Vec3(double)>;

// The sensor's signals at t: specific force and rate in S, from differences of its pose.
void Signals(const Segment& s, double t, Vec3* acc_S, Vec3* gyr_S, const Centre& centre = p_WJ) {
  const auto p_WS = [&](double u) -> Vec3 { return centre(u) - s.R_WS(u) * s.r_S; };
  const Mat3 R = s.R_WS(t);
  *acc_S = R.transpose() * (D2(p_WS, t) - kGravity_W);
  const Mat3 W = R.transpose() * D1([&](double u) -> Mat3 { return s.R_WS(u); }, t);  // [w]x
  *gyr_S = Vec3(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

struct Recording {
  std::vector<double> t_s;
  std::vector<Vec3> a1, w1, a2, w2;
  std::vector<rfu::Quat> q_WS1, q_WS2;
  double dt_s = 0.01;
};

Recording Record(const Segment& s1, const Segment& s2, double duration_s, double dt_s,
                 const Centre& centre = p_WJ) {
  Recording r;
  r.dt_s = dt_s;
  const auto n = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt_s;
    Vec3 a, w;
    r.t_s.push_back(t);
    Signals(s1, t, &a, &w, centre);
    r.a1.push_back(a);
    r.w1.push_back(w);
    Signals(s2, t, &a, &w, centre);
    r.a2.push_back(a);
    r.w2.push_back(w);
    r.q_WS1.emplace_back(s1.R_WS(t));
    r.q_WS2.emplace_back(s2.R_WS(t));
  }
  return r;
}

rfu::JointCenterResult Fit(const Recording& r, const rfu::JointCenterParams& p = {}) {
  return rfu::EstimateJointCenter(r.a1, r.w1, rfu::AngularAcceleration(r.w1, r.dt_s), r.a2, r.w2,
                                  rfu::AngularAcceleration(r.w2, r.dt_s), p);
}

const Vec3 kR1_S1(0.02, -0.18, 0.03), kR2_S2(-0.01, 0.21, 0.04);

Segment Proximal() {
  return {[](double t) {
            return Rzxy(0.8 * std::sin(1.3 * t), 0.5 * std::sin(0.9 * t + 1.0),
                        0.6 * std::sin(1.7 * t + 2.0));
          },
          kR1_S1};
}

// The distal segment of a ball joint, turning about all three axes relative to s1.
Segment BallDistal(const Segment& s1) {
  return {[s1](double t) -> Mat3 {
            return s1.R_WS(t) * Rzxy(1.1 * std::sin(2.1 * t), 0.4 * std::sin(1.4 * t),
                                     0.5 * std::sin(0.8 * t + 0.5));
          },
          kR2_S2};
}

// The lever-arm transfer: the specific force at the centre seen from sensor 1 is the centre's own.
TEST(JointCenter, SpecificForceAtTheCentreIsTheCentresOwn) {
  const Segment s1 = Proximal();
  for (const double t : {0.3, 1.7, 4.2}) {
    Vec3 a, w;
    Signals(s1, t, &a, &w);
    const Vec3 dw = D1(
        [&](double u) {
          Vec3 au, wu;
          Signals(s1, u, &au, &wu);
          return wu;
        },
        t);
    const Vec3 want = s1.R_WS(t).transpose() * (D2(p_WJ, t) - kGravity_W);
    EXPECT_TRUE(rfutest::VecNear(rfu::SpecificForceAt(a, w, dw, s1.r_S), want, 1e-5));
  }
}

// The differentiator is exact for quadratics, including its end stencils.
TEST(JointCenter, AngularAccelerationIsExactForQuadratics) {
  std::vector<Vec3> w;
  const double dt = 0.01;
  for (int k = 0; k < 50; ++k) {
    const double t = k * dt;
    w.emplace_back(1.0 + 2.0 * t - 3.0 * t * t, -0.5 * t * t, 4.0 * t);
  }
  const auto dw = rfu::AngularAcceleration(w, dt);
  for (int k = 0; k < 50; ++k) {
    const double t = k * dt;
    EXPECT_TRUE(rfutest::VecNear(dw[k], Vec3(2.0 - 6.0 * t, -t, 4.0), 1e-9)) << k;
  }
}

// A ball joint moving about all three axes: the centre is fully observable and recovered from both
// sides. 100 Hz, 20 s; the 5-point derivative's error at 100 Hz (~dt^2 w''') moves it well under
// 1 mm.
TEST(JointCenter, RecoversABallJointsCentre) {
  const Segment s1 = Proximal();
  const Segment s2 = BallDistal(s1);
  const rfu::JointCenterResult r = Fit(Record(s1, s2, 20.0, 0.01));
  EXPECT_EQ(r.status, rfu::JointCenterStatus::kOk) << rfu::ToString(r.status);
  EXPECT_TRUE(rfutest::VecNear(r.r1_S1, kR1_S1, 1e-3));
  EXPECT_TRUE(rfutest::VecNear(r.r2_S2, kR2_S2, 1e-3));
  EXPECT_LT(r.relative_residual, 1e-3);
  EXPECT_GT(r.observability, 0.02);
}

// Soft tissue and heel strikes on a ball joint's distal sensor: after an impact every 1.1 s
// (a 30 m/s^2 spike over two samples), a 15-Hz wobble of the sensor on the segment (3 m/s^2 and
// 0.3 rad/s, decaying in 0.1 s), neither of which the centre's kinematics contain. The plain fit
// of the raw signals (Seel 2012 as published) absorbs them into the centre; FitJointCenter's
// low-pass and Cauchy loss recover the planted centre.
TEST(JointCenter, FitThroughWobbleAndImpactsRecoversTheCentre) {
  const Segment s1 = Proximal();
  const Segment s2 = BallDistal(s1);
  Recording r = Record(s1, s2, 30.0, 0.01);
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    const double since = std::fmod(r.t_s[k], 1.1);  // time since the last impact [s]
    const double decay = std::exp(-since / 0.1);
    const double s = std::sin(2.0 * rfu::kPi * 15.0 * since);
    r.a2[k] += decay * s * Vec3(3.0, -2.0, 1.5);
    r.w2[k] += decay * std::cos(2.0 * rfu::kPi * 15.0 * since) * Vec3(0.3, 0.2, -0.1);
    if (since < 0.02) r.a2[k] += Vec3(5.0, 3.0, 30.0);
  }
  rfu::JointCenterParams plain;
  plain.lowpass_hz = 0.0;
  plain.loss_scale_m_s2 = 0.0;
  const rfu::JointCenterResult raw = rfu::FitJointCenter(r.a1, r.w1, r.a2, r.w2, r.dt_s, plain);
  const rfu::JointCenterResult fit = rfu::FitJointCenter(r.a1, r.w1, r.a2, r.w2, r.dt_s);
  const double raw_mm = 1e3 * std::max((raw.r1_S1 - kR1_S1).norm(), (raw.r2_S2 - kR2_S2).norm());
  const double fit_mm = 1e3 * std::max((fit.r1_S1 - kR1_S1).norm(), (fit.r2_S2 - kR2_S2).norm());
  std::cout << "centre error: plain fit " << raw_mm << " mm, low-pass and loss " << fit_mm
            << " mm\n";
  EXPECT_EQ(fit.status, rfu::JointCenterStatus::kOk) << rfu::ToString(fit.status);
  EXPECT_LT(fit_mm, 25.0);           // measured 17.7 mm (the spikes' low-frequency part remains)
  EXPECT_GT(raw_mm, 10.0 * fit_mm);  // measured 1851 mm
}

// The low-pass and the loss alone, without disturbances, leave the centre where it was.
TEST(JointCenter, FitOfCleanSignalsIsThePlainFit) {
  const Segment s1 = Proximal();
  const Segment s2 = BallDistal(s1);
  const Recording r = Record(s1, s2, 20.0, 0.01);
  const rfu::JointCenterResult fit = rfu::FitJointCenter(r.a1, r.w1, r.a2, r.w2, r.dt_s);
  EXPECT_TRUE(rfutest::VecNear(fit.r1_S1, kR1_S1, 1e-3));
  EXPECT_TRUE(rfutest::VecNear(fit.r2_S2, kR2_S2, 1e-3));
  // A 0.6-s gap of non-finite samples (dropped packets) is left out: bridged for the filter and
  // unusable with its neighbours, it leaves the planted centre (measured 0.41 mm; holding the last
  // value through the gap instead put r1 10.9 mm off).
  Recording gap = r;
  for (std::size_t k = 700; k < 760; ++k) {
    gap.a2[k] = Vec3::Constant(std::nan(""));
    gap.w1[k].x() = std::nan("");
  }
  const rfu::JointCenterResult with_gap =
      rfu::FitJointCenter(gap.a1, gap.w1, gap.a2, gap.w2, gap.dt_s);
  EXPECT_EQ(with_gap.status, rfu::JointCenterStatus::kOk) << rfu::ToString(with_gap.status);
  std::cout << "gap: " << 1e3 * (with_gap.r1_S1 - kR1_S1).norm() << " / "
            << 1e3 * (with_gap.r2_S2 - kR2_S2).norm() << " mm\n";
  EXPECT_TRUE(rfutest::VecNear(with_gap.r1_S1, kR1_S1, 2e-3));
  EXPECT_TRUE(rfutest::VecNear(with_gap.r2_S2, kR2_S2, 2e-3));
  rfu::JointCenterParams bad;
  bad.lowpass_hz = -1.0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  EXPECT_THROW(rfu::FitJointCenter(r.a1, r.w1, r.a2, r.w2, 0.0), std::invalid_argument);
  EXPECT_THROW(rfu::FitJointCenter(r.a1, r.w1, r.a2, {}, r.dt_s), std::invalid_argument);
}

// A hinge about S1's z (which is S2's z too): the position along the axis is unobservable. The fit
// says so and returns the axis point nearest both sensors, min |r1 + l z|^2 + |r2 + l z|^2.
TEST(JointCenter, AHingeGivesTheAxisPointNearestTheSensors) {
  const Segment s1 = Proximal();
  const Segment s2 = {
      [&](double t) -> Mat3 { return s1.R_WS(t) * Rzxy(1.2 * std::sin(2.1 * t) - 0.6, 0.0, 0.0); },
      kR2_S2};
  const rfu::JointCenterResult r = Fit(Record(s1, s2, 20.0, 0.01));
  EXPECT_EQ(r.status, rfu::JointCenterStatus::kHingeLike) << rfu::ToString(r.status);
  const double l = -(kR1_S1.z() + kR2_S2.z()) / 2.0;
  EXPECT_TRUE(rfutest::VecNear(r.r1_S1, kR1_S1 + l * Vec3::UnitZ(), 1e-3));
  EXPECT_TRUE(rfutest::VecNear(r.r2_S2, kR2_S2 + l * Vec3::UnitZ(), 1e-3));
}

// gravity on joint-centre accelerations (Fasel et al. 2017) where its assumption holds: the centre
// is at rest, so its specific force is -g in W seen from both sides, and the shortest arc between
// the two sensors' views of it is a planted tilt of E2 against E1. The raw accelerations carry each
// segment's own centripetal and tangential terms (here up to ~1 m/s^2) and miss it by degrees.
TEST(JointCenter, GravityOnJointCentreAccelerationsRecoversAPlantedTilt) {
  const Segment s1 = Proximal();
  const Segment s2 = BallDistal(s1);
  const Recording rec = Record(s1, s2, 30.0, 0.01, [](double) { return Vec3(0.1, -0.2, 0.9); });
  // E1 = W; E2 = W turned 6 deg about x: q_E1E2 = q_WE2, horizontal axis (gravity sees all of it).
  const rfu::Quat q_WE2(Eigen::AngleAxisd(rfu::DegToRad(6.0), Vec3::UnitX()));
  rfu::PairData d;
  d.t_s = rec.t_s;
  d.gyr1 = rec.w1, d.gyr2 = rec.w2, d.acc1 = rec.a1, d.acc2 = rec.a2;
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) {
    d.q_E1S1.push_back(rec.q_WS1[i]);
    d.q_E2S2.push_back(q_WE2.conjugate() * rec.q_WS2[i]);
    d.mag1_uT.push_back(Vec3::Zero());
    d.mag2_uT.push_back(Vec3::Zero());
  }
  auto worst_deg = [&](const rfu::RfuParams& p) {
    const rfu::RfuResult r = rfu::EstimateCorrection("gravity", d, p);
    double worst = 0.0;
    for (std::size_t i = d.t_s.size() / 3; i < d.t_s.size(); ++i)  // after the low-pass settles
      worst = std::max(worst, rfu::RadToDeg(r.q_E1E2[i].angularDistance(q_WE2)));
    return worst;
  };
  rfu::RfuParams jc, raw;
  raw.gravity.acc_source = "raw";
  const double jc_deg = worst_deg(jc), raw_deg = worst_deg(raw);
  std::cout << "gravity: worst error " << jc_deg << " deg at the joint centre, " << raw_deg
            << " deg raw\n";
  EXPECT_LT(jc_deg, 0.01);  // measured 0.002 deg (the 5-point derivative at 100 Hz)
  EXPECT_GT(raw_deg, 1.0);
  // A known centre is used as given (and gives the same answer).
  d.r1_S1 = kR1_S1;
  d.r2_S2 = kR2_S2;
  EXPECT_LT(worst_deg(jc), 0.01);
}

TEST(JointCenter, BadInput) {
  const std::vector<Vec3> a(30, Vec3::Zero()), b(29, Vec3::Zero());
  EXPECT_THROW(rfu::EstimateJointCenter(a, a, a, a, b, a), std::invalid_argument);
  rfu::JointCenterParams p;
  p.hinge_ratio = 1.5;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  // Too few samples: a status, not an exception.
  const std::vector<Vec3> few(10, Vec3::UnitZ());
  EXPECT_EQ(rfu::EstimateJointCenter(few, few, few, few, few, few).status,
            rfu::JointCenterStatus::kTooFewSamples);
}

}  // namespace
