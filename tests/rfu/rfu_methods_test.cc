// Every RFU method against a correction planted where its assumption holds exactly: a hinge chain
// moving in the world, IMU 1's estimate exact (E1 = W), IMU 2's estimate off by a planted q_E2W,
// accelerations without lever arms and a uniform field. The ideal correction is then q_E1E2 =
// q_E2W*.

#include "rfu/rfu_methods.h"

#include <cmath>
#include <functional>
#include <set>

#include "rfu/euler.h"
#include "rfu/joint_axis.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

const Vec3 kG_W(0, 0, 9.81);
const Vec3 kM_W = 50.0 * Vec3(0, std::cos(M_PI / 3), -std::sin(M_PI / 3));
constexpr double kDt = 0.01;
constexpr double kT = 40.0;
const rfu::Interval kPre{2.0, 6.0}, kPost{34.0, 38.0};

struct Synthetic {
  rfu::PairData d;
  std::vector<Quat> ideal;  // q_E1E2 at each sample
  std::vector<Quat> q_WS1, q_WS2;
  Vec3 axis_W_at0;
};

Quat Seg1(double t) {
  return rfu::QuatFromCardanZXY(1.2 * std::sin(0.31 * t), 0.5 * std::sin(0.53 * t + 0.3),
                                0.4 * std::sin(0.71 * t + 1.1));
}

// While rotating together (inside the calibration windows, padded) the hinge angle is frozen.
double Hinge(double t) {
  auto inside = [](double x, const rfu::Interval& iv) {
    const double a = iv.t_start_s - 0.5,
                 b = iv.t_end_s + 0.5;  // frozen on [a, b], linear ramps of 0.5 s
    if (x <= a - 0.5 || x >= b + 0.5) return 0.0;
    if (x < a) return (x - (a - 0.5)) / 0.5;
    if (x > b) return ((b + 0.5) - x) / 0.5;
    return 1.0;
  };
  const double w = std::max(inside(t, kPre), inside(t, kPost));
  return 0.7 * std::sin(1.3 * t) * (1.0 - w) + 0.3;
}

// q_E2W(t): the planted error of IMU 2's reference frame. `facing_rad`: the whole chain turned
// about the vertical (the subject facing another direction; gravity and the field stay where they
// are in W).
Synthetic Make(const std::function<Quat(double)>& q_E2W, double facing_rad = 0.0,
               const Vec3& j2_S2 = Vec3(0.2, 0.3, 0.93)) {
  const Quat facing = rfu::QuatFromAxisAngle(Vec3::UnitZ(), facing_rad);
  const auto seg1 = [&](double t) { return facing * Seg1(t); };
  Synthetic s;
  const Quat q0 = rfu::QuatFromCardanZXY(0.3, -0.4, 1.0);  // S2 relative to S1 at zero hinge angle
  const Vec3 j2 = j2_S2.normalized();
  s.d.j2_S2 = j2;
  s.d.j1_S1 = q0 * j2;
  s.d.together = {kPre, kPost};
  const int n = static_cast<int>(kT / kDt);
  auto q2_of = [&](double t) { return seg1(t) * q0 * rfu::QuatFromAxisAngle(j2, Hinge(t)); };
  for (int i = 0; i < n; ++i) {
    const double t = i * kDt;
    const Quat w1 = seg1(t), w2 = q2_of(t);
    s.q_WS1.push_back(w1);
    s.q_WS2.push_back(w2);
    s.d.t_s.push_back(t);
    // Body rates over the next step (consistent with the sampled orientations).
    s.d.gyr1.push_back(rfu::RotationVector(w1.conjugate() * seg1(t + kDt)) / kDt);
    s.d.gyr2.push_back(rfu::RotationVector(w2.conjugate() * q2_of(t + kDt)) / kDt);
    s.d.acc1.push_back(w1.conjugate() * kG_W);
    s.d.acc2.push_back(w2.conjugate() * kG_W);
    s.d.mag1_uT.push_back(w1.conjugate() * kM_W);
    s.d.mag2_uT.push_back(w2.conjugate() * kM_W);
    const Quat e2 = q_E2W(t);
    s.d.q_E1S1.push_back(w1);       // E1 = W
    s.d.q_E2S2.push_back(e2 * w2);  // q_E2S2 = q_E2W q_WS2
    s.ideal.push_back(rfu::IdealCorrection(s.d.q_E1S1.back(), w1, w2, s.d.q_E2S2.back()));
  }
  return s;
}

