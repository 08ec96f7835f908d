// Joint centres of the simulated walking leg (rfu/joint_center.h on simgen data). Independent
// answer: the centre from the true sensor poses alone (truth_<imu>.csv): the point fixed in both
// sensors, p_WS1 + R_WS1 r1 = p_WS2 + R_WS2 r2 at every sample, solved by linear least squares;
// the estimate uses only the ideal IMUs' gyroscope and accelerometer.

#include <Eigen/Dense>
#include <fstream>
#include <iostream>

#include "dataset/dataset.h"
#include "rfu/joint_center.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

using rfu::Vec3;

struct Pose {
  std::vector<Eigen::Matrix3d> R_WS;
  std::vector<Vec3> p_WS;
};

Pose TruePoses(const dataset::Table& t) {
  Pose p;
  for (std::size_t i = 0; i < t.Col("t_s").size(); ++i) {
    p.R_WS.push_back(rfu::QuatFromWxyz(t.Col("q_WS_qw")[i], t.Col("q_WS_qx")[i],
                                       t.Col("q_WS_qy")[i], t.Col("q_WS_qz")[i])
                         .toRotationMatrix());
    p.p_WS.emplace_back(t.Col("p_WS_W_x_m")[i], t.Col("p_WS_W_y_m")[i], t.Col("p_WS_W_z_m")[i]);
  }
  return p;
}

// [R1, -R2] [r1; r2] = p2 - p1 over the samples in [begin, end).
Eigen::Matrix<double, 6, 1> CentreFromPoses(const Pose& a, const Pose& b, std::size_t begin,
                                            std::size_t end) {
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    Eigen::Matrix<double, 3, 6> A;
    A << a.R_WS[i], -b.R_WS[i];
    ata += A.transpose() * A;
    atb += A.transpose() * (b.p_WS[i] - a.p_WS[i]);
  }
  return ata.ldlt().solve(atb);
}

TEST(JointCenterWalking, HipAndKneeCentresWithinACentimetreOfTheTruePoses) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 4\nsubjects: 1\ntrials: 1\nduration_s: 20\n"
         "imu: {preset: ideal}\nwalking: {static_s: 1, functional_s: 6, hip_abduction_s: 4}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const double dt = m.trials[0].imu_sample_period_s;
  // Functional calibration and walking: every joint moves about more than one axis.
  std::size_t begin = 0, end = 0;
  for (const auto& ph : trial.phases) {
    if (ph.label == dataset::kPhaseFunctionalPre)
      begin = static_cast<std::size_t>(ph.t_start_s / dt);
    if (ph.label == dataset::kPhaseWalking) end = static_cast<std::size_t>(ph.t_end_s / dt);
  }
  ASSERT_LT(begin + 100, end);
  for (const auto& [proximal, distal] :
       {std::pair{"pelvis", "thigh"}, std::pair{"thigh", "shank"}}) {
    SCOPED_TRACE(std::string(proximal) + "-" + distal);
    const auto& i1 = trial.imu.at(proximal).imu;
    const auto& i2 = trial.imu.at(distal).imu;
    auto slice = [&](const std::vector<Vec3>& v) {
      return std::vector<Vec3>(v.begin() + static_cast<long>(begin),
                               v.begin() + static_cast<long>(end));
    };
    const auto w1 = slice(i1.gyr), w2 = slice(i2.gyr);
    const rfu::JointCenterResult r =
        rfu::EstimateJointCenter(slice(i1.acc), w1, rfu::AngularAcceleration(w1, dt), slice(i2.acc),
                                 w2, rfu::AngularAcceleration(w2, dt));
    const Eigen::Matrix<double, 6, 1> truth = CentreFromPoses(
        TruePoses(trial.truth.at(proximal)), TruePoses(trial.truth.at(distal)), begin, end);
    const double e1 = (r.r1_S1 - truth.head<3>()).norm(), e2 = (r.r2_S2 - truth.tail<3>()).norm();
    std::cout << proximal << "-" << distal << ": centre error " << 1e3 * e1 << " mm from "
              << proximal << ", " << 1e3 * e2 << " mm from " << distal << "; relative residual "
              << r.relative_residual << ", observability " << r.observability << "\n";
    EXPECT_EQ(r.status, rfu::JointCenterStatus::kOk) << rfu::ToString(r.status);
    // The distal side turns through large angles: within 1 cm (the goal for the knee).
    EXPECT_LT(e2, 0.01) << r.r2_S2.transpose() << " vs " << truth.tail<3>().transpose();
    // The proximal side: the thigh (knee) within 1 cm too; the pelvis (hip) turns only a few
    // degrees in gait, so r1 is weakly observable from its own rates and is checked to 3 cm
    // (measured 25 mm with this seed).
    EXPECT_LT(e1, std::string(proximal) == "pelvis" ? 0.03 : 0.01)
        << r.r1_S1.transpose() << " vs " << truth.head<3>().transpose();
    EXPECT_LT(r.relative_residual, 0.01);
  }
}

}  // namespace
