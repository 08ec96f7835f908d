// multi_vector against planted corrections on a closed-form hinge motion: every input is built from
// known world poses, a known joint-centre specific force and a known field, so the true q_E1E2 is
// known at every sample.
#include "rfu/methods/multi_vector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <stdexcept>
#include <vector>

#include "rfu/rfu_methods.h"
#include "rfu/rfu_params.h"
#include "rfu/units.h"

namespace rfu {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate_hz = 100.0;

Quat Rz(double a) { return QuatFromAxisAngle(Vec3::UnitZ(), a); }
Quat Rx(double a) { return QuatFromAxisAngle(Vec3::UnitX(), a); }
Quat Ry(double a) { return QuatFromAxisAngle(Vec3::UnitY(), a); }

struct Motion {
  Vec3 j1_S1 = Vec3(0.2, 0.9, 0.1).normalized();
  Vec3 j2_S2 = Vec3(-0.1, 0.95, 0.3).normalized();
  Quat q_E2W = Rz(DegToRad(-50.0));
  bool horizontal_acc = true;  // false: the joint centre only feels gravity (no heading in acc)
  std::function<Quat(double)> q_E1E2 = [](double) {
    return (Rz(DegToRad(35.0)) * Rx(DegToRad(4.0))).normalized();
  };
  // A field added at sensor 2 only (in W) during [t0, t1) [uT].
  Vec3 disturbance_W = Vec3::Zero();
  double t0 = 1e9, t1 = 1e9;
  // The field at sensor 2 turned about the vertical by this angle during [t0, t1) (norm and dip
  // kept).
  double turn_rad = 0.0;
};

const Vec3 kField_W(0.0, 20.0, -42.0);

// The sample at t and the true correction.
PairSample SampleAt(const Motion& m, double t, Quat* truth) {
  const Quat q_WS1 =
      (Rz(0.3 * std::sin(2 * kPi * 0.5 * t)) * Ry(0.4 * std::sin(2 * kPi * 0.7 * t + 1)) *
       Rx(0.2 * std::sin(2 * kPi * 0.3 * t)))
          .normalized();
  // A hinge: S2 turns about j1 (in S1) by theta; q0 takes j2_S2 onto j1_S1.
  const Quat q0 = ShortestArc(m.j2_S2, m.j1_S1);
  const Quat q_WS2 =
      (q_WS1 * QuatFromAxisAngle(m.j1_S1, 0.8 * std::sin(2 * kPi * 1.0 * t)) * q0).normalized();
  const Vec3 a_W = m.horizontal_acc
                       ? Vec3(2.0 * std::sin(2 * kPi * 0.9 * t), 1.5 * std::cos(2 * kPi * 1.3 * t),
                              9.81 + 1.2 * std::sin(2 * kPi * 1.7 * t))
                       : Vec3(0.0, 0.0, 9.81);
  const Quat q_E1E2 = m.q_E1E2(t);
  const Quat q_E1W = q_E1E2 * m.q_E2W;
  *truth = q_E1E2;
  PairSample s;
  s.t_s = t;
  s.q_E1S1 = (q_E1W * q_WS1).normalized();
  s.q_E2S2 = (m.q_E2W * q_WS2).normalized();
  s.acc1 = q_WS1.conjugate() * a_W;
  s.acc2 = q_WS2.conjugate() * a_W;
  Vec3 field2_W = kField_W;
  if (t >= m.t0 && t < m.t1) field2_W = Rz(m.turn_rad) * field2_W + m.disturbance_W;
  s.mag1_uT = q_WS1.conjugate() * kField_W;
  s.mag2_uT = q_WS2.conjugate() * field2_W;
  return s;
}

struct StreamRun {
  std::vector<double> t, err_deg, mag_arc_err_deg;
  double MaxErrAfter(double t_from) const {
    double e = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t_from) e = std::max(e, err_deg[i]);
    return e;
  }
  double MaxErrIn(double a, double b) const {
    double e = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= a && t[i] < b) e = std::max(e, err_deg[i]);
    return e;
  }
};