double MaxErrorDeg(const std::vector<Quat>& a, const std::vector<Quat>& b, double from_s = 0.0,
                   double to_s = kT) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double t = static_cast<double>(i) * kDt;
    if (t < from_s || t > to_s) continue;
    worst = std::max(worst, rfu::AngleBetween(a[i], b[i]));
  }
  return rfu::RadToDeg(worst);
}

const Quat kPlanted = rfu::QuatFromCardanZXY(0.35, -0.12, 0.2);  // an arbitrary 3-D error of E2

TEST(RfuMethods, IdealCorrectionIsTheInverseOfThePlantedError) {
  const auto s = Make([](double) { return kPlanted; });
  EXPECT_TRUE(rfutest::SameRotation(s.ideal[123], kPlanted.conjugate(), 1e-12));
}

TEST(RfuMethods, NoneIsIdentity) {
  const auto s = Make([](double) { return kPlanted; });
  const auto r = rfu::EstimateCorrection("none", s.d);
  for (const auto& q : r.q_E1E2) ASSERT_TRUE(rfutest::SameRotation(q, Quat::Identity(), 0.0));
}

// The planted-correction tests below run with the chain facing five directions (0, 90, 180, -90 and
// 37 deg about the vertical): a method's answer must not depend on where the subject faces (the
// 90/180-deg offsets users of other tools report come from such dependences).
class RfuMethodsFacing : public ::testing::TestWithParam<double> {
 protected:
  Synthetic MakeFacing(const std::function<Quat(double)>& q_E2W) {
    return Make(q_E2W, rfu::DegToRad(GetParam()));
  }
};
INSTANTIATE_TEST_SUITE_P(FacingDeg, RfuMethodsFacing,
                         ::testing::Values(0.0, 90.0, 180.0, -90.0, 37.0));

TEST_P(RfuMethodsFacing, StaticRecoversAConstantCorrectionFromTheCalibrationMovement) {
  const auto s = MakeFacing([](double) { return kPlanted; });
  const auto r = rfu::EstimateCorrection("static", s.d);
  EXPECT_EQ(r.status, rfu::RfuStatus::kOk);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal), 1e-7);
  auto no_cal = s.d;
  no_cal.together.clear();
  const auto n = rfu::EstimateCorrection("static", no_cal);
  EXPECT_EQ(n.status, rfu::RfuStatus::kNoCalibration);
  EXPECT_TRUE(rfutest::SameRotation(n.q_E1E2[5], Quat::Identity(), 0.0));
}

TEST_P(RfuMethodsFacing, LinearRecoversAPlantedLinearDrift) {
  const Quat a = kPlanted, b = rfu::QuatFromCardanZXY(0.5, 0.05, -0.1);
  const auto s = MakeFacing([&](double t) {
    const double u = std::clamp((t - kPre.t_end_s) / (kPost.t_start_s - kPre.t_end_s), 0.0, 1.0);
    return a.slerp(u, b);
  });
  const auto r = rfu::EstimateCorrection("linear", s.d);
  EXPECT_EQ(r.status, rfu::RfuStatus::kOk);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal), 1e-6);
  // static cannot follow it.
  EXPECT_GT(MaxErrorDeg(rfu::EstimateCorrection("static", s.d).q_E1E2, s.ideal), 5.0);
  auto one = s.d;
  one.together = {kPre};
  EXPECT_EQ(rfu::EstimateCorrection("linear", one).status, rfu::RfuStatus::kOneCalibration);
}

