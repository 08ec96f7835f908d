// Tests of rfu/euler.h: intrinsic Cardan sequences and ISB joint angles of the right leg.
//
// Segment frames (docs/conventions.md, right side): X anterior, Y superior (proximal), Z right
// (lateral). Joint angle = q_BpBd decomposed Z, X', Y''. Clinical signs: hip flexion +, knee
// flexion +, ankle dorsiflexion +, adduction +, internal rotation +. The knee's flexion is the
// negated Z angle.

#include "rfu/euler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rfu/quat.h"
#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::Cardan;
using rfu::Joint;
using rfu::JointAngles;
using rfu::kPi;
using rfu::Mat3;
using rfu::Quat;
using rfu::Vec3;
using rfutest::SameRotation;
using rfutest::VecNear;

// Angles recovered by atan2/asin from a rotation matrix built in double precision. asin loses
// precision only near +-90 deg (excluded here: middle angles within +-85 deg); 1e-9 rad is far
// below any error a wrong axis, order or sign would produce (those are O(angle)).
constexpr double kAngleTol = 1e-9;
// Matrix entries built from a handful of sin/cos products: a few ulps each.
constexpr double kMatrixTol = 1e-12;
// Rotation comparisons (SameRotation uses the atan2 form, accurate for small differences).
constexpr double kRotTol = 1e-9;

double Deg(double d) { return rfu::DegToRad(d); }

// Difference of two angles modulo 2 pi, in (-pi, pi].
double AngleDiff(double a, double b) { return rfu::WrapPi(a - b); }

// Textbook elementary rotation matrices (active, right-handed).
Mat3 Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1.0, 0.0, 0.0,  //
      0.0, c, -s,      //
      0.0, s, c;
  return R;
}
Mat3 Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0.0, s,     //
      0.0, 1.0, 0.0,  //
      -s, 0.0, c;
  return R;
}
Mat3 Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return R;
}

::testing::AssertionResult MatNear(const Mat3& a, const Mat3& b, double tol) {
  const double d = (a - b).cwiseAbs().maxCoeff();
  if (d <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |diff| = " << d << " > " << tol << "\n"
                                       << a << "\nvs\n"
                                       << b;
}

// The rotation that takes `from` onto `to` about their common normal: builds a posture from a
// geometric description ("the distal end moves from -Y toward +X"), independently of the Cardan
// code.
Quat Posture(const Vec3& from, const Vec3& to) {
  const Vec3 f = from.normalized(), t = to.normalized();
  const Vec3 axis = f.cross(t);
  return Quat(Eigen::AngleAxisd(std::atan2(axis.norm(), f.dot(t)), axis.normalized()));
}

// ---------------------------------------------------------------------------------------------------------
// Textbook matrices
// ---------------------------------------------------------------------------------------------------------

TEST(CardanXYZ, QuatEqualsProductOfExplicitMatrices) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const double a = u(rng), b = u(rng), c = u(rng);
    const Mat3 expected = Rx(a) * Ry(b) * Rz(c);
    EXPECT_TRUE(MatNear(rfu::QuatFromCardanXYZ(a, b, c).toRotationMatrix(), expected, kMatrixTol));
  }
  // A hand-checkable case: Ry(90) takes x to -z and Rx(90) takes -z to +y; Ry(90) takes z to x,
  // which Rx(90) keeps.
  const Quat q = rfu::QuatFromCardanXYZ(Deg(90), Deg(90), 0.0);
  EXPECT_TRUE(VecNear(q * Vec3::UnitX(), Vec3::UnitY(), kMatrixTol));
  EXPECT_TRUE(VecNear(q * Vec3::UnitZ(), Vec3::UnitX(), kMatrixTol));
}

TEST(CardanZXY, QuatEqualsProductOfExplicitMatrices) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const double a = u(rng), b = u(rng), c = u(rng);
    const Mat3 expected = Rz(a) * Rx(b) * Ry(c);
    EXPECT_TRUE(MatNear(rfu::QuatFromCardanZXY(a, b, c).toRotationMatrix(), expected, kMatrixTol));
  }
}

