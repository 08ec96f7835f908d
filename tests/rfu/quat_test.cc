// Tests of rfu/quat.h and WrapPi (rfu/units.h) against textbook rotations and closed-form results.
//
// Conventions (docs/conventions.md): Hamilton quaternions, raw numbers scalar first [w, x, y, z],
// q_AB maps coordinates in B into A: v_A = q_AB * v_B; q_AC = q_AB * q_BC.

#include "rfu/quat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::kPi;
using rfu::Quat;
using rfu::Vec3;
using rfutest::SameRotation;
using rfutest::VecNear;

// Closed-form results evaluated in double precision: a few ulps of 1 are ~1e-16; 1e-12 leaves room
// for the handful of multiply-adds in each rotation without hiding any real error (a wrong axis or
// sign is O(1)).
constexpr double kExactTol = 1e-12;
// Angles obtained from atan2/acos of computed quantities: atan2 keeps full precision, 1e-9 rad is
// still five orders of magnitude below the smallest error a wrong formula would produce in these
// tests.
constexpr double kAngleTol = 1e-9;

const double kC45 = std::cos(kPi / 4.0);
const double kS45 = std::sin(kPi / 4.0);

bool AllFinite(const Quat& q) { return q.coeffs().allFinite(); }

// ---------------------------------------------------------------------------------------------------------
// [w, x, y, z] I/O order
// ---------------------------------------------------------------------------------------------------------

// WrapPi's fast path for angles already in range against its definition (remainder by 2 pi, then
// -pi moved to pi), bit for bit: the boundaries and their neighbours, multiples of pi, and random
// angles near and far.
TEST(WrapPi, IsRemainderByTwoPiWithMinusPiMovedToPi) {
  auto definition = [](double a) {
    double r = std::remainder(a, 2.0 * rfu::kPi);
    if (r <= -rfu::kPi) r += 2.0 * rfu::kPi;
    return r;
  };
  std::vector<double> xs = {0.0,
                            -0.0,
                            rfu::kPi,
                            -rfu::kPi,
                            2 * rfu::kPi,
                            -2 * rfu::kPi,
                            3 * rfu::kPi,
                            1e300,
                            -1e-300,
                            std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  for (const double b : {rfu::kPi, -rfu::kPi, 3 * rfu::kPi}) {
    xs.push_back(std::nextafter(b, 0.0));
    xs.push_back(std::nextafter(b, 10.0 * b));
  }
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> near(-4.0, 4.0), far(-1e4, 1e4);
  for (int i = 0; i < 20000; ++i) xs.push_back(i % 2 ? near(rng) : far(rng));
  for (const double x : xs) {
    const double got = rfu::WrapPi(x), want = definition(x);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(got)) << x;
    } else {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want)) << x;
    }
  }
}