TEST_P(RfuMethodsFacing, JointAxisRecoversACorrectionOrthogonalToTheAxisOfAPerfectHinge) {
  // The pointwise shortest arc between the two estimates' joint axes is the correction when the
  // correction turns about an axis orthogonal to the joint axis. Segment 1 held still, so the joint
  // axis stays fixed in W.
  auto s = MakeFacing([](double) { return Quat::Identity(); });
  const Vec3 axis_W = s.q_WS1[0] * s.d.j1_S1;
  const Vec3 u = axis_W.cross(Vec3(0.3, -0.2, 0.9)).normalized();  // orthogonal to the joint axis
  const Quat planted = rfu::QuatFromAxisAngle(u, rfu::DegToRad(9));
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    s.q_WS2[i] =
        s.q_WS1[0] * s.q_WS1[i].conjugate() * s.q_WS2[i];  // the same hinge angle, segment 1 still
    s.q_WS1[i] = s.q_WS1[0];
    s.d.q_E1S1[i] = s.q_WS1[i];
    s.d.q_E2S2[i] = planted.conjugate() * s.q_WS2[i];
    s.d.gyr1[i] = Vec3::Zero();
    s.ideal[i] = planted;
  }
  for (std::size_t i = 0; i + 1 < s.d.t_s.size(); ++i) {
    s.d.gyr2[i] = rfu::RotationVector(s.q_WS2[i].conjugate() * s.q_WS2[i + 1]) / kDt;
  }
  const auto r = rfu::EstimateCorrection("joint_axis", s.d);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal), 1e-7);
  // A correction about the joint axis itself is invisible to it.
  const Quat about = rfu::QuatFromAxisAngle(axis_W, rfu::DegToRad(9));
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    s.d.q_E2S2[i] = about.conjugate() * s.q_WS2[i];
    s.ideal[i] = about;
  }
  EXPECT_NEAR(MaxErrorDeg(rfu::EstimateCorrection("joint_axis", s.d).q_E1E2, s.ideal), 9.0, 1e-6);
}

TEST_P(RfuMethodsFacing, GravityRecoversATiltWithoutLeverArms) {
  const Quat tilt = rfu::QuatFromAxisAngle(Vec3(1, 0.4, 0),
                                           rfu::DegToRad(6));  // a rotation about a horizontal axis
  const auto s = MakeFacing([&](double) { return tilt; });
  const auto r = rfu::EstimateCorrection("gravity", s.d);
  // Not exact since December 2026: the joint-centre fit low-passes the signals first
  // (rfu::FitJointCenter), and a rotating vector low-passed in the sensor frame keeps the norm
  // constraint only to second order, so the fitted centre sits micrometres off the sensors'
  // (measured 2.4e-4 deg at every facing).
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal), 1e-3);
  // A heading error is invisible to gravity: it stays uncorrected.
  const auto h =
      MakeFacing([](double) { return rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(10)); });
  EXPECT_NEAR(MaxErrorDeg(rfu::EstimateCorrection("gravity", h.d).q_E1E2, h.ideal), 10.0, 1e-6);
}

TEST_P(RfuMethodsFacing, FixedFusionRecoversARotationSeenAlikeByGravityAndField) {
  // About East (x), the axis orthogonal to both gravity and the field: both shortest arcs are the
  // correction.
  const Quat q = rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(7));
  const auto s = MakeFacing([&](double) { return q; });
  EXPECT_LT(MaxErrorDeg(rfu::EstimateCorrection("fixed_fusion", s.d).q_E1E2, s.ideal), 1e-7);
}

TEST_P(RfuMethodsFacing, HeadingRecoversAPlantedHeadingOffsetOfAPerfectHinge) {
  const auto s =
      MakeFacing([](double) { return rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(12)); });
  const auto r = rfu::EstimateCorrection("heading", s.d);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal, 0.5, kT),
            1e-6);  // exact as soon as the first window has data
}

// The yi2021 planted case: a correction gamma about East, IMU 2's accelerometer corrupted so that
// its shortest arc is gamma + alpha and its magnetometer so that its arc is gamma - beta (both
// about East). The fused normalize(l q_mag + (1 - l) q_acc) equals the correction for l* = sin(a/2)
// / (sin(a/2) + sin(b/2)), and only there do the joint axes agree.
constexpr double kYiGammaDeg = 8, kYiAlphaDeg = 10, kYiBetaDeg = 20;
Synthetic PlantYiCase(const std::function<Synthetic(const std::function<Quat(double)>&)>& make,
                      double* l_star) {
  const double gamma = rfu::DegToRad(kYiGammaDeg), alpha = rfu::DegToRad(kYiAlphaDeg),
               beta = rfu::DegToRad(kYiBetaDeg);
  const Quat planted = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma);
  Synthetic s = make([&](double) { return planted.conjugate(); });
  const Quat arc_acc = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma + alpha);
  const Quat arc_mag = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma - beta);
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    s.d.acc2[i] = s.d.q_E2S2[i].conjugate() * (arc_acc.conjugate() * kG_W);
    s.d.mag2_uT[i] = s.d.q_E2S2[i].conjugate() * (arc_mag.conjugate() * kM_W);
  }
  *l_star = std::sin(alpha / 2) / (std::sin(alpha / 2) + std::sin(beta / 2));
  return s;
}

