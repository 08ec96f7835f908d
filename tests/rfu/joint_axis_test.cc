// Joint axis identification (Seel et al. 2014): a perfect hinge is recovered exactly (batch and
// streaming), signs follow the conventions (and a flipped sensor), degenerate input gives a status.
// The simulated knee's axes: tests/integration/joint_axis_walking_test.cc.

#include "rfu/joint_axis.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

struct Hinge {
  std::vector<Vec3> g1, g2;
  Vec3 j1, j2;
};

// Segment 1 rotates arbitrarily; segment 2 turns about the hinge by theta(t). j2 is fixed in S2,
// and q_S1S2(theta) = q0 * exp(theta/2 j2), so j1 = q0 * j2 is fixed in S1 and w_S2 = q_S1S2* w_S1
// + theta' j2.
Hinge MakeHinge(const Quat& q0, const Vec3& j2_S2, int n = 2000) {
  Hinge h;
  h.j2 = j2_S2.normalized();
  h.j1 = q0 * h.j2;
  for (int i = 0; i < n; ++i) {
    const double t = 0.01 * i;
    const Vec3 w1(1.2 * std::sin(0.9 * t), 0.8 * std::cos(1.3 * t + 0.4),
                  0.6 * std::sin(0.5 * t + 1.0));
    const double theta = 0.8 * std::sin(2.0 * t), theta_dot = 1.6 * std::cos(2.0 * t);
    const Quat q_S1S2 = q0 * rfu::QuatFromAxisAngle(h.j2, theta);
    h.g1.push_back(w1);
    h.g2.push_back(q_S1S2.conjugate() * w1 + theta_dot * h.j2);
  }
  return h;
}

constexpr double kExactDeg =
    0.01;  // a perfect hinge with exact rates: only the solver's tolerance remains

double AngleDeg(const Vec3& a, const Vec3& b) {
  return rfu::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(JointAxis, APerfectHingeIsRecoveredWithTheHintedSign) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0.3, 1, -0.2), 1.1), Vec3(0.2, -0.5, 0.84));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, h.j2), kExactDeg);  // relative sign from the rate correlation
  EXPECT_LT(r.relative_residual, 1e-4);
  EXPECT_NEAR(r.j1_S1.norm(), 1.0, 1e-12);
  // The opposite hint flips both axes together.
  const auto f = rfu::IdentifyJointAxis(h.g1, h.g2, {}, -h.j1);
  EXPECT_LT(AngleDeg(f.j1_S1, -h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(f.j2_S2, -h.j2), kExactDeg);
}

TEST(JointAxis, ASensorMountedUpsideDownGetsItsAxisFlippedWithIt) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(1, 0, 0.5), -0.7), Vec3(0, 0, 1));
  // Sensor 2 turned 180 deg about its x axis: its readings and its axis both change sign in y and
  // z.
  const Quat flip = rfu::QuatFromAxisAngle(Vec3::UnitX(), M_PI);
  std::vector<Vec3> g2f;
  for (const auto& g : h.g2) g2f.push_back(flip.conjugate() * g);
  const auto r = rfu::IdentifyJointAxis(h.g1, g2f, {}, h.j1);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, flip.conjugate() * h.j2), kExactDeg);
  // So the joint axis expressed through either sensor is the same physical direction (the rate of
  // the hinge angle, g2.j2 - (q_S1S2* g1).j2, keeps its sign).
  const auto plain = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1);
  for (std::size_t i = 0; i < 50; ++i)
    EXPECT_NEAR(h.g2[i].dot(plain.j2_S2), g2f[i].dot(r.j2_S2), 1e-6);
}

TEST(JointAxis, NoHintMeansTheLargestComponentOfJ1IsPositive) {
  const Hinge h = MakeHinge(Quat::Identity(), Vec3(0.1, -0.9, 0.2));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2);
  // The largest component of the true j1 = (0.1, -0.9, 0.2)/|.| is y, negative: the convention
  // flips it.
  EXPECT_GT(r.j1_S1.y(), 0.9);
  EXPECT_LT(AngleDeg(r.j1_S1, -h.j1), kExactDeg);
}

TEST(JointAxis, TooLittleRotationGivesAStatusAndTheHints) {
  std::vector<Vec3> g1(100, Vec3(0.01, 0, 0)), g2(100, Vec3(0, 0.01, 0));
  const auto r = rfu::IdentifyJointAxis(g1, g2, {}, Vec3(0, 0, 2), Vec3(0, 1, 0));
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kTooFewSamples);
  EXPECT_EQ(r.j1_S1, Vec3(0, 0, 1));
  EXPECT_EQ(r.j2_S2, Vec3(0, 1, 0));
  EXPECT_THROW(rfu::IdentifyJointAxis(g1, std::vector<Vec3>(3)), std::invalid_argument);
  rfu::JointAxisParams bad;
  bad.starts = 0;
  EXPECT_THROW(rfu::IdentifyJointAxis(g1, g2, bad), std::invalid_argument);
  for (double* tol : {&bad.function_tolerance, &bad.gradient_tolerance, &bad.parameter_tolerance}) {
    bad = {};
    *tol = 0.0;
    EXPECT_THROW(rfu::IdentifyJointAxis(g1, g2, bad), std::invalid_argument);
  }
}

