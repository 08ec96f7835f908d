// The knee's joint axes identified (rfu/joint_axis.h) on simulated walking (simgen): the
// independent reference is the principal direction of the true relative angular velocity.

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>

#include "dataset/dataset.h"
#include "rfu/joint_axis.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

double AngleDeg(const Vec3& a, const Vec3& b) {
  return rfu::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(JointAxis, RecoversTheSimulatedKneeAxesDuringWalking) {
  // The model's knee is a 3-DoF joint whose internal rotation (about 8 deg peak to peak, Schwartz
  // et al. 2008) moves with flexion, so its best-fit hinge axis is tilted from the anatomical Z by
  // several degrees. The independent reference is therefore the principal direction of the true
  // relative angular velocity in each sensor frame (from the simulated orientations); the
  // anatomical axis is checked more loosely.
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 2\nsubjects: 1\ntrials: 1\nduration_s: 30\n"
         "imu: {preset: ideal}\nwalking: {static_s: 1, functional_s: 3, hip_abduction_s: 3}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const auto& walk = trial.phases[3];
  std::vector<Vec3> g1, g2;
  const auto& thigh = trial.imu.at("thigh").imu;
  const auto& shank = trial.imu.at("shank").imu;
  const auto& t1 = trial.truth.at("thigh");
  const auto& t2 = trial.truth.at("shank");
  auto q_WS = [](const dataset::Table& t, std::size_t i) {
    return rfu::QuatFromWxyz(t.Col("q_WS_qw")[i], t.Col("q_WS_qx")[i], t.Col("q_WS_qy")[i],
                             t.Col("q_WS_qz")[i]);
  };
  Eigen::Matrix3d scatter1 = Eigen::Matrix3d::Zero(), scatter2 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < thigh.size(); ++i) {
    if (thigh.t_s[i] < walk.t_start_s + 3 || thigh.t_s[i] > walk.t_end_s - 3) continue;
    g1.push_back(thigh.gyr[i]);
    g2.push_back(shank.gyr[i]);
    const Quat q_S1S2 = q_WS(t1, i).conjugate() * q_WS(t2, i);
    const Vec3 rel_S1 = q_S1S2 * shank.gyr[i] - thigh.gyr[i];  // relative rate of the knee, in S1
    const Vec3 rel_S2 = shank.gyr[i] - q_S1S2.conjugate() * thigh.gyr[i];
    scatter1 += rel_S1 * rel_S1.transpose();
    scatter2 += rel_S2 * rel_S2.transpose();
  }
  const Vec3 fit1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter1).eigenvectors().col(2);
  const Vec3 fit2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter2).eigenvectors().col(2);
  auto q_SB = [&](const char* imu) {
    const auto& q = m.json.at("subjects")[0].at("mountings").at(imu).at("q_SB");
    return rfu::QuatFromWxyz(q[0], q[1], q[2], q[3]);
  };
  // The knee's flexion axis is Z of the thigh (= Z of the shank at zero ab/adduction), in each
  // sensor frame.
  const Vec3 z1 = q_SB("thigh") * Vec3::UnitZ(), z2 = q_SB("shank") * Vec3::UnitZ();
  const auto r = rfu::IdentifyJointAxis(g1, g2, {}, z1);  // hint: "to the subject's right"
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  // The best-fit axis of the true relative rate is itself ~2 deg from the anatomical Z
  // (measured: 2.1, 2.2 deg).
  EXPECT_LT(std::min(AngleDeg(fit1, z1), AngleDeg(-fit1, z1)), 4.0);
  // Seel's estimate: j2 within 5 deg of that axis (measured 3.0 deg). j1 is looser, 12 deg
  // (measured 9.9 deg from Z, 11.5 deg from the fit): in gait the thigh itself turns mostly about
  // the same sagittal axis, so |gyr1 x j1| barely constrains j1's direction in that plane, and the
  // knee's rotation shifts the optimum. Both signs follow the hint.
  EXPECT_LT(std::min(AngleDeg(r.j2_S2, fit2), AngleDeg(r.j2_S2, -fit2)), 5.0);
  EXPECT_LT(std::min(AngleDeg(r.j1_S1, fit1), AngleDeg(r.j1_S1, -fit1)), 12.5);
  EXPECT_LT(AngleDeg(r.j1_S1, z1), 12.0);
  EXPECT_LT(AngleDeg(r.j2_S2, z2), 12.0);
  EXPECT_LT(r.relative_residual, 0.3);
}

}  // namespace