TEST_P(RfuMethodsFacing, Yi2021RecoversAPlantedCorrectionAndFusionWeight) {
  // The planted case of PlantYiCase.
  double l_star = 0.0;
  auto s = PlantYiCase([&](const auto& q_E2W) { return MakeFacing(q_E2W); }, &l_star);
  const auto r = rfu::EstimateCorrection("yi2021", s.d);
  ASSERT_EQ(r.weight.size(), s.d.t_s.size());
  EXPECT_DOUBLE_EQ(r.weight[50], 0.5);         // the initial weight, before the first window
  EXPECT_NEAR(r.weight.back(), l_star, 1e-6);  // the planted weight (0.334)
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal, 3.0, kT),
            1e-4);  // after the first fit (N = 200 samples)
  // A fixed weight of 0.5 misses it by |(1/2)(alpha - beta)| / 2 ~ 2.5 deg.
  EXPECT_GT(MaxErrorDeg(rfu::EstimateCorrection("fixed_fusion", s.d).q_E1E2, s.ideal, 3.0, kT),
            2.0);
}

// yi2021_jc is yi2021 on accelerations moved to the joint centre. Here the accelerations have no
// lever arms, so with the centre given at both sensors' origins (r = 0: a + dw x 0 + w x (w x 0)
// = a) it must recover the planted correction and weight exactly as yi2021 does. (Lever arms are
// checked for gravity in tests/rfu/joint_center_test.cc.)
TEST(RfuMethods, Yi2021JcRecoversAPlantedCorrectionAndFusionWeightWithTheCentreGiven) {
  const double gamma = rfu::DegToRad(8), alpha = rfu::DegToRad(10), beta = rfu::DegToRad(20);
  const Quat planted = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma);
  auto s = Make([&](double) { return planted.conjugate(); });
  const Quat arc_acc = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma + alpha);
  const Quat arc_mag = rfu::QuatFromAxisAngle(Vec3::UnitX(), gamma - beta);
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    s.d.acc2[i] = s.d.q_E2S2[i].conjugate() * (arc_acc.conjugate() * kG_W);
    s.d.mag2_uT[i] = s.d.q_E2S2[i].conjugate() * (arc_mag.conjugate() * kM_W);
  }
  s.d.r1_S1 = Vec3::Zero();
  s.d.r2_S2 = Vec3::Zero();
  const double l_star = std::sin(alpha / 2) / (std::sin(alpha / 2) + std::sin(beta / 2));
  const auto r = rfu::EstimateCorrection("yi2021_jc", s.d);
  ASSERT_EQ(r.weight.size(), s.d.t_s.size());
  EXPECT_NEAR(r.weight.back(), l_star, 1e-6);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal, 3.0, kT), 1e-4);
}

// 6D orientations (RfuParams::use_magnetometer false): the field is never read. fixed_fusion and
// yi2021 give the gravity arc alone and say so; the others are unchanged. A tilt about a horizontal
// axis is what gravity sees.
TEST(RfuMethods, WithoutTheMagnetometerTheFieldIsNeverReadAndTheFusingMethodsSaySo) {
  const Quat tilt = rfu::QuatFromAxisAngle(Vec3(1, 0.4, 0), rfu::DegToRad(6));
  const auto s = Make([&](double) { return tilt; });
  auto garbage = s.d;  // a field that would wreck any method reading it
  for (std::size_t i = 0; i < garbage.t_s.size(); ++i) {
    garbage.mag1_uT[i] = Vec3(300.0 * std::sin(0.1 * static_cast<double>(i)), -77, 5);
    garbage.mag2_uT[i] = Vec3(std::nan(""), 0, 0);
  }
  rfu::RfuParams six_d;
  six_d.use_magnetometer = false;
  for (const auto& method : rfu::RfuMethodNames()) {
    const auto a = rfu::EstimateCorrection(method, s.d, six_d);
    const auto b = rfu::EstimateCorrection(method, garbage, six_d);
    for (std::size_t i = 0; i < a.q_E1E2.size(); ++i) {
      ASSERT_EQ(a.q_E1E2[i].coeffs(), b.q_E1E2[i].coeffs())
          << method << " read the field at sample " << i;
    }
    if (method == "fixed_fusion" || method == "yi2021" || method == "yi2021_jc") {
      EXPECT_EQ(a.status, rfu::RfuStatus::kNoMagnetometer) << method;
      // The gravity arc is the tilt (yi2021_jc's to the joint-centre fit's low-pass: measured
      // 6.8e-3 deg, see GravityRecoversATiltWithoutLeverArms).
      EXPECT_LT(MaxErrorDeg(a.q_E1E2, s.ideal), method == "yi2021_jc" ? 0.01 : 1e-7) << method;
    } else if (method == "multi_vector" || method == "multi_vector_smooth") {
      // Without the field (and no hinge given) only gravity is left: the heading is held.
      EXPECT_EQ(a.status, rfu::RfuStatus::kDegenerate) << method;
    } else {
      EXPECT_EQ(a.status, rfu::EstimateCorrection(method, s.d).status) << method;
    }
  }
  EXPECT_EQ(rfu::EstimateCorrection("yi2021", s.d, six_d).weight.back(), 0.0);
}