// Which vectors the method may use: the field (9D orientations) and the hinge axis.
struct Use {
  bool mag = true;
  bool axis = true;
};

StreamRun RunStream(const Motion& m, const MultiVectorParams& p, Use use = {},
                    double duration_s = 30.0, bool* degenerate = nullptr) {
  MultiVectorMethod mv({m.j1_S1, m.j2_S2, {}, use.axis}, p, use.mag);
  StreamRun r;
  for (int i = 0; i < static_cast<int>(duration_s * kRate_hz); ++i) {
    const double t = i / kRate_hz;
    Quat truth;
    const PairSample s = SampleAt(m, t, &truth);
    const Quat q = mv.Update(s);
    r.t.push_back(t);
    r.err_deg.push_back(RadToDeg(AngleBetween(q, truth)));
    // What the field alone would say (the shortest arc between the two fields in E1 and E2).
    const Quat arc = ShortestArc(s.q_E2S2 * s.mag2_uT, s.q_E1S1 * s.mag1_uT);
    r.mag_arc_err_deg.push_back(RadToDeg(AngleBetween(arc, truth)));
  }
  if (degenerate) *degenerate = mv.state().degenerate;
  return r;
}

// The whole series as a hinge pair with its joint centre at both sensors (zero lever arms given),
// and the true correction at every sample.
PairData Series(const Motion& m, double duration_s, std::vector<Quat>* truth) {
  PairData d;
  for (int i = 0; i < static_cast<int>(duration_s * kRate_hz); ++i) {
    Quat q;
    const PairSample s = SampleAt(m, i / kRate_hz, &q);
    truth->push_back(q);
    d.t_s.push_back(s.t_s);
    d.q_E1S1.push_back(s.q_E1S1);
    d.q_E2S2.push_back(s.q_E2S2);
    d.gyr1.push_back(Vec3::Zero());
    d.gyr2.push_back(Vec3::Zero());
    d.acc1.push_back(s.acc1);
    d.acc2.push_back(s.acc2);
    d.mag1_uT.push_back(s.mag1_uT);
    d.mag2_uT.push_back(s.mag2_uT);
  }
  d.j1_S1 = m.j1_S1;
  d.j2_S2 = m.j2_S2;
  d.hinge = true;
  d.r1_S1 = Vec3::Zero();
  d.r2_S2 = Vec3::Zero();
  return d;
}

TEST(MultiVector, RotationFromProfileRecoversAKnownRotation) {
  const Quat q = (Rz(0.7) * Rx(-0.3) * Ry(1.1)).normalized();
  Mat3 B = Mat3::Zero();
  for (const Vec3& b : {Vec3(1, 0, 0), Vec3(0.3, 1, 0), Vec3(0, 0.2, -1)})
    B += (q * b) * b.transpose();
  bool ok = false;
  EXPECT_LT(AngleBetween(RotationFromProfile(B, &ok), q), 1e-12);
  EXPECT_TRUE(ok);
  // One direction only: rank deficient.
  const Vec3 b(0, 0, 1);
  RotationFromProfile((q * b) * b.transpose(), &ok);
  EXPECT_FALSE(ok);
}