// ---------------------------------------------------------------------------------------------------------
// Round trips
// ---------------------------------------------------------------------------------------------------------

void ExpectAnglesNear(const Cardan& got, double a1, double a2, double a3, double tol) {
  EXPECT_NEAR(AngleDiff(got.a1_rad, a1), 0.0, tol) << "a1 " << got.a1_rad << " vs " << a1;
  EXPECT_NEAR(got.a2_rad, a2, tol);
  EXPECT_NEAR(AngleDiff(got.a3_rad, a3), 0.0, tol) << "a3 " << got.a3_rad << " vs " << a3;
}

TEST(CardanZXY, RoundTripRandomAngles) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-Deg(85), Deg(85));
  for (int i = 0; i < 500; ++i) {
    const double a = outer(rng), b = middle(rng), c = outer(rng);
    const Cardan got = rfu::CardanZXY(rfu::QuatFromCardanZXY(a, b, c));
    EXPECT_FALSE(got.gimbal_lock);
    ExpectAnglesNear(got, a, b, c, kAngleTol);
    // Decomposing the textbook matrix product gives the same angles.
    const Cardan from_matrix = rfu::CardanZXY(rfu::QuatFromMatrix(Rz(a) * Rx(b) * Ry(c)));
    ExpectAnglesNear(from_matrix, a, b, c, kAngleTol);
  }
}

TEST(CardanXYZ, RoundTripRandomAngles) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> outer(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-Deg(85), Deg(85));
  for (int i = 0; i < 500; ++i) {
    const double a = outer(rng), b = middle(rng), c = outer(rng);
    const Cardan got = rfu::CardanXYZ(rfu::QuatFromCardanXYZ(a, b, c));
    EXPECT_FALSE(got.gimbal_lock);
    ExpectAnglesNear(got, a, b, c, kAngleTol);
    const Cardan from_matrix = rfu::CardanXYZ(rfu::QuatFromMatrix(Rx(a) * Ry(b) * Rz(c)));
    ExpectAnglesNear(from_matrix, a, b, c, kAngleTol);
  }
}

TEST(CardanZXY, RandomRotationRecomposes) {
  // Any rotation (including w < 0 quaternions) decomposes into angles that rebuild it, with the
  // middle angle in [-pi/2, pi/2].
  std::mt19937_64 rng(25);
  for (int i = 0; i < 500; ++i) {
    const Quat q = rfutest::RandomQuat(rng);
    const Cardan z = rfu::CardanZXY(q);
    EXPECT_LE(std::abs(z.a2_rad), kPi / 2.0);
    EXPECT_TRUE(SameRotation(rfu::QuatFromCardanZXY(z.a1_rad, z.a2_rad, z.a3_rad), q, kRotTol));
    const Cardan x = rfu::CardanXYZ(q);
    EXPECT_LE(std::abs(x.a2_rad), kPi / 2.0);
    EXPECT_TRUE(SameRotation(rfu::QuatFromCardanXYZ(x.a1_rad, x.a2_rad, x.a3_rad), q, kRotTol));
  }
}

// ---------------------------------------------------------------------------------------------------------
// Gimbal lock
// ---------------------------------------------------------------------------------------------------------

TEST(CardanZXY, GimbalLockReproducesRotation) {
  // At b = +90: Rx(90) Ry(c) = Rz(c) Rx(90) (Rx(90) takes y to z), so R = Rz(a + c) Rx(90): the
  // decomposition puts a + c into the first angle. At b = -90 (y -> -z) it is a - c.
  for (const double sign : {1.0, -1.0}) {
    for (const auto& [a, c] : {std::pair{Deg(30), Deg(20)}, std::pair{Deg(-100), Deg(50)},
                               std::pair{Deg(10), Deg(-160)}}) {
      const Quat q = rfu::QuatFromCardanZXY(a, sign * kPi / 2.0, c);
      const Cardan got = rfu::CardanZXY(q);
      EXPECT_TRUE(got.gimbal_lock) << sign;
      EXPECT_NEAR(got.a2_rad, sign * kPi / 2.0, 1e-6);  // asin near 1 has precision ~sqrt(eps)
      EXPECT_EQ(got.a3_rad, 0.0);
      EXPECT_NEAR(AngleDiff(got.a1_rad, a + sign * c), 0.0, kAngleTol);
      EXPECT_TRUE(
          SameRotation(rfu::QuatFromCardanZXY(got.a1_rad, got.a2_rad, got.a3_rad), q, 1e-6));
    }
  }
}