// A magnetometer sampled at a quarter of the rate (NaN between its samples, as a logger writes it)
// is not a degenerate input: the last field arc is held. With a constant planted correction the
// result equals the full-rate one at every sample.
TEST(RfuMethods, AMagnetometerAtAQuarterOfTheRateIsHeldNotDegenerate) {
  const auto s =
      Make([](double) { return rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(7)); });
  auto quarter = s.d;
  for (std::size_t i = 0; i < quarter.t_s.size(); ++i) {
    if (i % 4 != 0) quarter.mag1_uT[i] = quarter.mag2_uT[i] = Vec3::Constant(std::nan(""));
  }
  for (const char* method : {"fixed_fusion", "yi2021"}) {
    const auto full = rfu::EstimateCorrection(method, s.d);
    const auto q = rfu::EstimateCorrection(method, quarter);
    EXPECT_EQ(q.status, rfu::RfuStatus::kOk) << method;
    EXPECT_LT(MaxErrorDeg(q.q_E1E2, full.q_E1E2), 1e-9) << method;
  }
}

TEST(RfuMethods, DegenerateInputsGiveAStatusNeverNaN) {
  auto s = Make([](double) { return kPlanted; });
  for (auto& m : s.d.mag2_uT) m = Vec3::Zero();  // no field
  for (const char* method : {"fixed_fusion", "yi2021", "gravity"}) {
    const auto r = rfu::EstimateCorrection(method, s.d);
    for (const auto& q : r.q_E1E2) ASSERT_TRUE(q.coeffs().allFinite()) << method;
  }
  EXPECT_EQ(rfu::EstimateCorrection("fixed_fusion", s.d).status, rfu::RfuStatus::kDegenerate);
  // A vertical joint axis: heading cannot be observed from it.
  auto v = Make([](double) { return kPlanted; });
  for (std::size_t i = 0; i < v.d.t_s.size(); ++i) {
    v.d.j1_S1 = Vec3::UnitZ();
    v.d.q_E1S1[i] = Quat::Identity();
    v.d.q_E2S2[i] = Quat::Identity();
  }
  v.d.j2_S2 = Vec3::UnitZ();
  const auto h = rfu::EstimateCorrection("heading", v.d);
  EXPECT_EQ(h.status, rfu::RfuStatus::kDegenerate);
  for (const auto& q : h.q_E1E2) ASSERT_TRUE(q.coeffs().allFinite());
  auto still = v.d;  // no rotation at all: the hinge never "holds"
  for (auto& g : still.gyr1) g = Vec3::Zero();
  for (auto& g : still.gyr2) g = Vec3::Zero();
  const auto j = rfu::EstimateCorrection("joint_axis", still);
  EXPECT_EQ(j.status, rfu::RfuStatus::kDegenerate);
  for (const auto& q : j.q_E1E2) ASSERT_TRUE(q.coeffs().allFinite());
}

TEST(RfuMethods, BadInputIsRejected) {
  auto s = Make([](double) { return kPlanted; });
  EXPECT_THROW(rfu::EstimateCorrection("magic", s.d), std::invalid_argument);
  s.d.gyr2.pop_back();
  try {
    rfu::EstimateCorrection("static", s.d);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("gyr2"));
  }
  EXPECT_EQ(rfu::RfuMethodNames().size(), 11u);
}

TEST(Wahba, RecoversARotationAndFlagsRankDeficiency) {
  std::mt19937_64 rng(2);
  const Quat q = rfutest::RandomQuat(rng);
  std::vector<Vec3> a, b;
  for (const Vec3& v : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.2, 1)}) {
    b.push_back(v);
    a.push_back(q * v);
  }
  bool ok = false;
  EXPECT_TRUE(rfutest::SameRotation(rfu::WahbaSolve(a, b, {}, &ok), q, 1e-12));
  EXPECT_TRUE(ok);
  rfu::WahbaSolve({a[0], 2 * a[0]}, {b[0], 2 * b[0]}, {}, &ok);
  EXPECT_FALSE(ok);
}

}  // namespace