// B = R S with S symmetric positive definite is the profile of rotation R (its polar factor):
// well conditioned (the polar iteration), nearly singular and improper (the SVD: B = R diag(a, b,
// -c) with c < b still has the proper Wahba rotation R), and scaled by any positive factor.
TEST(MultiVector, RotationFromProfileIsThePlantedRotationOfAnyProfile) {
  const Quat q = (Rz(-2.1) * Rx(0.8) * Ry(0.4)).normalized();
  const Mat3 R = q.toRotationMatrix();
  const Mat3 V = (Rx(0.5) * Rz(1.3)).normalized().toRotationMatrix();
  const Vec3 planted_diagonals[] = {
      {3.0, 2.0, 1.0},    // well conditioned
      {1.0, 1.0, 1.0},    // isotropic
      {1.0, 1.0, 5e-6},   // det just above 1e-6 |B|^3: the polar iteration at condition 2e5
      {5.0, 0.3, 1e-7},   // det below 1e-6 |B|^3: the SVD
      {2.0, 1.0, -0.25},  // improper: the SVD, R
      {1e4, 2e3, 7e2},    // large weights
  };
  for (const Vec3& d : planted_diagonals) {
    const Mat3 S = V * d.asDiagonal() * V.transpose();
    bool ok = false;
    const Quat got = RotationFromProfile(R * S, &ok);
    EXPECT_LT(AngleBetween(got, q), 1e-12) << d.transpose();
    EXPECT_TRUE(ok) << d.transpose();
    EXPECT_NEAR(got.norm(), 1.0, 1e-15);
  }
}

// Near rank 2 (the windowed profile's usual case; the third singular value's sign is noise) the
// cofactor path gives the planted rotation for either sign of det B, also where the improper third
// value is close to the second (there the cofactor matrix's signs could mislead: the optimality
// check hands it to the SVD); from a hint (the previous estimate: near, far, the opposite turn) the
// Newton path gives the same rotation or declines, never another stationary point.
TEST(MultiVector, RotationFromProfileNearRankTwoAndFromAHint) {
  const Quat q = (Rz(0.9) * Rx(-1.2) * Ry(2.3)).normalized();
  const Mat3 R = q.toRotationMatrix();
  const Mat3 V = (Ry(0.7) * Rx(-0.4)).normalized().toRotationMatrix();
  const Vec3 planted_diagonals[] = {
      {5.0, 0.3, 1e-4}, {5.0, 0.3, -1e-4}, {4e3, 900.0, -3.0},  {4e3, 900.0, 2.0},
      {2.0, 1.0, -0.9}, {2.0, 1.0, -0.6},  {1.0, 0.02, -0.001}, {3.0, 2.0, 1.0},
  };
  const Quat hints[] = {
      q,
      (q * QuatFromRotationVector(Vec3(0.01, -0.02, 0.005))).normalized(),
      (q * QuatFromRotationVector(Vec3(0.6, 0.3, -0.4))).normalized(),
      (q * QuatFromRotationVector(Vec3(0.0, 3.1, 0.0))).normalized(),  // nearly the opposite turn
      Quat::Identity(),
  };
  for (const Vec3& d : planted_diagonals) {
    const Mat3 B = R * V * d.asDiagonal() * V.transpose();
    bool ok = false;
    rfu::ProfileSolve how = rfu::ProfileSolve::kSvd;
    EXPECT_LT(AngleBetween(RotationFromProfile(B, &ok, &how), q), 1e-11) << d.transpose();
    EXPECT_TRUE(ok) << d.transpose();
    // The fast paths are the ones taken: the polar iteration where B is far from singular and
    // proper, the cofactor path near rank 2 (either sign), the SVD only where the improper third
    // value is close to the second ({2, 1, -0.9}: X's determinant is not positive).
    // det B > 1e-6 |B|_F^3 (B = R V diag(d) V^T: det = d0 d1 d2, |B|_F = |d|).
    const bool proper_and_regular = d.prod() > 1e-6 * std::pow(d.norm(), 3);
    const bool svd_case = d == Vec3(2.0, 1.0, -0.9);
    EXPECT_EQ(how, svd_case             ? rfu::ProfileSolve::kSvd
                   : proper_and_regular ? rfu::ProfileSolve::kPolar
                                        : rfu::ProfileSolve::kCofactor)
        << d.transpose();
    rfu::ProfileSolve hinted = rfu::ProfileSolve::kSvd;
    RotationFromProfile(B, hints[1], &hinted);  // 0.02 rad away
    EXPECT_EQ(hinted, rfu::ProfileSolve::kHinted) << d.transpose();
    for (const Quat& h : hints) {
      const Quat got = RotationFromProfile(B, h);
      EXPECT_LT(AngleBetween(got, q), 1e-11) << d.transpose() << " hint " << h.coeffs().transpose();
      // The same sign as a solve from scratch (what the method's outputs were before the hint).
      EXPECT_GT(got.coeffs().dot(RotationFromProfile(B).coeffs()), 0.0) << d.transpose();
    }
  }
}