TEST(CardanXYZ, GimbalLockReproducesRotation) {
  // At b = +90: Ry(90) Rz(c) = Rx(c) Ry(90) (Ry(90) takes z to x), so R = Rx(a + c) Ry(90); at -90,
  // a - c.
  for (const double sign : {1.0, -1.0}) {
    for (const auto& [a, c] : {std::pair{Deg(30), Deg(20)}, std::pair{Deg(-100), Deg(50)},
                               std::pair{Deg(10), Deg(-160)}}) {
      const Quat q = rfu::QuatFromCardanXYZ(a, sign * kPi / 2.0, c);
      const Cardan got = rfu::CardanXYZ(q);
      EXPECT_TRUE(got.gimbal_lock) << sign;
      EXPECT_NEAR(got.a2_rad, sign * kPi / 2.0, 1e-6);
      EXPECT_EQ(got.a3_rad, 0.0);
      EXPECT_NEAR(AngleDiff(got.a1_rad, a + sign * c), 0.0, kAngleTol);
      EXPECT_TRUE(
          SameRotation(rfu::QuatFromCardanXYZ(got.a1_rad, got.a2_rad, got.a3_rad), q, 1e-6));
    }
  }
}

TEST(CardanZXY, NearButNotAtGimbalLockIsNotFlagged) {
  const Cardan got = rfu::CardanZXY(rfu::QuatFromCardanZXY(Deg(10), Deg(89.9), Deg(20)));
  EXPECT_FALSE(got.gimbal_lock);
  ExpectAnglesNear(got, Deg(10), Deg(89.9), Deg(20), 1e-7);  // asin at 89.9 deg: ~eps / cos(b)
}

// ---------------------------------------------------------------------------------------------------------
// Joint angles: clinical signs from textbook postures
// ---------------------------------------------------------------------------------------------------------

const Vec3 kDistalLong = -Vec3::UnitY();  // a thigh/shank's distal end, in its own frame
const Vec3 kAnterior = Vec3::UnitX();
const Vec3 kSuperior = Vec3::UnitY();
const Vec3 kLateral = Vec3::UnitZ();  // right leg: +Z is lateral, -Z medial

void ExpectJoint(const JointAngles& got, double flex, double add, double rot) {
  EXPECT_NEAR(got.flexion_rad, flex, kAngleTol);
  EXPECT_NEAR(got.adduction_rad, add, kAngleTol);
  EXPECT_NEAR(got.rotation_rad, rot, kAngleTol);
  EXPECT_FALSE(got.gimbal_lock);
}

TEST(JointAngles, NeutralPostureIsZero) {
  for (const Joint j : {Joint::kHip, Joint::kKnee, Joint::kAnkle}) {
    ExpectJoint(rfu::JointAnglesFromQuat(j, Quat::Identity()), 0.0, 0.0, 0.0);
  }
}

TEST(JointAngles, HipFlexionMovesThighDistalEndAnteriorly) {
  const double th = Deg(40);
  // Distal end swings from straight down (-Y) forward (+X) by 40 deg.
  const Quat q = Posture(kDistalLong, -std::cos(th) * kSuperior + std::sin(th) * kAnterior);
  ASSERT_GT((q * kDistalLong).dot(kAnterior), 0.5);  // the posture is what it says
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, q), th, 0.0, 0.0);
}

TEST(JointAngles, HipExtensionIsNegativeFlexion) {
  const double th = Deg(15);
  const Quat q = Posture(kDistalLong, -std::cos(th) * kSuperior - std::sin(th) * kAnterior);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, q), -th, 0.0, 0.0);
}