// The streaming form collects the samples it keeps (both rates at least min_rate_rad_s) and
// recovers the planted hinge as the batch form does (checked against the planted axes, not against
// IdentifyJointAxis, which it calls).
TEST(JointAxisAccumulator, RecoversAPerfectHingeSampleBySample) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0.3, 1, -0.2), 1.1), Vec3(0.2, -0.5, 0.84));
  rfu::JointAxisAccumulator acc;
  std::size_t both_rotate = 0;  // samples whose rates both reach the default 0.5 rad/s
  for (std::size_t i = 0; i < h.g1.size(); ++i) {
    acc.Add(h.g1[i], h.g2[i]);
    if (h.g1[i].norm() >= 0.5 && h.g2[i].norm() >= 0.5) ++both_rotate;
  }
  EXPECT_EQ(acc.size(), both_rotate);
  EXPECT_LT(both_rotate, h.g1.size());  // some samples are left out
  const auto r = acc.Result(h.j1);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, h.j2), kExactDeg);
}

}  // namespace

namespace {

TEST(JointAxis, WithAHintForEachSensorEachAxisTakesItsOwnSign) {
  // A joint whose proximal segment barely turns about the axis while its rate along the axis
  // anti-correlates with the distal one (like the pelvis at the hip): the correlation rule would
  // flip j2, the hints do not.
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0, 1, 0), 0.4), Vec3(0, 0, 1));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1, h.j2);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, h.j2), kExactDeg);
  const auto flipped = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1, -h.j2);
  EXPECT_LT(AngleDeg(flipped.j2_S2, -h.j2), kExactDeg);  // the caller's placement knowledge wins
}

// Seel's cost, sum over samples (both rates >= 0.5 rad/s, the default) of (|g1 x j1| - |g2 x
// j2|)^2, at the axes of angles x = (phi1, theta1, phi2, theta2) (j = (cos phi cos theta, cos phi
// sin theta, sin phi)), summed in long double: the test's own, independent of the fit's code.
double SeelCost(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2, const double* x) {
  const Vec3 j1(std::cos(x[0]) * std::cos(x[1]), std::cos(x[0]) * std::sin(x[1]), std::sin(x[0]));
  const Vec3 j2(std::cos(x[2]) * std::cos(x[3]), std::cos(x[2]) * std::sin(x[3]), std::sin(x[2]));
  long double sum = 0;
  for (std::size_t i = 0; i < g1.size(); ++i) {
    if (g1[i].norm() < 0.5 || g2[i].norm() < 0.5) continue;
    const long double e = g1[i].cross(j1).norm() - g2[i].cross(j2).norm();
    sum += e * e;
  }
  return static_cast<double>(sum);
}

// A joint that is not a hinge (segment 2 also turns about a second axis by as much as about the
// first) with noisy rates has a flat valley of nearly equally good axes. The fit must stop at the
// cost's minimum, where its gradient vanishes (central differences of the test's own cost), not
// where a loose stopping rule left it: with Ceres' default tolerances |grad| / cost was 1.7e-3
// here, with JointAxisParams' 1e-6 (December 2026).
TEST(JointAxis, AFlatValleyIsFitToTheCostsMinimum) {
  const Vec3 j2 = Vec3(0.2, -0.5, 0.84).normalized(), k2 = Vec3(1, 0.3, 0.1).normalized();
  const Quat q0 = rfu::QuatFromAxisAngle(Vec3(0.3, 1, -0.2), 1.1);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);  // [rad/s]
  const auto n3 = [&] { return Vec3(noise(rng), noise(rng), noise(rng)); };
  std::vector<Vec3> g1, g2;
  for (int i = 0; i < 2000; ++i) {
    const double t = 0.01 * i;
    const Vec3 w1(1.2 * std::sin(0.9 * t), 0.8 * std::cos(1.3 * t + 0.4),
                  0.6 * std::sin(0.5 * t + 1.0));
    const double a = 0.8 * std::sin(2.0 * t), a_dot = 1.6 * std::cos(2.0 * t);
    const double b = 0.8 * std::sin(1.7 * t + 0.3), b_dot = 1.36 * std::cos(1.7 * t + 0.3);
    // q_S1S2 = q0 exp(a j2) exp(b k2): the rate of S2 relative to S1, in S2, is
    // exp(b k2)* (a' j2) + b' k2.
    const Quat qb = rfu::QuatFromAxisAngle(k2, b);
    const Quat q_S1S2 = q0 * rfu::QuatFromAxisAngle(j2, a) * qb;
    g1.push_back(w1 + n3());
    g2.push_back(q_S1S2.conjugate() * w1 + qb.conjugate() * (a_dot * j2) + b_dot * k2 + n3());
  }
  const auto r = rfu::IdentifyJointAxis(g1, g2, {}, q0 * j2);
  ASSERT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_GT(r.relative_residual, 0.3);  // far from a hinge: the valley is wide
  const double x[4] = {std::asin(r.j1_S1.z()), std::atan2(r.j1_S1.y(), r.j1_S1.x()),
                       std::asin(r.j2_S2.z()), std::atan2(r.j2_S2.y(), r.j2_S2.x())};
  const double cost = SeelCost(g1, g2, x);
  double grad_sq = 0.0;
  for (int k = 0; k < 4; ++k) {
    constexpr double h = 1e-6;
    double xp[4], xm[4];
    std::copy(x, x + 4, xp);
    std::copy(x, x + 4, xm);
    xp[k] += h;
    xm[k] -= h;
    const double g = (SeelCost(g1, g2, xp) - SeelCost(g1, g2, xm)) / (2.0 * h);
    grad_sq += g * g;
  }
  // Between the tight rules' 1e-6 and the loose ones' 1.7e-3 (the comment above).
  constexpr double kStationaryRelative = 1e-5;
  EXPECT_LT(std::sqrt(grad_sq), kStationaryRelative * cost);
}

}  // namespace