namespace {

// The stream of every causal method against a planted correction in closed form (independent of
// the batch): the output sample by sample, and where the method has one, the weight.
std::vector<Quat> RunStream(rfu::RfuStream& stream, const rfu::PairData& d) {
  std::vector<Quat> out;
  for (std::size_t i = 0; i < d.t_s.size(); ++i) {
    out.push_back(stream.Update({d.t_s[i], d.q_E1S1[i], d.q_E2S2[i], d.gyr1[i], d.gyr2[i],
                                 d.acc1[i], d.acc2[i], d.mag1_uT[i], d.mag2_uT[i]}));
  }
  return out;
}

TEST(RfuStream, NoneIsIdentityAndHasNoWeight) {
  const auto s = Make([](double) { return kPlanted; });
  rfu::RfuStream stream("none", s.d.j1_S1, s.d.j2_S2);
  for (const Quat& q : RunStream(stream, s.d))
    ASSERT_TRUE(rfutest::SameRotation(q, Quat::Identity(), 0.0));
  EXPECT_TRUE(std::isnan(stream.weight()));
  EXPECT_EQ(stream.status(), rfu::RfuStatus::kOk);
}

TEST(RfuStream, FixedFusionFollowsATimeVaryingCorrectionAtEverySample) {
  // About East, seen alike by gravity and field: both pointwise arcs are the correction, so the
  // stream is exact at every sample however fast the correction changes.
  const auto s = Make([](double t) {
    return rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(7.0 + 3.0 * std::sin(0.5 * t)));
  });
  rfu::RfuStream stream("fixed_fusion", s.d.j1_S1, s.d.j2_S2);
  EXPECT_LT(MaxErrorDeg(RunStream(stream, s.d), s.ideal), 1e-7);
  EXPECT_EQ(stream.status(), rfu::RfuStatus::kOk);
}

TEST(RfuStream, GravityRecoversATiltAndWithoutLowPassFollowsItAtEverySample) {
  const Vec3 horizontal(1, 0.4, 0);
  const auto c = Make([&](double) { return rfu::QuatFromAxisAngle(horizontal, rfu::DegToRad(6)); });
  rfu::RfuStream constant("gravity", c.d.j1_S1, c.d.j2_S2);
  EXPECT_LT(MaxErrorDeg(RunStream(constant, c.d), c.ideal), 1e-7);
  // A tilt that changes with time: with a time constant far below the sample period the low-pass
  // step is 1 - exp(-1e4) = 1, so the stream is the pointwise arc, exact at every sample.
  const auto v = Make([&](double t) {
    return rfu::QuatFromAxisAngle(horizontal, rfu::DegToRad(6.0 + 2.0 * std::sin(0.3 * t)));
  });
  rfu::RfuParams p;
  p.gravity.smoothing_time_s = 1e-6;
  rfu::RfuStream pointwise("gravity", v.d.j1_S1, v.d.j2_S2, p);
  EXPECT_LT(MaxErrorDeg(RunStream(pointwise, v.d), v.ideal), 1e-7);
  EXPECT_TRUE(std::isnan(pointwise.weight()));
}

TEST(RfuStream, HeadingRecoversAPlantedHeadingOffset) {
  const auto s =
      Make([](double) { return rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(12)); });
  rfu::RfuStream stream("heading", s.d.j1_S1, s.d.j2_S2, {}, s.d.together);
  EXPECT_LT(MaxErrorDeg(RunStream(stream, s.d), s.ideal, 0.5, kT), 1e-6);
  EXPECT_EQ(stream.status(), rfu::RfuStatus::kOk);
}

TEST(RfuStream, Yi2021AndYi2021JcRecoverAPlantedCorrectionAndFusionWeight) {
  // As RfuMethodsFacing.Yi2021RecoversAPlantedCorrectionAndFusionWeight: q_acc errs by +alpha,
  // q_mag by -beta about East; the planted weight is l* = sin(a/2) / (sin(a/2) + sin(b/2)). The
  // stream of yi2021_jc takes accelerations as given (here without lever arms): the same answer.
  double l_star = 0.0;
  auto s = PlantYiCase([](const auto& q_E2W) { return Make(q_E2W); }, &l_star);
  for (const char* method : {"yi2021", "yi2021_jc"}) {
    rfu::RfuStream stream(method, s.d.j1_S1, s.d.j2_S2, {}, s.d.together);
    EXPECT_DOUBLE_EQ(stream.weight(), 0.5) << method;  // the initial weight
    EXPECT_LT(MaxErrorDeg(RunStream(stream, s.d), s.ideal, 3.0, kT), 1e-4) << method;
    EXPECT_NEAR(stream.weight(), l_star, 1e-6) << method;
  }
}