// A filter told that the correction moves fast (0.2 rad/sqrt(s)) forgets its prior within about
// a second: for checks that every observation pulls to the exact answer.
MultiVectorParams Fast() {
  MultiVectorParams p;
  p.tilt_walk_rad_sqrt_s = 0.2;
  p.heading_walk_rad_sqrt_s = 0.2;
  return p;
}

TEST(MultiVector, RecoversAPlantedConstantCorrection) {
  const StreamRun r = RunStream(Motion{}, {});
  // Exact, noise-free inputs: every observation agrees with the planted correction. The prior
  // (identity, sigma 0.5 rad) pulls the first estimates back; its share decays as the
  // observations' information accumulates, exponentially once the random walk lets the oldest go
  // (with the default walk and the heading's weak information here, over several seconds).
  EXPECT_GT(r.err_deg.front(), 1e-3);
  EXPECT_LT(r.MaxErrAfter(1.0), 0.5);    // measured 0.22 deg
  EXPECT_LT(r.MaxErrAfter(20.0), 1e-3);  // measured 1.0e-4 deg
  EXPECT_LT(RunStream(Motion{}, Fast()).MaxErrAfter(10.0), 1e-6);
}

TEST(MultiVector, EachVectorAloneSuffices) {
  // The joint-centre acceleration alone (full vectors with horizontal parts) fixes the rotation.
  EXPECT_LT(RunStream(Motion{}, Fast(), {false, false}).MaxErrAfter(25.0), 1e-5);
  // Gravity alone cannot see the heading: with the field it can.
  Motion vertical;
  vertical.horizontal_acc = false;
  EXPECT_LT(RunStream(vertical, Fast(), {true, false}).MaxErrAfter(10.0), 1e-6);
  // ... or with the hinge axis (where it is used: axis_noise_rad > 0), which moves in both frames
  // as the segments rotate.
  MultiVectorParams with_axis = Fast();
  with_axis.axis_noise_rad = 0.1;
  EXPECT_LT(RunStream(vertical, with_axis, {false, true}).MaxErrAfter(10.0), 1e-6);
  EXPECT_NEAR(RunStream(vertical, {}, {false, true}).MaxErrAfter(20.0), 35.0, 1.0);  // not used
}

TEST(MultiVector, GravityAloneIsDegenerateAndHoldsTheHeading) {
  Motion vertical;
  vertical.horizontal_acc = false;
  vertical.q_E1E2 = [](double) { return Rz(DegToRad(20.0)); };  // a pure heading offset
  bool degenerate = false;
  const StreamRun r = RunStream(vertical, {}, {false, false}, 10.0, &degenerate);
  EXPECT_TRUE(degenerate);
  // The tilt is right (none here); the heading stays where it started (identity): 20 deg off.
  EXPECT_NEAR(r.err_deg.back(), 20.0, 1e-6);
}