TEST(QuatIo, WxyzNinetyDegreesAboutZRotatesXToY) {
  // [cos45, 0, 0, sin45] is +90 deg about z: x_B -> y_A.
  const Quat q_AB = rfu::QuatFromWxyz(kC45, 0.0, 0.0, kS45);
  EXPECT_TRUE(VecNear(q_AB * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
  EXPECT_TRUE(VecNear(q_AB * Vec3::UnitY(), -Vec3::UnitX(), kExactTol));
  EXPECT_TRUE(VecNear(q_AB * Vec3::UnitZ(), Vec3::UnitZ(), kExactTol));
  // Eigen accessors agree with the raw order.
  EXPECT_NEAR(q_AB.w(), kC45, kExactTol);
  EXPECT_NEAR(q_AB.z(), kS45, kExactTol);
  EXPECT_NEAR(q_AB.x(), 0.0, kExactTol);
  EXPECT_NEAR(q_AB.y(), 0.0, kExactTol);
}

TEST(QuatIo, WxyzNinetyDegreesAboutXAndY) {
  // [cos45, sin45, 0, 0]: +90 deg about x takes y to z.
  const Quat qx = rfu::QuatFromWxyz(kC45, kS45, 0.0, 0.0);
  EXPECT_TRUE(VecNear(qx * Vec3::UnitY(), Vec3::UnitZ(), kExactTol));
  // [cos45, 0, sin45, 0]: +90 deg about y takes z to x.
  const Quat qy = rfu::QuatFromWxyz(kC45, 0.0, kS45, 0.0);
  EXPECT_TRUE(VecNear(qy * Vec3::UnitZ(), Vec3::UnitX(), kExactTol));
}

TEST(QuatIo, ArrayOverloadUsesScalarFirst) {
  const std::array<double, 4> wxyz = {kC45, 0.0, 0.0, kS45};
  const Quat q = rfu::QuatFromWxyz(wxyz);
  EXPECT_TRUE(VecNear(q * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
}

TEST(QuatIo, ToWxyzPutsScalarFirst) {
  // 90 deg about z: w = cos45 first, z = sin45 last.
  const Quat q(Eigen::AngleAxisd(kPi / 2.0, Vec3::UnitZ()));
  const std::array<double, 4> a = rfu::QuatToWxyz(q);
  EXPECT_NEAR(a[0], kC45, kExactTol);
  EXPECT_NEAR(a[1], 0.0, kExactTol);
  EXPECT_NEAR(a[2], 0.0, kExactTol);
  EXPECT_NEAR(a[3], kS45, kExactTol);
}

TEST(QuatIo, ToWxyzKeepsSignAndDistinctComponents) {
  // A unit quaternion with distinct components and w < 0: [-0.5, 0.5, -0.1, 0.7] has norm
  // sqrt(0.25 + 0.25 + 0.01 + 0.49) = 1.
  const Quat q = rfu::QuatFromWxyz(-0.5, 0.5, -0.1, 0.7);
  const std::array<double, 4> a = rfu::QuatToWxyz(q);
  EXPECT_NEAR(a[0], -0.5, kExactTol);  // as stored: no sign change
  EXPECT_NEAR(a[1], 0.5, kExactTol);
  EXPECT_NEAR(a[2], -0.1, kExactTol);
  EXPECT_NEAR(a[3], 0.7, kExactTol);
}

TEST(QuatIo, FromWxyzNormalisesAndZeroGivesIdentity) {
  const Quat q = rfu::QuatFromWxyz(2.0 * kC45, 0.0, 0.0, 2.0 * kS45);
  EXPECT_NEAR(q.norm(), 1.0, kExactTol);
  EXPECT_TRUE(VecNear(q * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
  const Quat z = rfu::QuatFromWxyz(0.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(AllFinite(z));
  EXPECT_TRUE(SameRotation(z, Quat::Identity(), kExactTol));
}

// ---------------------------------------------------------------------------------------------------------
// Composition q_AC = q_AB * q_BC
// ---------------------------------------------------------------------------------------------------------

TEST(QuatCompose, TextbookChainOfTwoNinetyDegreeRotations) {
  // q_BC: +90 deg about x (z_C -> -y_B); q_AB: +90 deg about z (-y_B -> +x_A). So z_C is x_A.
  const Quat q_AB = rfu::QuatFromWxyz(kC45, 0.0, 0.0, kS45);
  const Quat q_BC = rfu::QuatFromWxyz(kC45, kS45, 0.0, 0.0);
  const Quat q_AC = q_AB * q_BC;
  EXPECT_TRUE(VecNear(q_BC * Vec3::UnitZ(), -Vec3::UnitY(), kExactTol));
  EXPECT_TRUE(VecNear(q_AC * Vec3::UnitZ(), Vec3::UnitX(), kExactTol));
  // x_C: stays x_B under q_BC, then becomes y_A.
  EXPECT_TRUE(VecNear(q_AC * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
  // The other order is a different rotation: q_BC * q_AB takes z to -y.
  EXPECT_TRUE(VecNear((q_BC * q_AB) * Vec3::UnitZ(), -Vec3::UnitY(), kExactTol));
}

TEST(QuatCompose, ComposedRotationEqualsSuccessiveApplication) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Quat q_AB = rfutest::RandomQuat(rng);
    const Quat q_BC = rfutest::RandomQuat(rng);
    const Vec3 v_C(n(rng), n(rng), n(rng));
    EXPECT_TRUE(VecNear((q_AB * q_BC) * v_C, q_AB * (q_BC * v_C), kExactTol * (1.0 + v_C.norm())));
  }
}

// ---------------------------------------------------------------------------------------------------------
// Angles, Canonical
// ---------------------------------------------------------------------------------------------------------

TEST(QuatAngle, NegatedQuaternionIsSameRotation) {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 50; ++i) {
    const Quat q = rfutest::RandomQuat(rng);
    const Quat mq(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_NEAR(rfu::AngleBetween(q, mq), 0.0, kAngleTol);
    EXPECT_NEAR(rfu::AngleBetween(mq, q), 0.0, kAngleTol);
  }
}

TEST(QuatAngle, KnownAngles) {
  const Quat I = Quat::Identity();
  const Quat rz90 = rfu::QuatFromAxisAngle(Vec3::UnitZ(), kPi / 2.0);
  EXPECT_NEAR(rfu::AngleBetween(I, rz90), kPi / 2.0, kAngleTol);
  EXPECT_NEAR(rfu::RotationAngle(rz90), kPi / 2.0, kAngleTol);
  // 180 deg about x: the largest possible angle.
  EXPECT_NEAR(rfu::AngleBetween(I, rfu::QuatFromAxisAngle(Vec3::UnitX(), kPi)), kPi, kAngleTol);
  // +170 deg and -170 deg about z are 20 deg apart (the short way round), not 340 deg.
  const Quat a = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(170.0));
  const Quat b = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(-170.0));
  EXPECT_NEAR(rfu::AngleBetween(a, b), rfu::DegToRad(20.0), kAngleTol);
  // Rx(90) vs Rz(90): q1* q2 = Rx(-90) Rz(90) has scalar part cos45*cos45 - (sin45 x).(sin45 z) =
  // 1/2, i.e. cos(angle/2) = 1/2, angle = 120 deg (the classic 90-90 composition).
  const Quat rx90 = rfu::QuatFromAxisAngle(Vec3::UnitX(), kPi / 2.0);
  EXPECT_NEAR(rfu::AngleBetween(rx90, rz90), rfu::DegToRad(120.0), kAngleTol);
  // Small angle, where acos(|w|) would lose half its digits: 1e-8 rad about y.
  const Quat tiny = rfu::QuatFromAxisAngle(Vec3::UnitY(), 1e-8);
  EXPECT_NEAR(rfu::AngleBetween(I, tiny), 1e-8, 1e-8 * 1e-6);
}

TEST(QuatCanonical, FlipsToNonNegativeScalarAndKeepsRotation) {
  const Quat q = rfu::QuatFromWxyz(-0.5, 0.5, -0.1, 0.7);
  const Quat c = rfu::Canonical(q);
  EXPECT_GE(c.w(), 0.0);
  EXPECT_NEAR(c.w(), 0.5, kExactTol);
  EXPECT_NEAR(c.x(), -0.5, kExactTol);
  EXPECT_NEAR(c.y(), 0.1, kExactTol);
  EXPECT_NEAR(c.z(), -0.7, kExactTol);
  EXPECT_TRUE(SameRotation(c, q, kAngleTol));
  // Already canonical: unchanged.
  const Quat p = rfu::QuatFromWxyz(0.5, 0.5, -0.1, 0.7);
  const Quat cp = rfu::Canonical(p);
  EXPECT_EQ(cp.coeffs(), p.coeffs());
}

// ---------------------------------------------------------------------------------------------------------
// Rotation vector (exp / log)
// ---------------------------------------------------------------------------------------------------------

TEST(QuatRotationVector, TextbookValues) {
  // (0, 0, pi/2) is +90 deg about z: [cos45, 0, 0, sin45].
  const Quat q = rfu::QuatFromRotationVector(Vec3(0.0, 0.0, kPi / 2.0));
  EXPECT_NEAR(q.w(), kC45, kExactTol);
  EXPECT_NEAR(q.x(), 0.0, kExactTol);
  EXPECT_NEAR(q.y(), 0.0, kExactTol);
  EXPECT_NEAR(q.z(), kS45, kExactTol);
  EXPECT_TRUE(VecNear(q * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
  // The logarithm of -q is the same rotation vector (angle in [0, pi]).
  const Quat rz30 = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(30.0));
  const Quat neg(-rz30.w(), -rz30.x(), -rz30.y(), -rz30.z());
  EXPECT_TRUE(VecNear(rfu::RotationVector(neg), Vec3(0.0, 0.0, rfu::DegToRad(30.0)), kAngleTol));
  // Close to pi: 179 deg about -x.
  const Quat r179 = rfu::QuatFromAxisAngle(-Vec3::UnitX(), rfu::DegToRad(179.0));
  EXPECT_TRUE(VecNear(rfu::RotationVector(r179), Vec3(-rfu::DegToRad(179.0), 0.0, 0.0), kAngleTol));
  // Identity: zero vector.
  EXPECT_TRUE(VecNear(rfu::RotationVector(Quat::Identity()), Vec3::Zero(), 0.0));
  EXPECT_TRUE(SameRotation(rfu::QuatFromRotationVector(Vec3::Zero()), Quat::Identity(), 0.0));
}

TEST(QuatRotationVector, RoundTripRandom) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> ang(0.0, kPi * 0.999);
  for (int i = 0; i < 200; ++i) {
    const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
    const Vec3 rv = axis * ang(rng);
    const Quat q = rfu::QuatFromRotationVector(rv);
    EXPECT_NEAR(q.norm(), 1.0, kExactTol);
    // The exponential agrees with the axis-angle definition.
    EXPECT_TRUE(SameRotation(q, Quat(Eigen::AngleAxisd(rv.norm(), axis)), kAngleTol));
    EXPECT_TRUE(VecNear(rfu::RotationVector(q), rv, kAngleTol));
  }
}

TEST(QuatRotationVector, RoundTripTinyAngles) {
  // Around and below the series switch-over of the implementation (1e-6), and far below it. The
  // relative error of a correct exp/log is a few ulps; 1e-9 relative catches a dropped factor 1/2
  // or a wrong series.
  constexpr double kRelTol = 1e-9;
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  for (const double angle : {1e-3, 1e-5, 2e-6, 1e-6, 5e-7, 1e-9, 1e-12, 1e-15}) {
    const Vec3 rv = axis * angle;
    const Quat q = rfu::QuatFromRotationVector(rv);
    ASSERT_TRUE(AllFinite(q)) << angle;
    // exp(rv) = [cos(angle/2), sin(angle/2) axis]: the vector part is rv/2 to first order.
    const Vec3 expected_vec = axis * std::sin(0.5 * angle);
    EXPECT_TRUE(VecNear(q.vec(), expected_vec, kRelTol * 0.5 * angle)) << angle;
    EXPECT_NEAR(q.w(), std::cos(0.5 * angle), kExactTol) << angle;
    EXPECT_TRUE(VecNear(rfu::RotationVector(q), rv, kRelTol * angle)) << angle;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Shortest arc
// ---------------------------------------------------------------------------------------------------------

TEST(QuatShortestArc, TextbookXToY) {
  rfu::ArcStatus st = rfu::ArcStatus::kZeroVector;
  const Quat q = rfu::ShortestArc(Vec3(1.0, 0.0, 0.0), Vec3(0.0, 2.0, 0.0), &st);
  EXPECT_EQ(st, rfu::ArcStatus::kOk);
  // The shortest arc from x to y is +90 deg about z.
  EXPECT_TRUE(SameRotation(q, rfu::QuatFromWxyz(kC45, 0.0, 0.0, kS45), kAngleTol));
}

TEST(QuatShortestArc, GeneralVectors) {
  std::mt19937_64 rng(14);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vec3 from(n(rng), n(rng), n(rng));
    const Vec3 to = 3.0 * Vec3(n(rng), n(rng), n(rng));
    rfu::ArcStatus st = rfu::ArcStatus::kZeroVector;
    const Quat q = rfu::ShortestArc(from, to, &st);
    EXPECT_EQ(st, rfu::ArcStatus::kOk);
    const Vec3 f = from.normalized();
    const Vec3 t = to.normalized();
    EXPECT_TRUE(VecNear(q * f, t, kAngleTol));
    // Shortest: the rotation angle is the angle between the vectors and the axis is along f x t.
    EXPECT_NEAR(rfu::RotationAngle(q), std::acos(std::clamp(f.dot(t), -1.0, 1.0)), 1e-7);
    EXPECT_TRUE(VecNear(rfu::RotationVector(q).normalized(), f.cross(t).normalized(), 1e-7));
  }
}

TEST(QuatShortestArc, ParallelGivesIdentity) {
  rfu::ArcStatus st = rfu::ArcStatus::kZeroVector;
  const Quat q = rfu::ShortestArc(Vec3(1.0, 2.0, 3.0), Vec3(2.0, 4.0, 6.0), &st);
  EXPECT_EQ(st, rfu::ArcStatus::kOk);
  EXPECT_TRUE(AllFinite(q));
  EXPECT_TRUE(SameRotation(q, Quat::Identity(), kAngleTol));
}

TEST(QuatShortestArc, AntiparallelRotatesByPiAboutAnOrthogonalAxis) {
  for (const Vec3& from : {Vec3(1.0, 2.0, 3.0), Vec3(1.0, 0.0, 0.0), Vec3(0.0, -1.0, 0.0),
                           Vec3(0.0, 0.0, 5.0), Vec3(-1e-3, 7.0, 1e-3)}) {
    rfu::ArcStatus st = rfu::ArcStatus::kOk;
    const Quat q = rfu::ShortestArc(from, -2.0 * from, &st);
    EXPECT_EQ(st, rfu::ArcStatus::kAntiparallel) << from.transpose();
    ASSERT_TRUE(AllFinite(q)) << from.transpose();
    EXPECT_TRUE(VecNear(q * from, -from, kExactTol * 10.0 * from.norm())) << from.transpose();
    EXPECT_NEAR(rfu::RotationAngle(q), kPi, kAngleTol);
  }
}

TEST(QuatShortestArc, ZeroVectorGivesIdentityAndNeverNaN) {
  rfu::ArcStatus st = rfu::ArcStatus::kOk;
  Quat q = rfu::ShortestArc(Vec3::Zero(), Vec3(1.0, 0.0, 0.0), &st);
  EXPECT_EQ(st, rfu::ArcStatus::kZeroVector);
  EXPECT_TRUE(AllFinite(q));
  EXPECT_TRUE(SameRotation(q, Quat::Identity(), 0.0));
  st = rfu::ArcStatus::kOk;
  q = rfu::ShortestArc(Vec3(0.0, 1.0, 0.0), Vec3::Zero(), &st);
  EXPECT_EQ(st, rfu::ArcStatus::kZeroVector);
  EXPECT_TRUE(AllFinite(q));
  EXPECT_TRUE(SameRotation(q, Quat::Identity(), 0.0));
  st = rfu::ArcStatus::kOk;
  q = rfu::ShortestArc(Vec3::Zero(), Vec3::Zero(), &st);
  EXPECT_EQ(st, rfu::ArcStatus::kZeroVector);
  EXPECT_TRUE(AllFinite(q));
  // Without a status pointer it must not crash either.
  EXPECT_TRUE(AllFinite(rfu::ShortestArc(Vec3::Zero(), Vec3::Zero())));
}

TEST(QuatShortestArc, NearlyAntiparallelStaysFinite) {
  const Vec3 from(0.0, 0.0, 1.0);
  for (const double eps : {1e-6, 1e-9, 1e-12, 1e-15}) {
    const Vec3 to(eps, 0.0, -1.0);
    const Quat q = rfu::ShortestArc(from, to);
    ASSERT_TRUE(AllFinite(q)) << eps;
    // Within the angle between `to` and -from of the exact target.
    EXPECT_TRUE(VecNear(q * from, to.normalized(), 2.0 * eps + kAngleTol)) << eps;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Strapdown integration
// ---------------------------------------------------------------------------------------------------------

TEST(QuatIntegrateBodyRate, ConstantRateManyStepsEqualsClosedForm) {
  // A constant body rate w about a fixed body axis: q(T) = q0 * exp(w T) exactly (the axis is fixed
  // in the body and hence in the world too). 2000 steps accumulate ~2000 roundings of ~1e-16.
  constexpr double kIntegrationTol = 1e-10;
  std::mt19937_64 rng(15);
  const Quat q0 = rfutest::RandomQuat(rng);
  const Vec3 axis = Vec3(1.0, 2.0, -1.0).normalized();
  const double rate = 0.7;  // rad/s
  const double dt = 0.005;
  const int n = 2000;  // 10 s: 7 rad, more than one full turn
  Quat q = q0;
  for (int i = 0; i < n; ++i) q = rfu::IntegrateBodyRate(q, rate * axis, dt);
  const Quat expected = q0 * Quat(Eigen::AngleAxisd(rate * dt * n, axis));
  EXPECT_TRUE(SameRotation(q, expected, kIntegrationTol));
  EXPECT_NEAR(q.norm(), 1.0, kExactTol);
}

TEST(QuatIntegrateBodyRate, RateIsInBodyFrame) {
  // Yaw 90 deg first: the body's x axis now points along world y. A body-x rate then rotates about
  // world y: 90 deg about world y takes the body's z axis (still world up) to world +x.
  const Quat q_WS0 = rfu::QuatFromAxisAngle(Vec3::UnitZ(), kPi / 2.0);
  ASSERT_TRUE(VecNear(q_WS0 * Vec3::UnitX(), Vec3::UnitY(), kExactTol));
  const int n = 1000;
  const double dt = 0.001;
  const double rate = (kPi / 2.0) / (n * dt);  // 90 deg in total
  Quat q = q_WS0;
  for (int i = 0; i < n; ++i) q = rfu::IntegrateBodyRate(q, Vec3(rate, 0.0, 0.0), dt);
  // Body z axis in world is +x_W; body x axis stays world +y.
  EXPECT_TRUE(VecNear(q * Vec3::UnitZ(), Vec3::UnitX(), 1e-10));
  EXPECT_TRUE(VecNear(q * Vec3::UnitX(), Vec3::UnitY(), 1e-10));
  EXPECT_TRUE(SameRotation(q, rfu::QuatFromAxisAngle(Vec3::UnitY(), kPi / 2.0) * q_WS0, 1e-10));
  // Read as a world-frame rate (wrong) it would have turned about world x: far from the result.
  EXPECT_GT(rfu::AngleBetween(q, rfu::QuatFromAxisAngle(Vec3::UnitX(), kPi / 2.0) * q_WS0), 1.0);
}

TEST(QuatIntegrateBodyRate, ZeroRateOrZeroStepKeepsOrientation) {
  std::mt19937_64 rng(16);
  const Quat q0 = rfutest::RandomQuat(rng);
  EXPECT_TRUE(SameRotation(rfu::IntegrateBodyRate(q0, Vec3::Zero(), 0.01), q0, kExactTol));
  EXPECT_TRUE(SameRotation(rfu::IntegrateBodyRate(q0, Vec3(1.0, 2.0, 3.0), 0.0), q0, kExactTol));
}

// ---------------------------------------------------------------------------------------------------------
// QuatFromMatrix
// ---------------------------------------------------------------------------------------------------------

TEST(QuatFromMatrix, ColumnsAreTheRotatedAxes) {
  // R_AB columns are B's axes in A. x_B = y_A, y_B = -x_A, z_B = z_A: +90 deg about z.
  rfu::Mat3 R;
  R << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,    //
      0.0, 0.0, 1.0;
  EXPECT_TRUE(
      SameRotation(rfu::QuatFromMatrix(R), rfu::QuatFromWxyz(kC45, 0.0, 0.0, kS45), kAngleTol));
}

// ---------------------------------------------------------------------------------------------------------
// WrapPi
// ---------------------------------------------------------------------------------------------------------

TEST(WrapPi, EdgeCases) {
  EXPECT_EQ(rfu::WrapPi(0.0), 0.0);
  EXPECT_EQ(rfu::WrapPi(kPi), kPi);   // the range is (-pi, pi]: +pi stays
  EXPECT_EQ(rfu::WrapPi(-kPi), kPi);  // and -pi maps to +pi
  EXPECT_NEAR(rfu::WrapPi(1.0), 1.0, 0.0);
  EXPECT_NEAR(rfu::WrapPi(-1.0), -1.0, 0.0);
  EXPECT_NEAR(rfu::WrapPi(1.5 * kPi), -0.5 * kPi, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(-1.5 * kPi), 0.5 * kPi, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(2.0 * kPi), 0.0, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(-2.0 * kPi), 0.0, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(kPi + 1e-6), -kPi + 1e-6, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(-kPi - 1e-6), kPi - 1e-6, kExactTol);
  EXPECT_NEAR(rfu::WrapPi(rfu::DegToRad(370.0)), rfu::DegToRad(10.0), kExactTol);
  EXPECT_NEAR(rfu::WrapPi(rfu::DegToRad(-190.0)), rfu::DegToRad(170.0), kExactTol);
}

TEST(WrapPi, AlwaysInHalfOpenRangeAndCongruent) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0);
  // Congruence is checked through sin/cos, which are periodic; 1e-9 covers the rounding of |x| <=
  // 1000.
  constexpr double kPeriodicTol = 1e-9;
  for (int i = 0; i < 1000; ++i) {
    const double x = u(rng);
    const double w = rfu::WrapPi(x);
    EXPECT_GT(w, -kPi) << x;
    EXPECT_LE(w, kPi) << x;
    EXPECT_NEAR(std::sin(w), std::sin(x), kPeriodicTol) << x;
    EXPECT_NEAR(std::cos(w), std::cos(x), kPeriodicTol) << x;
  }
  for (int k = -5; k <= 5; ++k) {
    const double w = rfu::WrapPi((2 * k + 1) * kPi);  // odd multiples of pi
    EXPECT_GT(w, -kPi) << k;
    EXPECT_LE(w, kPi) << k;
    EXPECT_NEAR(std::abs(w), kPi, 1e-12) << k;
  }
}

}  // namespace
