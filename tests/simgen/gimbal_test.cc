// Generating gimbal datasets: determinism, the format on disk, and signals equal to the truth they
// record.

#include "simgen/kinds/gimbal.h"

#include <fstream>
#include <iterator>
#include <sstream>

#include "dataset/dataset.h"
#include "rfu/euler.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

using rfutest::ReadFile;

simgen::Scenario Tiny(const rfutest::TempDir& dir, const std::string& extra = "") {
  const auto p = dir / "tiny.yaml";
  std::ofstream(p) << "name: tiny\nseed: 11\ntrials: 2\nduration_s: 6\nanalysis: {subset_s: 2}\n"
                      "motion:\n  j1: {rest_start_s: 0.5, active_min_s: 2, active_max_s: 3}\n"
                      "  j2: {rest_start_s: 0.5, active_min_s: 2, active_max_s: 3}\n"
                      "  j3: {rest_start_s: 0.5, active_min_s: 2, active_max_s: 3}\n"
                   << extra;
  return simgen::LoadScenario(p);
}

TEST(GimbalGenerate, SameSeedGivesByteIdenticalDatasetsForAnyJobsOtherSeedDiffers) {
  rfutest::TempDir dir;
  auto sc = Tiny(dir);
  simgen::GenerateOptions one, two;
  one.jobs = 1;
  two.jobs = 2;
  simgen::GenerateGimbalDataset(sc, dir / "a", one);
  simgen::GenerateGimbalDataset(sc, dir / "b", two);
  ASSERT_GE(rfutest::Tree(dir / "a").size(),
            2u * 11u + 1u);  // per trial: 4 IMU + 4 truth + angles + encoders + phases
  EXPECT_TRUE(rfutest::SameTree(dir / "a", dir / "b"));
  sc.seed = 12;
  simgen::GenerateGimbalDataset(sc, dir / "c");
  EXPECT_NE(ReadFile(dir / "a/trials/trial01/imu2.csv"),
            ReadFile(dir / "c/trials/trial01/imu2.csv"));
}

TEST(GimbalGenerate, ExistingOutputNeedsOverwriteAndFailuresLeaveNothing) {
  rfutest::TempDir dir;
  const auto sc = Tiny(dir);
  simgen::GenerateGimbalDataset(sc, dir / "a");
  EXPECT_THROW(simgen::GenerateGimbalDataset(sc, dir / "a"), dataset::IoError);
  simgen::GenerateOptions o;
  o.overwrite = true;
  EXPECT_NO_THROW(simgen::GenerateGimbalDataset(sc, dir / "a", o));
  auto broken = sc;
  broken.model = dir / "missing.xml";
  EXPECT_THROW(simgen::GenerateGimbalDataset(broken, dir / "z"), simgen::ModelError);
  EXPECT_FALSE(fs::exists(dir / "z"));
  EXPECT_FALSE(fs::exists(dir / "z.partial"));
}