TEST(JointAngles, KneeFlexionMovesShankDistalEndPosteriorly) {
  const double th = Deg(60);
  // Distal end of the shank swings backward (-X) by 60 deg.
  const Quat q = Posture(kDistalLong, -std::cos(th) * kSuperior - std::sin(th) * kAnterior);
  ASSERT_LT((q * kDistalLong).dot(kAnterior), -0.5);
  // The Z angle itself is negative; the reported knee flexion is positive.
  EXPECT_NEAR(rfu::CardanZXY(q).a1_rad, -th, kAngleTol);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kKnee, q), th, 0.0, 0.0);
}

TEST(JointAngles, AnkleDorsiflexionRaisesToes) {
  const double th = Deg(20);
  // The toes (+X of the foot) rise toward +Y.
  const Quat q = Posture(kAnterior, std::cos(th) * kAnterior + std::sin(th) * kSuperior);
  ASSERT_GT((q * kAnterior).dot(kSuperior), 0.3);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kAnkle, q), th, 0.0, 0.0);
  // Plantarflexion (toes down) is negative.
  const Quat p = Posture(kAnterior, std::cos(th) * kAnterior - std::sin(th) * kSuperior);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kAnkle, p), -th, 0.0, 0.0);
}

TEST(JointAngles, HipAdductionMovesDistalEndMedially) {
  const double th = Deg(10);
  // Right leg: medial is -Z. The distal end moves from -Y toward -Z.
  const Quat q = Posture(kDistalLong, -std::cos(th) * kSuperior - std::sin(th) * kLateral);
  ASSERT_LT((q * kDistalLong).dot(kLateral), -0.1);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, q), 0.0, th, 0.0);
  // Abduction (distal end laterally, +Z) is negative.
  const Quat ab = Posture(kDistalLong, -std::cos(th) * kSuperior + std::sin(th) * kLateral);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, ab), 0.0, -th, 0.0);
  // The knee reports adduction with the same sign (only its flexion is negated).
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kKnee, q), 0.0, th, 0.0);
}

TEST(JointAngles, InternalRotationTurnsAnteriorMedially) {
  const double th = Deg(25);
  // The anterior direction (+X) turns toward medial (-Z) about the long axis.
  const Quat q = Posture(kAnterior, std::cos(th) * kAnterior - std::sin(th) * kLateral);
  ASSERT_LT((q * kAnterior).dot(kLateral), -0.3);
  ASSERT_TRUE(VecNear(q * kSuperior, kSuperior, kMatrixTol));  // the long axis stays put
  for (const Joint j : {Joint::kHip, Joint::kKnee, Joint::kAnkle}) {
    ExpectJoint(rfu::JointAnglesFromQuat(j, q), 0.0, 0.0, th);
  }
  // External rotation (anterior turns laterally) is negative.
  const Quat e = Posture(kAnterior, std::cos(th) * kAnterior + std::sin(th) * kLateral);
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, e), 0.0, 0.0, -th);
}

TEST(JointAngles, SittingHipFromWorldOrientations) {
  // The pelvis stands facing North: X_p (anterior) = +y_W, Y_p (superior) = +z_W, Z_p (right) =
  // +x_W.
  Mat3 R_WBp;
  R_WBp.col(0) = Vec3(0, 1, 0);
  R_WBp.col(1) = Vec3(0, 0, 1);
  R_WBp.col(2) = Vec3(1, 0, 0);
  // Sitting: the thigh points forward. Its distal end (-Y_d) is North, so Y_d = -y_W; its anterior
  // face looks up, X_d = +z_W; Z_d = X_d x Y_d = +x_W (still to the right).
  Mat3 R_WBd;
  R_WBd.col(0) = Vec3(0, 0, 1);
  R_WBd.col(1) = Vec3(0, -1, 0);
  R_WBd.col(2) = Vec3(1, 0, 0);
  ASSERT_NEAR(R_WBp.determinant(), 1.0, kMatrixTol);
  ASSERT_NEAR(R_WBd.determinant(), 1.0, kMatrixTol);
  const Quat q_WBp = rfu::QuatFromMatrix(R_WBp);
  const Quat q_WBd = rfu::QuatFromMatrix(R_WBd);
  const Quat q_BpBd = q_WBp.conjugate() * q_WBd;
  ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, q_BpBd), Deg(90), 0.0, 0.0);
}