TEST(MultiVector, TracksAPlantedTimeVaryingCorrection) {
  // A heading that swings by +-10 deg over 10 s and a tilt of +-3 deg over 7 s, tracked by a filter
  // told that the correction walks by 0.2 rad/sqrt(s).
  Motion m;
  const double A = DegToRad(10.0), w = 2 * kPi / 10.0, B = DegToRad(3.0), v = 2 * kPi / 7.0;
  m.q_E1E2 = [=](double t) {
    return (Rz(DegToRad(30.0) + A * std::sin(w * t)) * Rx(B * std::sin(v * t))).normalized();
  };
  MultiVectorParams p;
  p.tilt_walk_rad_sqrt_s = 0.2;
  p.heading_walk_rad_sqrt_s = 0.2;
  const StreamRun r = RunStream(m, p);
  // A random-walk Kalman filter lags a rotation turning at rate w by about w T, T = 1 / sqrt(q I)
  // its time constant, q the walk's variance rate and I the information per second about the
  // heading, the weakest axis here: 100 Hz x (2^2 + 1.5^2) / 2 m^2/s^4 of horizontal acceleration
  // x 1 / acc_noise^2. The planted correction turns at most at hypot(A w, B v).
  const double info_per_s =
      kRate_hz * 0.5 * (2.0 * 2.0 + 1.5 * 1.5) / (p.acc_noise_m_s2 * p.acc_noise_m_s2);
  const double T =
      1.0 / std::sqrt(p.heading_walk_rad_sqrt_s * p.heading_walk_rad_sqrt_s * info_per_s);
  const double lag_bound_deg = RadToDeg(std::hypot(A * w, B * v) * T);
  const double causal = r.MaxErrAfter(2.0);
  std::cout << "time-varying correction: causal " << causal << " deg (bound " << lag_bound_deg
            << ")";
  EXPECT_LT(causal, lag_bound_deg);        // measured 1.90 against 3.8 deg
  EXPECT_GT(causal, 0.1 * lag_bound_deg);  // a lag there is
  // The smoother fuses the estimates from the past and from the future: it has no lag.
  std::vector<Quat> truth;
  const PairData d = Series(m, 30.0, &truth);
  const std::vector<Quat> smooth = MultiVectorSmooth(d, p).q_E1E2;
  ASSERT_EQ(smooth.size(), truth.size());
  double worst = 0.0;
  for (std::size_t i = 200; i + 200 < smooth.size(); ++i)
    worst = std::max(worst, RadToDeg(AngleBetween(smooth[i], truth[i])));
  std::cout << ", smoother " << worst << " deg\n";
  EXPECT_LT(worst, 0.3 * causal);
}

// The flaw the filter replaces: a heading no observation sees (gravity alone, noisy) must not be
// steered by the noise. 20 s of still segments whose accelerations carry 0.2 m/s^2 of independent
// noise at each sensor: a Wahba fit of the first second alone turned the heading by 88 deg.
TEST(MultiVector, NoiseWithoutHeadingInformationLeavesTheHeading) {
  Motion still;
  still.horizontal_acc = false;
  MultiVectorMethod mv({still.j1_S1, still.j2_S2, {}, false}, {}, false);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    Quat truth;
    PairSample s = SampleAt(still, i / kRate_hz, &truth);
    s.acc1 += Vec3(noise(rng), noise(rng), noise(rng));
    s.acc2 += Vec3(noise(rng), noise(rng), noise(rng));
    const Quat q = mv.Update(s);
    // The planted heading (35 deg) is unobservable: the estimate stays near identity, 35 deg off.
    worst = std::max(worst, std::abs(RadToDeg(AngleBetween(q, truth)) - 35.0));
  }
  std::cout << "still segments: heading moved by at most " << worst << " deg\n";
  EXPECT_LT(worst, 5.0);
}

