// Functional-calibration alignment recovers a planted mounting (batch and streaming). Joint angles
// from estimates on simulated walking: tests/integration/alignment_walking_test.cc.

#include "rfu/alignment.h"

#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

TEST(AlignSegment, RecoversAPlantedMountingFromStaticAndFlexionData) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Quat q_SB = rfutest::RandomQuat(rng);
    std::vector<Vec3> acc, gyr;
    for (int i = 0; i < 200; ++i) acc.push_back(q_SB * Vec3(0, 9.81, 0));  // upright: B's Y is up
    for (int i = 0; i < 400; ++i)
      gyr.push_back(q_SB * Vec3(0, 0, 2.0 * std::sin(0.05 * i)));  // flexion about B's Z
    const auto r = rfu::AlignSegment(acc, gyr, q_SB * Vec3::UnitZ());
    ASSERT_EQ(r.status, rfu::AlignmentStatus::kOk);
    EXPECT_TRUE(rfutest::SameRotation(r.q_SB, q_SB, 1e-9));
    EXPECT_NEAR(r.axis_share, 1.0, 1e-12);
    EXPECT_NEAR(r.y_z_angle_rad, M_PI / 2, 1e-9);
  }
}

TEST(AlignSegment, TheHintFixesTheSignOfZAndDegenerateInputGivesAStatus) {
  std::vector<Vec3> acc(10, Vec3(0, 9.81, 0)), gyr(10, Vec3(0, 0, 1));
  EXPECT_TRUE(rfutest::SameRotation(rfu::AlignSegment(acc, gyr, Vec3(0, 0, 1)).q_SB,
                                    Quat::Identity(), 1e-12));
  // With the opposite hint the segment's Z is -z_S: a rotation by pi about y.
  EXPECT_TRUE(rfutest::SameRotation(rfu::AlignSegment(acc, gyr, Vec3(0, 0, -1)).q_SB,
                                    rfu::QuatFromAxisAngle(Vec3::UnitY(), M_PI), 1e-12));
  EXPECT_EQ(rfu::AlignSegment({}, gyr, Vec3::UnitZ()).status, rfu::AlignmentStatus::kNoStatic);
  EXPECT_EQ(rfu::AlignSegment(acc, std::vector<Vec3>(10, Vec3::Zero()), Vec3::UnitZ()).status,
            rfu::AlignmentStatus::kNoMotion);
  EXPECT_EQ(rfu::AlignSegment(acc, std::vector<Vec3>(10, Vec3(0, 1, 0)), Vec3::UnitZ()).status,
            rfu::AlignmentStatus::kDegenerate);
}

// The streaming form against the same planted mounting (not against AlignSegment, which it calls).
TEST(AlignmentAccumulator, RecoversAPlantedMountingSampleBySample) {
  std::mt19937_64 rng(7);
  const Quat q_SB = rfutest::RandomQuat(rng);
  rfu::AlignmentAccumulator acc;
  for (int i = 0; i < 200; ++i) acc.AddStatic(q_SB * Vec3(0, 9.81, 0));  // upright: B's Y is up
  for (int i = 0; i < 400; ++i)
    acc.AddFunctional(q_SB * Vec3(0, 0, 2.0 * std::sin(0.05 * i)));  // flexion about B's Z
  const auto r = acc.Result(q_SB * Vec3::UnitZ());
  ASSERT_EQ(r.status, rfu::AlignmentStatus::kOk);
  EXPECT_TRUE(rfutest::SameRotation(r.q_SB, q_SB, 1e-9));
}

}  // namespace