TEST(JointAngles, CombinedPostureLongAxisIndependentOfRotation) {
  // Z, X', Y'': the distal long axis depends only on flexion a and adduction b:
  // Rz(a) Rx(b) Ry(c) (-Y) = Rz(a) Rx(b) (-Y) = (sin a cos b, -cos a cos b, -sin b).
  // So the distal end is anterior by sin a cos b and medial (-Z) by sin b, whatever the rotation c.
  const double a = Deg(35), b = Deg(12);
  const Vec3 expected_distal(std::sin(a) * std::cos(b), -std::cos(a) * std::cos(b), -std::sin(b));
  for (const double c : {Deg(-30), 0.0, Deg(45)}) {
    JointAngles in;
    in.flexion_rad = a;
    in.adduction_rad = b;
    in.rotation_rad = c;
    const Quat q = rfu::QuatFromJointAngles(Joint::kHip, in);
    EXPECT_TRUE(VecNear(q * kDistalLong, expected_distal, kMatrixTol)) << c;
    ExpectJoint(rfu::JointAnglesFromQuat(Joint::kHip, q), a, b, c);
  }
  // Knee: flexion +a moves the distal end posteriorly: (-sin a cos b, -cos a cos b, -sin b).
  JointAngles kn;
  kn.flexion_rad = a;
  kn.adduction_rad = b;
  kn.rotation_rad = Deg(5);
  const Quat qk = rfu::QuatFromJointAngles(Joint::kKnee, kn);
  EXPECT_TRUE(VecNear(qk * kDistalLong,
                      Vec3(-std::sin(a) * std::cos(b), -std::cos(a) * std::cos(b), -std::sin(b)),
                      kMatrixTol));
}

TEST(JointAngles, QuatFromJointAnglesIsInverse) {
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> outer(-kPi * 0.99, kPi * 0.99);
  std::uniform_real_distribution<double> middle(-Deg(85), Deg(85));
  for (const Joint j : {Joint::kHip, Joint::kKnee, Joint::kAnkle}) {
    for (int i = 0; i < 200; ++i) {
      JointAngles in;
      in.flexion_rad = outer(rng);
      in.adduction_rad = middle(rng);
      in.rotation_rad = outer(rng);
      const Quat q = rfu::QuatFromJointAngles(j, in);
      const JointAngles out = rfu::JointAnglesFromQuat(j, q);
      EXPECT_NEAR(AngleDiff(out.flexion_rad, in.flexion_rad), 0.0, kAngleTol);
      EXPECT_NEAR(out.adduction_rad, in.adduction_rad, kAngleTol);
      EXPECT_NEAR(AngleDiff(out.rotation_rad, in.rotation_rad), 0.0, kAngleTol);
      // And the other way round: angles of any rotation rebuild it.
      const Quat r = rfutest::RandomQuat(rng);
      EXPECT_TRUE(
          SameRotation(rfu::QuatFromJointAngles(j, rfu::JointAnglesFromQuat(j, r)), r, kRotTol));
    }
  }
  // The knee's Z angle is the negated flexion: +30 deg knee flexion is Rz(-30 deg).
  JointAngles k;
  k.flexion_rad = Deg(30);
  EXPECT_TRUE(SameRotation(rfu::QuatFromJointAngles(Joint::kKnee, k),
                           rfu::QuatFromAxisAngle(Vec3::UnitZ(), -Deg(30)), kRotTol));
  EXPECT_TRUE(SameRotation(rfu::QuatFromJointAngles(Joint::kHip, k),
                           rfu::QuatFromAxisAngle(Vec3::UnitZ(), Deg(30)), kRotTol));
}