TEST(GimbalGenerate, IdealSensorsRecordExactlyTheTruthAndTheReaderAcceptsEverything) {
  rfutest::TempDir dir;
  const auto sc = Tiny(dir, "imu: {preset: ideal}\n");
  simgen::GenerateGimbalDataset(sc, dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  EXPECT_EQ(m.model.name, "gimbal");
  ASSERT_EQ(m.trials.size(), 2u);
  ASSERT_EQ(m.imus.size(), 4u);
  EXPECT_EQ(m.json.at("scenario").at("seed"), 11);
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  // 6 s at 13.5 ms: samples at 0, 0.0135, ..., 5.994 -> 445 samples.
  EXPECT_EQ(trial.imu.at("imu3").imu.size(), 445u);
  EXPECT_NEAR(trial.imu.at("imu3").imu.t_s[1], 0.0135, 1e-15);
  for (const auto& name : m.ImuNames()) {
    const auto& imu = trial.imu.at(name).imu;
    const auto& truth = trial.truth.at(name);
    for (std::size_t i = 0; i < imu.size(); i += 17) {
      EXPECT_EQ(imu.gyr[i].x(), truth.Col("gyr_true_x_rad_s")[i]);
      EXPECT_EQ(imu.acc[i].z(), truth.Col("acc_true_z_m_s2")[i]);
      EXPECT_EQ(imu.mag_uT[i].y(), truth.Col("mag_true_y_uT")[i]);
      // The true field in S is the Earth field rotated by the recorded q_WS.
      const rfu::Quat q_WS = rfu::QuatFromWxyz(truth.Col("q_WS_qw")[i], truth.Col("q_WS_qx")[i],
                                               truth.Col("q_WS_qy")[i], truth.Col("q_WS_qz")[i]);
      const rfu::Vec3 m_W =
          50.0 * rfu::Vec3(0, std::cos(rfu::DegToRad(60)), -std::sin(rfu::DegToRad(60)));
      EXPECT_TRUE(rfutest::VecNear(imu.mag_uT[i], q_WS.conjugate() * m_W, 1e-9));
    }
  }
  // Phases: rest, then manual motion, covering the trial.
  ASSERT_EQ(trial.phases.size(), 2u);
  EXPECT_EQ(trial.phases[0].label, "rest");
  EXPECT_EQ(trial.phases[1].t_end_s, 6.0);
}

TEST(GimbalGenerate, EncodersAreQuantisedHingeAnglesAt500Hz) {
  rfutest::TempDir dir;
  const auto sc = Tiny(dir);
  simgen::GenerateGimbalDataset(sc, dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[1]);
  const auto& t = trial.encoders.Col("t_s");
  EXPECT_EQ(t.size(), 3001u);  // 6 s at 500 Hz, both ends
  EXPECT_NEAR(t[1], 0.002, 1e-15);
  const double lsb = 360.0 / 16384.0;
  // Encoder samples coinciding with IMU samples (every 54 ms = 4 IMU periods = 27 encoder periods)
  // read the true angle within half an LSB.
  const auto& ta = trial.angles.Col("t_s");
  const auto& j2_true = trial.angles.Col("j2_deg");
  const auto& j2_enc = trial.encoders.Col("j2_deg");
  double max_true = 0;
  for (std::size_t i = 0; i < ta.size(); i += 4) {
    const std::size_t e = static_cast<std::size_t>(std::lround(ta[i] / 0.002));
    ASSERT_NEAR(t[e], ta[i], 1e-12);
    EXPECT_LE(std::abs(j2_enc[e] - j2_true[i]), lsb / 2 + 1e-12);
    EXPECT_NEAR(std::remainder(j2_enc[e] / lsb, 1.0), 0.0, 1e-6);  // on the LSB grid
    max_true = std::max(max_true, std::abs(j2_true[i]));
  }
  EXPECT_GT(max_true, 5.0);  // the hinge did move
}

TEST(GimbalGenerate, ManifestRecordsGeometryUnitsConventionsAndDevices) {
  rfutest::TempDir dir;
  simgen::GenerateGimbalDataset(Tiny(dir), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto& g = m.json.at("gimbal");
  // Eq. 3 as a quaternion: R_S3S2 = [[0,1,0],[0,0,1],[1,0,0]] is a rotation by 120 deg about
  // (-1,-1,-1)/sqrt3, i.e. q = [0.5, -0.5, -0.5, -0.5] up to sign.
  const auto& q = g.at("q_S3S2_null");
  EXPECT_TRUE(rfutest::SameRotation(rfu::QuatFromWxyz(q[0], q[1], q[2], q[3]),
                                    rfu::QuatFromWxyz(0.5, -0.5, -0.5, -0.5), 1e-12));
  EXPECT_NEAR(g.at("j2_S3")[1].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(m.json.at("units").at("magnetic_field"), "uT");
  EXPECT_EQ(m.json.at("trials")[0].at("devices").at("imu2").at("gyr_bias0_rad_s").size(), 3u);
  EXPECT_EQ(m.json.at("trials")[0].at("devices").at("imu2").at("acc_matrix").size(), 3u);
  EXPECT_TRUE(m.json.at("conventions").contains("quaternion"));
}

}  // namespace
