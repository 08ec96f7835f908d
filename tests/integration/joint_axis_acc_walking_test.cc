// The knee's joint axis on simulated walking (rfu/joint_axis.h on simgen data): Seel's gyroscope
// fit against the fit with the accelerometer residual on joint-centre accelerations. Independent
// answer: the true axis, the thigh's Z (the knee's flexion axis, models/lower_limb.xml) in each
// sensor frame through the manifest's true mountings; the fits see only the IMUs' (Trigno-like)
// signals.

#include <cmath>
#include <fstream>
#include <iostream>

#include "dataset/dataset.h"
#include "rfu/joint_axis.h"
#include "rfu/joint_center.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

using rfu::Vec3;

double AngleDeg(const Vec3& a, const Vec3& b) {
  return rfu::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(JointAxisWalking, TheAccelerometerResidualMoreThanHalvesTheThighAxisError) {
  rfutest::TempDir dir;
  // A seed other than the tuning set's (777) and the paper study's (20210315).
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 5\nsubjects: 1\ntrials: 1\nduration_s: 30\n"
         "imu: {preset: trigno_avanti, sample_period_ms: 13.5}\n"
         "walking: {static_s: 2, functional_s: 6, hip_abduction_s: 4, misalignment_min_deg: 3, "
         "misalignment_max_deg: 15}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const rfu::ImuSeries& thigh = trial.imu.at("thigh").imu;
  const rfu::ImuSeries& shank = trial.imu.at("shank").imu;
  const double dt = thigh.t_s[1] - thigh.t_s[0];
  // The centre from the whole trial, as `rfulab estimate` finds it.
  const std::vector<Vec3> dw1 = rfu::AngularAcceleration(thigh.gyr, dt);
  const std::vector<Vec3> dw2 = rfu::AngularAcceleration(shank.gyr, dt);
  const rfu::JointCenterResult c =
      rfu::EstimateJointCenter(thigh.acc, thigh.gyr, dw1, shank.acc, shank.gyr, dw2);
  ASSERT_NE(c.status, rfu::JointCenterStatus::kTooFewSamples);
  std::vector<Vec3> g1, g2, a1, a2;
  for (const auto& ph : trial.phases) {
    if (ph.label != dataset::kPhaseWalking) continue;
    for (std::size_t i = 0; i < thigh.size(); ++i) {
      if (thigh.t_s[i] < ph.t_start_s || thigh.t_s[i] > ph.t_end_s) continue;
      g1.push_back(thigh.gyr[i]);
      g2.push_back(shank.gyr[i]);
      a1.push_back(rfu::SpecificForceAt(thigh.acc[i], thigh.gyr[i], dw1[i], c.r1_S1));
      a2.push_back(rfu::SpecificForceAt(shank.acc[i], shank.gyr[i], dw2[i], c.r2_S2));
    }
  }
  const dataset::Subject* subject = m.SubjectOf(m.trials[0]);
  ASSERT_NE(subject, nullptr);
  const Vec3 z1 = subject->mountings.at("thigh").q_SB * Vec3::UnitZ();
  const Vec3 z2 = subject->mountings.at("shank").q_SB * Vec3::UnitZ();
  const rfu::JointAxisResult gyr = rfu::IdentifyJointAxis(g1, g2, {}, z1, z2);
  const rfu::JointAxisResult acc = rfu::IdentifyJointAxis(g1, g2, a1, a2, {}, z1, z2);
  std::cout << "knee axis errors [deg]: Seel thigh " << AngleDeg(gyr.j1_S1, z1) << " shank "
            << AngleDeg(gyr.j2_S2, z2) << "; with the accelerometer thigh "
            << AngleDeg(acc.j1_S1, z1) << " shank " << AngleDeg(acc.j2_S2, z2) << " (ratio "
            << acc.gyr_residual_ratio << ")\n";
  EXPECT_EQ(acc.residual, rfu::JointAxisResidual::kGyrAcc);  // the guard keeps it at the knee
  // Measured on this trial: Seel thigh 14.6, shank 0.6 deg; combined thigh 5.8, shank 1.8 deg
  // (the paper study's subjects: docs/rfu.md). The bounds leave room for solver and platform
  // differences, not for losing the gain.
  EXPECT_GT(AngleDeg(gyr.j1_S1, z1), 10.0);
  EXPECT_LT(AngleDeg(acc.j1_S1, z1), 0.5 * AngleDeg(gyr.j1_S1, z1));
  EXPECT_LT(AngleDeg(acc.j1_S1, z1), 7.0);
  // The shank's axis stays within the knee's own wobble: the thigh's Z seen from the shank moves
  // with the knee's 3-8 deg rotation.
  EXPECT_LT(AngleDeg(acc.j2_S2, z2), 4.0);
}

}  // namespace