namespace {

// ---------------------------------------------------------------------------------------------------------
// Identifiability: whether the movement determines the axes. Independent answers: a planar movement
// whose two segments turn about the axis at proportional rates, w2 = c w1, leaves a whole cone of
// axes with zero residual (|w1| sin(a1) = c |w1| sin(a2) for any a1, a2 with sin(a1) = c sin(a2)),
// so the cost is flat there; the same planar hinge with rates that are not proportional has one
// solution, the true axes (a kink of the residual, not a flat valley); a rich movement (the hinge
// above) is determined in every direction.

// Both segments turn about the hinge only: w1 = a(t) j1, w2 = b(t) j2.
Hinge PlanarHinge(const Vec3& j1, const Vec3& j2, bool proportional) {
  Hinge h;
  h.j1 = j1.normalized();
  h.j2 = j2.normalized();
  for (int i = 0; i < 2000; ++i) {
    const double t = 0.01 * i;
    const double a = 1.5 * std::sin(1.6 * t) + 0.2 * std::sin(4.1 * t);
    const double b = proportional ? -0.7 * a : 1.1 * std::cos(0.7 * t + 0.3) - 0.4 * a;
    h.g1.push_back(a * h.j1);
    h.g2.push_back(b * h.j2);
  }
  return h;
}

TEST(JointAxisIdentifiability, ProportionalPlanarRatesLeaveTheAxesUndetermined) {
  const Vec3 j1(0.1, 0.2, 0.97), j2(-0.3, 0.9, 0.2);
  const Hinge h = PlanarHinge(j1, j2, true);
  rfu::JointAxisParams p;
  p.min_rate_rad_s = 0.1;  // (the planar rates pass through zero)
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, p);
  EXPECT_LT(r.identifiability, 0.01);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kNotIdentifiable);
  EXPECT_STREQ(rfu::ToString(r.status), "not_identifiable");
  // The check can be switched off: the (arbitrary) fit is then called ok.
  p.min_identifiability = 0.0;
  EXPECT_EQ(rfu::IdentifyJointAxis(h.g1, h.g2, p).status, rfu::JointAxisStatus::kOk);
}

TEST(JointAxisIdentifiability, PlanarRatesThatAreNotProportionalDetermineTheAxes) {
  const Vec3 j1(0.1, 0.2, 0.97), j2(-0.3, 0.9, 0.2);
  const Hinge h = PlanarHinge(j1, j2, false);
  rfu::JointAxisParams p;
  p.min_rate_rad_s = 0.1;
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, p, j1, j2);
  // The figure is a secant over 2 deg, so the residual's kink at the true axes (|gyr x j| = 0 on an
  // exact planar hinge) reads as determined, not flat, whereas a derivative there would be zero.
  EXPECT_GT(r.identifiability, 0.1);
  EXPECT_NE(r.status, rfu::JointAxisStatus::kNotIdentifiable);
  // (Levenberg-Marquardt does not converge onto that kink: with exact, noise-free planar rates it
  // stops a few degrees short (here 5 and 7 deg) with kNoConvergence. Noise or any out-of-plane
  // rotation smooths the residual; the other tests recover the axes to 0.01 deg.)
}

TEST(JointAxisIdentifiability, ARichMovementIsDeterminedInEveryDirection) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0.3, 1, -0.2), 1.1), Vec3(0.2, -0.5, 0.84));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_GT(r.identifiability, 0.1);
  // The figure is a property of the movement: the same at either sign of the axes.
  const auto f = rfu::IdentifyJointAxis(h.g1, h.g2, {}, -h.j1);
  EXPECT_NEAR(f.identifiability, r.identifiability, 1e-9 + 1e-6 * r.identifiability);
}

TEST(JointAxisIdentifiability, NegativeOrNonFiniteThresholdsAreRefused) {
  rfu::JointAxisParams p;
  p.min_identifiability = -0.1;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.min_identifiability = std::nan("");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