TEST(RfuStream, StaticHoldsThePlantedCorrectionOnceTheMovementHasEnded) {
  const auto s = Make([](double) { return kPlanted; });
  rfu::RfuStream stream("static", s.d.j1_S1, s.d.j2_S2, {}, s.d.together);
  const std::vector<Quat> q = RunStream(stream, s.d);
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    if (s.d.t_s[i] <= kPre.t_end_s) {
      ASSERT_TRUE(rfutest::SameRotation(q[i], Quat::Identity(), 0.0)) << i;  // nothing known yet
    }
  }
  EXPECT_LT(MaxErrorDeg(q, s.ideal, kPre.t_end_s + kDt, kT), 1e-7);
  EXPECT_EQ(stream.status(), rfu::RfuStatus::kOk);
  EXPECT_THROW(rfu::RfuStream("bogus", Vec3::UnitZ(), Vec3::UnitZ()), std::invalid_argument);
}

TEST(RfuStream, LinearHoldsTheFirstThenTheLastMovementsPlantedCorrection) {
  // The planted drift a -> b of RfuMethodsFacing.LinearRecoversAPlantedLinearDrift: the stream
  // cannot interpolate (the future), so it holds a after the first movement and b after the last.
  const Quat a = kPlanted, b = rfu::QuatFromCardanZXY(0.5, 0.05, -0.1);
  const auto s = Make([&](double t) {
    const double u = std::clamp((t - kPre.t_end_s) / (kPost.t_start_s - kPre.t_end_s), 0.0, 1.0);
    return a.slerp(u, b);
  });
  rfu::RfuStream stream("linear", s.d.j1_S1, s.d.j2_S2, {}, s.d.together);
  const std::vector<Quat> q = RunStream(stream, s.d);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double t = s.d.t_s[i];
    const Quat expected =
        t <= kPre.t_end_s ? Quat::Identity() : (t <= kPost.t_end_s ? a : b).conjugate();
    ASSERT_LT(rfu::RadToDeg(rfu::AngleBetween(q[i], expected)), 1e-6) << t;
  }
  EXPECT_EQ(stream.status(), rfu::RfuStatus::kOk);
}

TEST(RfuStream, JointAxisRecoversACorrectionOrthogonalToTheAxisOfAPerfectHinge) {
  // The setup of RfuMethodsFacing.JointAxisRecoversACorrectionOrthogonalToTheAxisOfAPerfectHinge:
  // segment 1 still, a constant correction orthogonal to the joint axis. The hinge holds from the
  // first sample on (|rate| 0.91 rad/s > 0.5), so the stream is exact throughout.
  auto s = Make([](double) { return Quat::Identity(); });
  const Vec3 axis_W = s.q_WS1[0] * s.d.j1_S1;
  const Vec3 u = axis_W.cross(Vec3(0.3, -0.2, 0.9)).normalized();
  const Quat planted = rfu::QuatFromAxisAngle(u, rfu::DegToRad(9));
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    s.q_WS2[i] = s.q_WS1[0] * s.q_WS1[i].conjugate() * s.q_WS2[i];
    s.q_WS1[i] = s.q_WS1[0];
    s.d.q_E1S1[i] = s.q_WS1[i];
    s.d.q_E2S2[i] = planted.conjugate() * s.q_WS2[i];
    s.d.gyr1[i] = Vec3::Zero();
    s.ideal[i] = planted;
  }
  for (std::size_t i = 0; i + 1 < s.d.t_s.size(); ++i) {
    s.d.gyr2[i] = rfu::RotationVector(s.q_WS2[i].conjugate() * s.q_WS2[i + 1]) / kDt;
  }
  rfu::RfuStream stream("joint_axis", s.d.j1_S1, s.d.j2_S2);
  EXPECT_LT(MaxErrorDeg(RunStream(stream, s.d), s.ideal), 1e-7);
}

}  // namespace