TEST(MultiVector, RejectsAFieldThatDiffersBetweenTheSensors) {
  // 10 s of a local disturbance at sensor 2 (a steel object: +25 uT, changing norm and dip).
  // Gravity alone gives no heading, so the field is the only heading source: the estimate must
  // hold.
  Motion m;
  m.horizontal_acc = false;
  m.disturbance_W = Vec3(15.0, 0.0, 20.0);
  m.t0 = 10.0;
  m.t1 = 20.0;
  const StreamRun r = RunStream(m, {}, {true, false});
  double mag_worst = 0.0;
  for (std::size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] >= 10.0 && r.t[i] < 20.0) mag_worst = std::max(mag_worst, r.mag_arc_err_deg[i]);
  EXPECT_GT(mag_worst, 15.0);  // the disturbance matters
  EXPECT_LT(r.MaxErrIn(10.0, 20.0), 1.0);
  // Back to exact once the field agrees again, at the filter's pace (measured 1.3e-3 deg after
  // 1 s, as the heading's small error of the disturbance is forgotten).
  EXPECT_LT(r.MaxErrAfter(21.0), 0.01);
  EXPECT_LT(r.MaxErrAfter(29.0), 1e-3);
}

TEST(MultiVector, OutvotesAFieldTurnedWithoutChangingNormOrDip) {
  // A direction-only disturbance (the field at sensor 2 turned 30 deg about the vertical): norm and
  // dip agree, so only the robust weights against the heading of the accelerations and of the
  // hinge axis can reject it.
  Motion m;
  m.turn_rad = DegToRad(30.0);
  m.t0 = 10.0;
  m.t1 = 20.0;
  // Noise-free accelerations given their clean-lab sigma (0.5 m/s^2) and the hinge axis: with the
  // realistic default (2 m/s^2, no axis) the field, 400 times heavier per sample, drags the
  // heading along once its robust factor has let it in.
  MultiVectorParams clean;
  clean.acc_noise_m_s2 = 0.5;
  clean.axis_noise_rad = 0.1;
  const StreamRun r = RunStream(m, clean);
  double mag_worst = 0.0;
  for (std::size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] >= 10.0 && r.t[i] < 20.0) mag_worst = std::max(mag_worst, r.mag_arc_err_deg[i]);
  EXPECT_GT(mag_worst, 25.0);
  EXPECT_LT(r.MaxErrIn(10.0, 20.0), 2.0);
}

TEST(MultiVector, IgnoresTheFieldWithoutTheMagnetometer) {
  Motion m;
  m.disturbance_W = Vec3(200.0, -300.0, 100.0);  // garbage at sensor 2 all the time
  m.t0 = 0.0;
  m.t1 = 1e9;
  EXPECT_LT(RunStream(m, Fast(), {false, true}).MaxErrAfter(25.0), 1e-5);
}

TEST(MultiVector, BothFormsRunThroughTheRegistry) {
  // The pipeline's entry point (registry lookup, joint-centre transfer with the given zero lever
  // arms) recovers the planted correction with either form.
  std::vector<Quat> truth;
  const PairData d = Series(Motion{}, 30.0, &truth);
  RfuParams params;
  params.multi_vector = Fast();
  for (const char* method : {"multi_vector", "multi_vector_smooth"}) {
    const RfuResult r = EstimateCorrection(method, d, params);
    ASSERT_EQ(r.q_E1E2.size(), truth.size()) << method;
    EXPECT_EQ(r.status, RfuStatus::kOk) << method;
    // After 10 s (the smoother: 10 s from both ends, where its backward pass still carries its
    // prior's share, 1e-5 rad 2 s from the end).
    const bool smooth = std::string(method) == "multi_vector_smooth";
    for (std::size_t i = 1000; i + (smooth ? 1000 : 0) < truth.size(); ++i)
      ASSERT_LT(AngleBetween(r.q_E1E2[i], truth[i]), 1e-7) << method << " at " << i;
  }
  EXPECT_TRUE(UsesJointCentre("multi_vector", RfuParams{}));
  EXPECT_FALSE(FindRfuMethod("multi_vector_smooth").causal);
}

TEST(MultiVector, InvalidParamsNameTheField) {
  MultiVectorParams p;
  p.heading_walk_rad_sqrt_s = 0.0;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("heading_walk_rad_sqrt_s"), std::string::npos);
  }
  p = {};
  p.axis_noise_rad = -1.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = {};
  p.observability_window_s = 0.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace rfu