TEST(JointAngles, GimbalLockFlagPassesThrough) {
  JointAngles in;
  in.flexion_rad = Deg(20);
  in.adduction_rad = kPi / 2.0;
  const Quat q = rfu::QuatFromJointAngles(Joint::kHip, in);
  const JointAngles out = rfu::JointAnglesFromQuat(Joint::kHip, q);
  EXPECT_TRUE(out.gimbal_lock);
  EXPECT_TRUE(SameRotation(rfu::QuatFromJointAngles(Joint::kHip, out), q, 1e-6));
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Every Tait-Bryan sequence (rig joints name theirs)
// ---------------------------------------------------------------------------------------------------------

Mat3 Elementary(int axis, double a) { return axis == 0 ? Rx(a) : axis == 1 ? Ry(a) : Rz(a); }

TEST(CardanSequence, ParsesTheSixNamesAndRefusesOthers) {
  for (const char* name : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    rfu::CardanSequence s;
    ASSERT_TRUE(rfu::ParseCardanSequence(name, &s)) << name;
    EXPECT_EQ(s.Name(), name);
  }
  for (const char* bad : {"ZXZ", "XYX", "zxy", "ZX", "ZXYZ", "ABC", ""}) {
    rfu::CardanSequence s;
    EXPECT_FALSE(rfu::ParseCardanSequence(bad, &s)) << bad;
  }
}

TEST(CardanSequence, EveryOrderMatchesTextbookMatricesAndRoundTrips) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-kPi, kPi), mid(-Deg(85), Deg(85));
  for (const char* name : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    rfu::CardanSequence s;
    ASSERT_TRUE(rfu::ParseCardanSequence(name, &s));
    for (int i = 0; i < 200; ++i) {
      const double a = u(rng), b = mid(rng), c = u(rng);
      const Mat3 expected =
          Elementary(s.axes[0], a) * Elementary(s.axes[1], b) * Elementary(s.axes[2], c);
      const Quat q = rfu::QuatFromCardan(s, a, b, c);
      ASSERT_TRUE(MatNear(q.toRotationMatrix(), expected, kMatrixTol)) << name;
      const Cardan got = rfu::CardanDecompose(s, q);
      ExpectAnglesNear(got, a, b, c, kAngleTol);
      EXPECT_FALSE(got.gimbal_lock);
      // -q is the same rotation.
      ExpectAnglesNear(rfu::CardanDecompose(s, Quat(-q.coeffs())), a, b, c, kAngleTol);
    }
  }
}

TEST(CardanSequence, AgreesWithTheDedicatedZxyAndXyz) {
  std::mt19937_64 rng(24);
  rfu::CardanSequence zxy, xyz;
  ASSERT_TRUE(rfu::ParseCardanSequence("ZXY", &zxy));
  ASSERT_TRUE(rfu::ParseCardanSequence("XYZ", &xyz));
  for (int i = 0; i < 100; ++i) {
    const Quat q = Quat::UnitRandom();
    const Cardan a = rfu::CardanDecompose(zxy, q), b = rfu::CardanZXY(q);
    EXPECT_EQ(a.a1_rad, b.a1_rad);
    EXPECT_EQ(a.a2_rad, b.a2_rad);
    EXPECT_EQ(a.a3_rad, b.a3_rad);
    const Cardan c = rfu::CardanDecompose(xyz, q), d = rfu::CardanXYZ(q);
    EXPECT_EQ(c.a1_rad, d.a1_rad);
    EXPECT_EQ(c.a3_rad, d.a3_rad);
  }
}

TEST(CardanSequence, GimbalLockOfEveryOrderRebuildsTheRotation) {
  for (const char* name : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    rfu::CardanSequence s;
    ASSERT_TRUE(rfu::ParseCardanSequence(name, &s));
    for (const double b : {Deg(90), -Deg(90)}) {
      const Quat q = rfu::QuatFromCardan(s, Deg(30), b, Deg(-20));
      const Cardan got = rfu::CardanDecompose(s, q);
      EXPECT_TRUE(got.gimbal_lock) << name;
      EXPECT_EQ(got.a3_rad, 0.0);
      EXPECT_TRUE(
          SameRotation(rfu::QuatFromCardan(s, got.a1_rad, got.a2_rad, got.a3_rad), q, kRotTol))
          << name;
    }
  }
}