namespace {

// A sensor mounted the other way round (turned by pi about its x axis) flips its readings and its
// joint axis with it; its orientation estimate turns with it too, so the axis seen in its frame E2
// -- and therefore every correction built on the joint axis -- is unchanged.
TEST(RfuMethods, ASignFlippedSensorGivesTheSameCorrections) {
  const auto s = Make([](double) { return rfu::QuatFromAxisAngle(Vec3::UnitZ(), 0.3); });
  const Quat flip = rfu::QuatFromAxisAngle(Vec3::UnitX(), M_PI);
  rfu::PairData f = s.d;
  for (std::size_t i = 0; i < f.t_s.size(); ++i) {
    f.gyr2[i] = flip.conjugate() * f.gyr2[i];
    f.acc2[i] = flip.conjugate() * f.acc2[i];
    f.mag2_uT[i] = flip.conjugate() * f.mag2_uT[i];
    f.q_E2S2[i] = f.q_E2S2[i] * flip;  // the same estimate of the flipped sensor
  }
  // Joint axes from the rates, signs from each sensor's placement hint (which turns with the
  // sensor).
  rfu::PairData a = s.d, b = f;
  const auto ra = rfu::IdentifyJointAxis(a.gyr1, a.gyr2, {}, s.d.j1_S1, s.d.j2_S2);
  const auto rb =
      rfu::IdentifyJointAxis(b.gyr1, b.gyr2, {}, s.d.j1_S1, flip.conjugate() * s.d.j2_S2);
  a.j1_S1 = ra.j1_S1, a.j2_S2 = ra.j2_S2, b.j1_S1 = rb.j1_S1, b.j2_S2 = rb.j2_S2;
  for (const char* method : {"joint_axis", "heading", "yi2021", "static", "gravity"}) {
    const auto qa = rfu::EstimateCorrection(method, a).q_E1E2,
               qb = rfu::EstimateCorrection(method, b).q_E1E2;
    EXPECT_LT(MaxErrorDeg(qa, qb), 1e-3) << method;
  }
}

}  // namespace

namespace {

TEST(RfuMethods, UnobservableSamplesHoldTheLastGoodCorrection) {
  // A planted rotation about East (seen alike by gravity and field); after 20 s IMU 2's
  // accelerometer and magnetometer read zero. The corrections must stay where they were, not fall
  // back to identity.
  const Quat q = rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(7));
  auto s = Make([&](double) { return q; });
  for (std::size_t i = 0; i < s.d.t_s.size(); ++i) {
    if (s.d.t_s[i] < 20.0) continue;
    s.d.acc2[i] = Vec3::Zero();
    s.d.mag2_uT[i] = Vec3::Zero();
  }
  // gravity on the sensors' own accelerations: moved to a joint centre, a zero reading would become
  // the centre's lever-arm terms, not an unobservable sample.
  rfu::RfuParams raw;
  raw.gravity.acc_source = "raw";
  for (const char* method : {"gravity", "fixed_fusion", "yi2021"}) {
    const auto r = rfu::EstimateCorrection(method, s.d, raw);
    EXPECT_EQ(r.status, rfu::RfuStatus::kDegenerate) << method;
    EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal, 3.0, kT), 1e-6) << method;
  }
}

TEST(RfuMethods, LinearIgnoresACalibrationThatCouldNotBeSolved) {
  auto s = Make([](double) { return kPlanted; });
  s.d.together = {kPre, {100.0, 102.0}};  // the second calibration lies beyond the data: no samples
  const auto r = rfu::EstimateCorrection("linear", s.d);
  EXPECT_EQ(r.status, rfu::RfuStatus::kDegenerate);
  EXPECT_LT(MaxErrorDeg(r.q_E1E2, s.ideal), 1e-7);  // the first calibration's correction throughout
  rfu::RfuStream one("linear", s.d.j1_S1, s.d.j2_S2, {}, {kPre});
  EXPECT_EQ(one.status(), rfu::RfuStatus::kOneCalibration);  // the same status as the batch
}

TEST(JointAxisEdge, AStillProximalSegmentGivesAFiniteQuality) {
  rfu::JointAxisParams p;
  p.min_rate_rad_s = 0.0;
  std::vector<Vec3> g1(100, Vec3::Zero()), g2(100, Vec3(0.1, 0, 0));
  const auto r = rfu::IdentifyJointAxis(g1, g2, p);
  EXPECT_TRUE(std::isfinite(r.relative_residual));
  EXPECT_TRUE(r.j1_S1.allFinite());
  EXPECT_TRUE(r.j2_S2.allFinite());
}

}  // namespace
