// kind: rig. Independent answers: MuJoCo's own finite differences of the motion
// (mj_differentiatePos) for the joint velocities, finite differences of the simulated site poses
// for the gyroscope and accelerometer signals, MuJoCo's gyro/accelerometer sensors for the
// sensorless signal path, the gimbal kind's analytic motion for the gimbal expressed as a rig, and
// the motion file's own joint values for the truth angles.

#include "simgen/kinds/rig.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/generate.h"
#include "simgen/motion/bvh.h"
#include "simgen/motion/rig_motion.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

// Every joint type, sites with and without sensors (s_b1 and s_b1_sensed coincide).
constexpr const char* kModel = R"(<mujoco model="rig_test">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="root" pos="0.1 0.2 1.0" quat="0.9 0.1 0.3 0.2">
      <joint name="root" type="free"/>
      <geom type="sphere" size="0.05"/>
      <site name="s_root" pos="0.05 -0.02 0.03" euler="0.3 -0.2 0.5"/>
      <body name="b1" pos="0 0 -0.2">
        <joint name="ball" type="ball"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03"/>
        <site name="s_b1" pos="0.03 0.01 -0.15" euler="1 0.2 -0.4"/>
        <site name="s_b1_sensed" pos="0.03 0.01 -0.15" euler="1 0.2 -0.4"/>
        <body name="b2" pos="0 0 -0.3">
          <joint name="hinge" type="hinge" axis="0.2 1 0.1"/>
          <joint name="slide" type="slide" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.02"/>
          <site name="s_b2" pos="-0.02 0.04 -0.1" euler="-0.5 0.3 0.9"/>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <gyro site="s_b1_sensed"/>
    <accelerometer site="s_b1_sensed"/>
  </sensor>
</mujoco>
)";

constexpr double kKnotStep = 0.005;  // 200 Hz motion rows

// Smooth closed-form motion of every joint, sampled into a CSV.
void WriteMotion(const fs::path& file, double duration_s) {
  dataset::CsvWriter w(
      file, {"t_s", "root_x_m", "root_y_m", "root_z_m", "root_qw", "root_qx", "root_qy", "root_qz",
             "ball_qw", "ball_qx", "ball_qy", "ball_qz", "hinge_deg", "slide_m"});
  const auto n = static_cast<int>(std::lround(duration_s / kKnotStep));
  for (int i = 0; i <= n; ++i) {
    const double t = i * kKnotStep;
    const Quat qr = rfu::QuatFromRotationVector(
        Vec3(0.3 * std::sin(0.7 * t), 0.2 * std::cos(1.1 * t), 0.5 * std::sin(0.5 * t) + 0.3));
    const Quat qb = rfu::QuatFromRotationVector(
        Vec3(0.8 * std::sin(1.3 * t), 0.6 * std::sin(0.9 * t + 1), 0.4 * std::cos(0.6 * t)));
    // Components stored with a sign flip on every other row: one rotation, and the reader must
    // cope.
    const double s = i % 2 ? -1.0 : 1.0;
    w.Row({t, 0.1 + 0.05 * std::sin(1.3 * t), 0.2 + 0.04 * std::cos(0.9 * t),
           1.0 + 0.02 * std::sin(2 * t), qr.w(), qr.x(), qr.y(), qr.z(), s * qb.w(), s * qb.x(),
           s * qb.y(), s * qb.z(), 40 * std::sin(1.5 * t), 0.05 * std::sin(t)});
  }
  w.Close();
}

class RigMotionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rfutest::WriteFile(dir_ / "m.xml", kModel);
    WriteMotion(dir_ / "motion.csv", 4.0);
    model_ = simgen::LoadModel(dir_ / "m.xml");
  }
  rfutest::TempDir dir_;
  simgen::MjModelPtr model_;
};

TEST_F(RigMotionTest, JointVelocitiesAndAccelerationsAreMuJoCosFiniteDifferences) {
  const mjModel* m = model_.get();
  const simgen::RigMotion motion(dir_ / "motion.csv", m, dir_ / "m.xml");
  EXPECT_EQ(motion.driven_joints().size(), 4u);
  ASSERT_EQ(m->nq, 7 + 4 + 1 + 1);
  ASSERT_EQ(m->nv, 6 + 3 + 1 + 1);
  const auto nq = static_cast<std::size_t>(m->nq), nv = static_cast<std::size_t>(m->nv);
  std::vector<double> q(nq), qd(nv), qdd(nv), qa(nq), qb(nq), va(nv), vb(nv), tmp(nv), fd(nv);
  constexpr double h = 1e-6;
  for (int k = 0; k < 40; ++k) {
    const double t =
        0.5 + (k * 73 % 600) * kKnotStep + 0.5 * kKnotStep;  // mid-interval: no knot in the stencil
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    motion.Eval(t - h, qa.data(), va.data(), tmp.data());
    motion.Eval(t + h, qb.data(), vb.data(), tmp.data());
    mj_differentiatePos(m, fd.data(), 2 * h, qa.data(), qb.data());
    for (std::size_t i = 0; i < nv; ++i) {
      EXPECT_NEAR(qd[i], fd[i], 1e-6) << "qvel[" << i << "] at t = " << t;
      EXPECT_NEAR(qdd[i], (vb[i] - va[i]) / (2 * h), 1e-4) << "qacc[" << i << "] at t = " << t;
    }
  }
}

TEST_F(RigMotionTest, RowsAreReproducedAndQuaternionSignsDoNotMatter) {
  const mjModel* m = model_.get();
  const simgen::RigMotion motion(dir_ / "motion.csv", m, dir_ / "m.xml");
  std::vector<double> q(static_cast<std::size_t>(m->nq)), qd(static_cast<std::size_t>(m->nv)),
      qdd(qd.size());
  for (const int i : {0, 1, 17, 400, 800}) {
    const double t = i * kKnotStep;
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    const Quat qb = rfu::QuatFromRotationVector(
        Vec3(0.8 * std::sin(1.3 * t), 0.6 * std::sin(0.9 * t + 1), 0.4 * std::cos(0.6 * t)));
    EXPECT_LT(rfu::AngleBetween(rfu::QuatFromWxyz(q[7], q[8], q[9], q[10]), qb), 1e-12) << t;
    EXPECT_NEAR(q[11], rfu::DegToRad(40 * std::sin(1.5 * t)), 1e-13);
    EXPECT_NEAR(q[12], 0.05 * std::sin(t), 1e-15);
    EXPECT_NEAR(q[2], 1.0 + 0.02 * std::sin(2 * t), 1e-15);
  }
}

TEST_F(RigMotionTest, SiteSignalsAreFiniteDifferencesOfTheSitePoseAndMatchMuJoCosSensors) {
  const mjModel* m = model_.get();
  const simgen::RigMotion motion(dir_ / "motion.csv", m, dir_ / "m.xml");
  simgen::KinematicSensors ks(m, dir_ / "m.xml", {"s_root", "s_b1", "s_b2", "s_b1_sensed"});
  std::vector<double> q(static_cast<std::size_t>(m->nq)), qd(static_cast<std::size_t>(m->nv)),
      qdd(qd.size());
  auto at = [&](double t, std::size_t site) {
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    ks.Evaluate(q.data(), qd.data(), qdd.data());
    return ks.Site(site);
  };
  const simgen::MjDataPtr full(mj_makeData(m));
  const int sensed_id = mj_name2id(m, mjOBJ_SITE, "s_b1_sensed");
  ASSERT_GE(sensed_id, 0);
  constexpr double h_rot = 1e-6, h_pos = 1e-4;
  const Vec3 g_W(0, 0, -9.81);
  for (int k = 0; k < 30; ++k) {
    const double t = 0.5 + (k * 37 % 600) * kKnotStep + 0.5 * kKnotStep;
    for (std::size_t i = 0; i < 3; ++i) {
      const simgen::SiteState s = at(t, i);
      const Quat qa = at(t - h_rot, i).q_WS, qb = at(t + h_rot, i).q_WS;
      const Vec3 gyr_fd = rfu::RotationVector(qa.conjugate() * qb) / (2 * h_rot);
      EXPECT_TRUE(rfutest::VecNear(s.gyr, gyr_fd, 1e-6)) << "site " << i << " t " << t;
      const Vec3 pa = at(t - h_pos, i).p_WS_W, pb = at(t + h_pos, i).p_WS_W;
      const Vec3 acc_W = (pb - 2 * s.p_WS_W + pa) / (h_pos * h_pos);
      EXPECT_TRUE(rfutest::VecNear(s.acc, s.q_WS.conjugate() * (acc_W - g_W), 2e-4))
          << "site " << i << " t " << t;
    }
    // The sensed site's signals are MuJoCo's own gyro and accelerometer readings, with free, ball,
    // hinge and slide joints in the chain (a full mjData, MuJoCo's sensor stages).
    const simgen::SiteState sensed = at(t, 3);
    mjData* d = full.get();
    std::copy(q.begin(), q.end(), d->qpos);
    std::copy(qd.begin(), qd.end(), d->qvel);
    std::copy(qdd.begin(), qdd.end(), d->qacc);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_sensorVel(m, d);
    mj_sensorAcc(m, d);
    int read = 0;
    for (int sn = 0; sn < m->nsensor; ++sn) {
      if (m->sensor_objtype[sn] != mjOBJ_SITE || m->sensor_objid[sn] != sensed_id) continue;
      const bool gyro = m->sensor_type[sn] == mjSENS_GYRO;
      ASSERT_TRUE(gyro || m->sensor_type[sn] == mjSENS_ACCELEROMETER) << "sensor " << sn;
      const double* v = d->sensordata + m->sensor_adr[sn];
      EXPECT_TRUE(rfutest::VecNear(gyro ? sensed.gyr : sensed.acc, Vec3(v[0], v[1], v[2]), 1e-12))
          << (gyro ? "gyro" : "accelerometer") << " t " << t;
      ++read;
    }
    EXPECT_EQ(read, 2);
    // And the site it coincides with reads the same.
    const simgen::SiteState twin = at(t, 1);
    EXPECT_TRUE(rfutest::VecNear(twin.gyr, sensed.gyr, 1e-12));
    EXPECT_TRUE(rfutest::VecNear(twin.acc, sensed.acc, 1e-12));
  }
}

TEST_F(RigMotionTest, BadMotionFilesNameTheFileLineAndColumn) {
  const mjModel* m = model_.get();
  auto expect_error = [&](const std::string& csv, const std::vector<std::string>& parts) {
    rfutest::WriteFile(dir_ / "bad.csv", csv);
    try {
      simgen::RigMotion motion(dir_ / "bad.csv", m, dir_ / "m.xml");
      ADD_FAILURE() << "accepted: " << csv;
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_NE(what.find("bad.csv"), std::string::npos) << what;
      for (const auto& p : parts)
        EXPECT_NE(what.find(p), std::string::npos) << what << " lacks " << p;
    }
  };
  expect_error("t_s,bogus_deg\n0,1\n1,2\n", {"bogus_deg", "names no joint", "hinge (hinge)"});
  expect_error("t_s,hinge_deg\n0,1\n0.5,2\n0.5,3\n", {"t_s", "0.5"});
  expect_error("t_s,ball_qw,ball_qx,ball_qy\n0,1,0,0\n1,1,0,0\n", {"ball_qz"});
  expect_error("t_s,hinge_deg,hinge_deg_s\n0,1,0\n1,2,0\n", {"hinge_deg_s2"});
  expect_error("t_s,hinge_deg\n0,1\n", {"at least 2"});
  expect_error("t_s,ball_qw,ball_qx,ball_qy,ball_qz\n0,1,0,0,0\n1,0,0,0,0\n",
               {":3:", "zero quaternion"});
}

TEST(JointsBetween, CountsTheDegreesOfFreedomOfTheChain) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "m.xml", kModel);
  const simgen::MjModelPtr model = simgen::LoadModel(dir / "m.xml");
  const mjModel* m = model.get();
  const int root = mj_name2id(m, mjOBJ_BODY, "root"), b1 = mj_name2id(m, mjOBJ_BODY, "b1"),
            b2 = mj_name2id(m, mjOBJ_BODY, "b2");
  const simgen::JointPath ball = simgen::JointsBetween(m, root, b1);
  EXPECT_TRUE(ball.connected);
  EXPECT_EQ(ball.dofs, 3);
  EXPECT_FALSE(ball.hinge);
  const simgen::JointPath two = simgen::JointsBetween(m, b1, b2);  // hinge + slide
  EXPECT_EQ(two.dofs, 2);
  EXPECT_FALSE(two.hinge);
  EXPECT_FALSE(simgen::JointsBetween(m, b2, b1).connected);
  EXPECT_EQ(simgen::JointsBetween(m, root, b2).dofs, 5);
}

// ---------------------------------------------------------------------------------------------------------
// The gimbal as a rig

TEST(Rig, GimbalExpressedAsARigGivesTheGimbalKindsTruthSignals) {
  rfutest::TempDir dir;
  const std::string model = (fs::path(rfulab::kModelsDir) / "gimbal.xml").string();
  rfutest::WriteFile(dir / "g.yaml",
                     "kind: gimbal\nseed: 11\ntrials: 1\nduration_s: 12\nimu: {preset: "
                     "ideal}\nanalysis: {subset_s: 10}\n");
  const simgen::Scenario gimbal = simgen::LoadScenario(dir / "g.yaml");
  simgen::GenerateDataset(gimbal, dir / "gimbal");
  // The gimbal's own motion, written at the IMU instants with its exact derivatives.
  const std::uint64_t trial_seed = simgen::DeriveSeed(gimbal.seed, "trial01");
  const simgen::ManualMotion j[3] = {
      simgen::ManualMotion(gimbal.As<simgen::GimbalSpec>().motion.j1, gimbal.duration_s,
                           simgen::DeriveSeed(trial_seed, "motion/j1")),
      simgen::ManualMotion(gimbal.As<simgen::GimbalSpec>().motion.j2, gimbal.duration_s,
                           simgen::DeriveSeed(trial_seed, "motion/j2")),
      simgen::ManualMotion(gimbal.As<simgen::GimbalSpec>().motion.j3, gimbal.duration_s,
                           simgen::DeriveSeed(trial_seed, "motion/j3"))};
  {
    dataset::CsvWriter w(dir / "gimbal_motion.csv",
                         {"t_s", "j1_deg", "j1_deg_s", "j1_deg_s2", "j2_deg", "j2_deg_s",
                          "j2_deg_s2", "j3_deg", "j3_deg_s", "j3_deg_s2"});
    const double period = gimbal.imu.sample_period_ms * 1e-3;
    for (int n = 0; n * period < gimbal.duration_s + period; ++n) {
      const double t = static_cast<double>(n) * period;
      std::vector<double> row = {t};
      for (const auto& jk : j) {
        const simgen::Kin1 k = jk.Eval(t);
        row.insert(row.end(), {rfu::RadToDeg(k.q), rfu::RadToDeg(k.qd), rfu::RadToDeg(k.qdd)});
      }
      w.Row(row);
    }
    w.Close();
  }
  rfutest::WriteFile(
      dir / "r.yaml",
      fmt::format("kind: rig\nmodel: {}\nseed: 11\ntrials: 1\nduration_s: 12\n"
                  "imu: {{preset: ideal}}\nmotion: {{file: gimbal_motion.csv}}\n"
                  "imus:\n  - {{name: imu1, site: imu1}}\n  - {{name: imu2, site: imu2}}\n"
                  "  - {{name: imu3, site: imu3}}\n  - {{name: imu4, site: imu4}}\n",
                  model));
  simgen::GenerateDataset(simgen::LoadScenario(dir / "r.yaml"), dir / "rig");
  const std::vector<std::string> cols = dataset::TruthColumns();
  double worst = 0.0;
  for (const char* imu : {"imu1", "imu2", "imu3", "imu4"}) {
    const std::string f = fmt::format("trials/trial01/truth_{}.csv", imu);
    const dataset::Table a = dataset::ReadTable(dir / "gimbal" / f),
                         b = dataset::ReadTable(dir / "rig" / f);
    ASSERT_EQ(a.rows(), b.rows());
    ASSERT_EQ(a.columns, b.columns);
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      for (std::size_t r = 0; r < a.rows(); ++r) {
        const double d = std::abs(a.values[c][r] - b.values[c][r]);
        worst = std::max(worst, d);
        ASSERT_LE(d, 1e-9) << imu << " " << a.columns[c] << " row " << r;
      }
    }
  }
  EXPECT_GT(worst, 0.0);  // the two paths are not the same code: rounding differs somewhere
}

// ---------------------------------------------------------------------------------------------------------
// The shipped arm

fs::path ShippedScenarios() {
  return fs::path(rfulab::kModelsDir).parent_path() / "simgen" / "scenarios";
}

TEST(Rig, ShippedArmTruthAnglesAreTheMotionFilesJointValues) {
  rfutest::TempDir dir;
  simgen::Scenario sc = simgen::LoadScenario(ShippedScenarios() / "arm_rig.yaml");
  sc.trials = 1;
  sc.duration_s = 10.0;
  simgen::GenerateDataset(sc, dir / "d");
  const dataset::Table a = dataset::ReadTable(dir / "d/trials/trial01/angles.csv");
  const dataset::Table m = dataset::ReadTable(ShippedScenarios() / "arm_motion.csv", [] {
    dataset::TableRules r;
    r.check_units = false;
    return r;
  }());
  // The IMU period (10 ms) equals the motion's, so the rows coincide; the wrist pair's YZX sequence
  // is the model's own order below the elbow (pronation, flexion, deviation).
  ASSERT_LE(a.rows(), m.rows());
  for (std::size_t r = 0; r < a.rows(); ++r) {
    ASSERT_NEAR(a.Col("t_s")[r], m.Col("t_s")[r], 1e-12);
    EXPECT_NEAR(a.Col("elbow_flexion_deg")[r], m.Col("elbow_flexion_deg")[r], 1e-9);
    EXPECT_NEAR(a.Col("elbow_adduction_deg")[r], 0.0, 1e-9);
    EXPECT_NEAR(a.Col("wrist_pronation_deg")[r], m.Col("forearm_pronation_deg")[r], 1e-9);
    EXPECT_NEAR(a.Col("wrist_flexion_deg")[r], m.Col("wrist_flexion_deg")[r], 1e-9);
    EXPECT_NEAR(a.Col("wrist_deviation_deg")[r], m.Col("wrist_deviation_deg")[r], 1e-9);
  }
  const dataset::Manifest man = dataset::ReadManifest(dir / "d");
  const auto& pairs = man.json.at("pairs");
  EXPECT_FALSE(pairs[0].at("hinge").get<bool>());  // shoulder: a ball
  EXPECT_TRUE(pairs[1].at("hinge").get<bool>());   // elbow
  EXPECT_FALSE(pairs[2].at("hinge").get<bool>());  // wrist: three hinges
}

// ---------------------------------------------------------------------------------------------------------
// Bad rig scenarios: one line naming the file, field and value.

void ExpectScenarioError(const fs::path& file, const std::vector<std::string>& parts) {
  try {
    simgen::LoadScenario(file);
    ADD_FAILURE() << "accepted " << file;
  } catch (const simgen::ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos);
    for (const auto& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << what << "\n lacks: " << p;
  }
}

TEST(RigScenario, BadInputNamesTheFileFieldAndValue) {
  rfutest::TempDir dir;
  const std::string model = (fs::path(rfulab::kModelsDir) / "arm.xml").string();
  const std::string motion = (ShippedScenarios() / "arm_motion.csv").string();
  const std::string base =
      fmt::format("kind: rig\nmodel: {}\nmotion: {{file: {}}}\n", model, motion);
  const std::string imus =
      "imus:\n  - {name: upper, site: imu_upper}\n  - {name: fore, site: imu_fore}\n";
  auto write = [&](const std::string& name, const std::string& text) {
    rfutest::WriteFile(dir / name, text);
    return dir / name;
  };
  ExpectScenarioError(write("a.yaml", base + "imus:\n  - {name: upper, site: imu_upperr}\n"),
                      {"a.yaml", "imus[0].site", "imu_upperr", "no site", "imu_upper"});
  ExpectScenarioError(
      write("b.yaml",
            base + imus + "pairs:\n  - {joint: elbow, proximal: upper, distal: forearm}\n"),
      {"b.yaml", "pairs[0].distal", "forearm", "names no IMU"});
  ExpectScenarioError(
      write("c.yaml",
            base + imus +
                "pairs:\n  - {joint: elbow, proximal: upper, distal: fore, sequence: ZXZ}\n"),
      {"c.yaml", "pairs[0].sequence", "ZXZ"});
  ExpectScenarioError(
      write("d.yaml",
            base + imus +
                "pairs:\n  - {joint: elbow, proximal: upper, distal: fore, signs: [1, 2, 1]}\n"),
      {"d.yaml", "pairs[0].signs[1]", "2"});
  ExpectScenarioError(write("e.yaml", base + imus + "duration_s: 31\n"),
                      {"e.yaml", "duration_s", "31", "motion's length"});
  ExpectScenarioError(
      write("f.yaml", fmt::format("kind: rig\nmotion: {{file: {}}}\n", motion) + imus),
      {"f.yaml", "model", "missing"});
  ExpectScenarioError(write("g.yaml", base + imus + "score_phases: [walking]\n"),
                      {"g.yaml", "score_phases[0]", "walking"});
  ExpectScenarioError(write("h.yaml", base + imus + "encoders: {rate_hz: 100}\n"),
                      {"h.yaml", "encoders"});
  // The calibration protocol (simgen/motion/rig_protocol.h).
  ExpectScenarioError(write("p1.yaml", base + imus + "calibration: {protocol: standrd}\n"),
                      {"p1.yaml", "calibration.protocol", "standrd"});
  ExpectScenarioError(
      write("p2.yaml",
            base + imus + "calibration: {protocol: standard, functional: {elbow: 40}}\n"),
      {"p2.yaml", "calibration.functional.elbow", "names no joint"});
  ExpectScenarioError(
      write("p3.yaml",
            base + imus + "calibration: {protocol: standard, functional: {elbow_flexion: 0}}\n"),
      {"p3.yaml", "calibration.functional.elbow_flexion", "not 0"});
  ExpectScenarioError(write("p4.yaml", base + imus + "calibration: {together: {thorax: 20}}\n"),
                      {"p4.yaml", "calibration.protocol", "need protocol: standard"});
  ExpectScenarioError(
      write("p5.yaml", base + imus +
                           "calibration: {protocol: standard}\n"
                           "phases:\n  - {phase: static_pre, t_start_s: 0, t_end_s: 3}\n"),
      {"p5.yaml", "phases[0].phase", "static_pre", "calibration.protocol"});
  ExpectScenarioError(
      write("p6.yaml", base + imus + "calibration: {protocol: standard, static_s: 0.1}\n"),
      {"p6.yaml", "calibration.static_s", "0.1"});
  ExpectScenarioError(
      write("p7.yaml", base + imus + "calibration: {protocol: standard, frequncy_hz: 1}\n"),
      {"p7.yaml", "calibration.frequncy_hz", "frequency_hz"});
  rfutest::WriteFile(dir / "bad_motion.csv", "t_s,elbow_flexion_deg,elbow_deg\n0,0,0\n1,1,1\n");
  const fs::path bad =
      write("i.yaml",
            fmt::format("kind: rig\nmodel: {}\nmotion: {{file: bad_motion.csv}}\n", model) + imus);
  try {
    simgen::LoadScenario(bad);
    ADD_FAILURE();
  } catch (const simgen::ScenarioError& e) {
    EXPECT_NE(
        std::string(e.what()).find("bad_motion.csv: column 'elbow_deg': names no joint of arm.xml"),
        std::string::npos)
        << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------------
// Rigs built from a BVH file

// A small hierarchy with two channel orders, and frames of smooth, large angles; `frames` rows at
// 100 Hz.
std::string SmallBvh(int frames) {
  std::string s =
      "HIERARCHY\nROOT Root\n{\n  OFFSET 1 2 3\n  CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n"
      "  JOINT A\n  {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT B\n    {\n      OFFSET 0 -30 5\n      CHANNELS 3 Xrotation Yrotation Zrotation\n"
      "      End Site\n      {\n        OFFSET 0 -10 0\n      }\n    }\n  }\n}\n";
  s += fmt::format("MOTION\nFrames: {}\nFrame Time: 0.01\n", frames);
  for (int f = 0; f < frames; ++f) {
    const double t = 0.01 * f;
    const double v[12] = {
        10 * std::sin(t),       90 + 5 * std::cos(2 * t), -20 * t,
        30 * std::sin(0.7 * t), 20 * std::cos(t),         60 * std::sin(0.5 * t),
        40 * std::sin(1.3 * t), -70 * std::sin(t),        25 * std::cos(0.9 * t),
        80 * std::sin(1.1 * t), 15 * std::cos(1.7 * t),   -35 * std::sin(0.6 * t)};
    for (int k = 0; k < 12; ++k) s += fmt::format("{:.9f}{}", v[k], k == 11 ? "\n" : " ");
  }
  return s;
}

const char* kBvhRig =
    "kind: rig\nseed: 3\ntrials: 1\nimu: {preset: ideal, sample_period_ms: 10}\n"
    "motion: {bvh: small.bvh, bvh_length_unit_m: 0.01}\n"
    "imus:\n  - {name: root, segment: Root}\n"
    "  - {name: a, segment: A, offset_m: [0.05, -0.2, 0], q_SB: [0.5, 0.5, 0.5, 0.5]}\n"
    "  - {name: b, segment: B, offset_m: [0, -0.1, 0.03], q_SB: [0.9238795, 0, 0.3826834, 0]}\n"
    "pairs:\n  - {joint: ja, proximal: root, distal: a, sequence: ZXY, axis_names: [z, x, y]}\n"
    "  - {joint: jb, proximal: a, distal: b, sequence: XYZ, axis_names: [x, y, z]}\n";

TEST(BvhRig, ReproducesTheJointRotationsAndTheRootPoseAtItsFrames) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "small.bvh", SmallBvh(301));
  rfutest::WriteFile(dir / "s.yaml", kBvhRig);
  const simgen::Scenario sc = simgen::LoadScenario(dir / "s.yaml");
  EXPECT_NEAR(sc.duration_s, 3.0, 1e-12);
  simgen::GenerateDataset(sc, dir / "d");
  EXPECT_TRUE(fs::exists(dir / "d" / "model.xml"));
  const simgen::Bvh bvh = simgen::ReadBvh(dir / "small.bvh");
  const dataset::Table angles = dataset::ReadTable(dir / "d/trials/trial01/angles.csv");
  const dataset::Table root = dataset::ReadTable(dir / "d/trials/trial01/truth_root.csv");
  ASSERT_EQ(angles.rows(), bvh.frames.size());
  const char* cols[6] = {"ja_z_deg", "ja_x_deg", "ja_y_deg", "jb_x_deg", "jb_y_deg", "jb_z_deg"};
  double worst = 0.0;
  for (std::size_t f = 0; f < bvh.frames.size(); ++f) {
    for (int k = 0; k < 6; ++k) {
      const double d =
          std::abs(angles.Col(cols[k])[f] - bvh.frames[f][6 + static_cast<std::size_t>(k)]);
      worst = std::max(worst, d);
      ASSERT_LT(d, 1e-6) << cols[k] << " frame " << f;
    }
    // The root: W = the BVH frame turned +90 deg about X, lengths in centimetres, offset added.
    const auto& fr = bvh.frames[f];
    const Vec3 p_V = 0.01 * (Vec3(1, 2, 3) + Vec3(fr[0], fr[1], fr[2]));
    const Vec3 p_W = simgen::WorldFromBvh() * p_V;
    EXPECT_NEAR(root.Col("p_WS_W_x_m")[f], p_W.x(), 1e-12);
    EXPECT_NEAR(root.Col("p_WS_W_y_m")[f], p_W.y(), 1e-12);
    EXPECT_NEAR(root.Col("p_WS_W_z_m")[f], p_W.z(), 1e-12);
    const Quat q =
        simgen::WorldFromBvh() * Quat(Eigen::AngleAxisd(rfu::DegToRad(fr[3]), Vec3::UnitZ()) *
                                      Eigen::AngleAxisd(rfu::DegToRad(fr[4]), Vec3::UnitX()) *
                                      Eigen::AngleAxisd(rfu::DegToRad(fr[5]), Vec3::UnitY()));
    const Quat got = rfu::QuatFromWxyz(root.Col("q_WS_qw")[f], root.Col("q_WS_qx")[f],
                                       root.Col("q_WS_qy")[f], root.Col("q_WS_qz")[f]);
    EXPECT_LT(rfu::AngleBetween(got, q), 1e-9) << f;
  }
  EXPECT_LT(worst, 1e-6);
  // The IMUs sit where the scenario put them, with its mountings.
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const auto& mount = m.json.at("subjects")[0].at("mountings").at("b");
  EXPECT_EQ(mount.at("segment"), "B");
  const Quat q_SB = rfu::QuatFromWxyz(mount.at("q_SB")[0], mount.at("q_SB")[1], mount.at("q_SB")[2],
                                      mount.at("q_SB")[3]);
  EXPECT_LT(rfu::AngleBetween(q_SB, rfu::QuatFromWxyz(0.9238795, 0, 0.3826834, 0)), 1e-9);
}

TEST(BvhRig, ShippedLegsAnglesAreTheBvhChannelsWithTheScenariosSigns) {
  rfutest::TempDir dir;
  simgen::Scenario sc = simgen::LoadScenario(ShippedScenarios() / "legs_bvh.yaml");
  sc.trials = 1;
  sc.duration_s = 5.0;
  simgen::GenerateDataset(sc, dir / "d");
  const simgen::Bvh bvh = simgen::ReadBvh(ShippedScenarios() / "legs_walk.bvh");
  const dataset::Table a = dataset::ReadTable(dir / "d/trials/trial01/angles.csv");
  const auto channel = [&](const char* joint, int k, std::size_t f) {
    return bvh.frames[f][bvh.joints[static_cast<std::size_t>(bvh.Find(joint))].first_channel +
                         static_cast<std::size_t>(k)];
  };
  for (std::size_t f = 0; f < a.rows(); ++f) {
    EXPECT_NEAR(a.Col("l_hip_flexion_deg")[f], -channel("LeftUpLeg", 1, f), 1e-6);
    EXPECT_NEAR(a.Col("l_knee_flexion_deg")[f], channel("LeftLeg", 1, f), 1e-6);
    EXPECT_NEAR(a.Col("r_ankle_dorsiflexion_deg")[f], -channel("RightFoot", 1, f), 1e-6);
    EXPECT_NEAR(a.Col("r_hip_adduction_deg")[f], channel("RightUpLeg", 0, f), 1e-6);
    EXPECT_NEAR(a.Col("l_knee_rotation_deg")[f], -channel("LeftLeg", 2, f), 1e-6);
  }
  // Every BVH joint is a ball; the scenario declares the knees hinge-like.
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  for (const auto& p : m.json.at("pairs")) {
    const bool knee = p.at("joint").get<std::string>().find("knee") != std::string::npos;
    EXPECT_EQ(p.at("hinge").get<bool>(), knee) << p.dump();
    EXPECT_EQ(p.at("hinge_from"), knee ? "scenario" : "model");
    EXPECT_EQ(p.at("dofs_between"), 3);
  }
}

TEST(BvhRig, BrokenHierarchiesNameTheFileAndLine) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "s.yaml", kBvhRig);
  const std::string good = SmallBvh(10);
  auto expect = [&](const std::string& bvh, const std::vector<std::string>& parts) {
    rfutest::WriteFile(dir / "small.bvh", bvh);
    ExpectScenarioError(dir / "s.yaml", parts);
  };
  std::string missing_brace = good;
  missing_brace.erase(missing_brace.find("      }\n    }\n"), 8);  // the End Site's closing brace
  expect(missing_brace, {"small.bvh:", "where"});
  std::string unknown = good;
  unknown.replace(unknown.find("JOINT B"), 7, "JOYNT B");
  expect(unknown, {"small.bvh:10:", "JOYNT", "broken hierarchy"});
  std::string channel = good;
  channel.replace(channel.find("Xrotation Yrotation Zrotation"), 9, "Wrotation");
  expect(channel, {"small.bvh:", "Wrotation"});
  std::string frames = good;
  frames.replace(frames.find("Frames: 10"), 10, "Frames: 11");
  expect(frames, {"small.bvh:", "frame 11 of 11"});
  std::string twice = good;
  twice.replace(twice.find("JOINT B"), 7, "JOINT A");
  expect(twice, {"small.bvh:", "'A' appears twice"});
  rfutest::WriteFile(dir / "small.bvh", good);
  std::string yaml = kBvhRig;
  yaml.replace(yaml.find("segment: B,"), 11, "segment: C,");
  rfutest::WriteFile(dir / "t.yaml", yaml);
  ExpectScenarioError(dir / "t.yaml", {"t.yaml", "imus[2].segment", "'C'", "Root, A, B"});
  rfutest::WriteFile(dir / "u.yaml", std::string(kBvhRig) + "model: arm\n");
  ExpectScenarioError(dir / "u.yaml", {"u.yaml", "model", "BVH"});
}

// ---------------------------------------------------------------------------------------------------------
// Rigs driven by an OpenSim .mot through a column map

std::string ArmMot(bool degrees) {
  std::string s = fmt::format(
      "arm\nversion=1\nnRows=401\nnColumns=5\ninDegrees={}\nendheader\n"
      "time\tpelvis_tx\tr_elbow_flex\tpro_sup\twrist_flex\n",
      degrees ? "yes" : "no");
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.5 + 0.01 * i;  // the file's clock starts at 0.5 s
    const double k = degrees ? 1.0 : rfu::kRadPerDeg;
    s += fmt::format("{:.9f}\t{:.9f}\t{:.12f}\t{:.12f}\t{:.12f}\n", t, 0.3 * t,
                     k * (60 + 50 * std::sin(1.1 * t)), k * 40 * std::sin(0.7 * t),
                     k * 20 * std::cos(1.3 * t));
  }
  return s;
}

std::string ArmMotRig(const std::string& extra) {
  return "kind: rig\nmodel: " + (fs::path(rfulab::kModelsDir) / "arm.xml").string() +
         "\ntrials: 1\nimu: {preset: ideal, sample_period_ms: 10}\n"
         "motion:\n  mot: arm.mot\n  columns: {r_elbow_flex: elbow_flexion, pro_sup: "
         "forearm_pronation, "
         "wrist_flex: wrist_flexion}\n  signs: {pro_sup: -1}\n" +
         extra +
         "imus:\n  - {name: upper, site: imu_upper}\n  - {name: fore, site: imu_fore}\n  - {name: "
         "hand, site: imu_hand}\n"
         "pairs:\n  - {joint: elbow, proximal: upper, distal: fore}\n"
         "  - {joint: wrist, proximal: fore, distal: hand, sequence: YZX, axis_names: [pronation, "
         "flexion, deviation]}\n";
}

TEST(MotRig, MappedColumnsDriveTheirJointsInEitherUnitWithTheirSigns) {
  for (const bool degrees : {true, false}) {
    rfutest::TempDir dir;
    rfutest::WriteFile(dir / "arm.mot", ArmMot(degrees));
    rfutest::WriteFile(dir / "s.yaml", ArmMotRig("  ignore: [pelvis_tx]\n"));
    const simgen::Scenario sc = simgen::LoadScenario(dir / "s.yaml");
    EXPECT_NEAR(sc.duration_s, 4.0, 1e-9);
    simgen::GenerateDataset(sc, dir / "d");
    const dataset::Table a = dataset::ReadTable(dir / "d/trials/trial01/angles.csv");
    ASSERT_EQ(a.rows(), 401u);
    for (std::size_t r = 0; r < a.rows(); ++r) {
      const double t = 0.5 + 0.01 * static_cast<double>(r);  // the row's time in the file
      EXPECT_NEAR(a.Col("elbow_flexion_deg")[r], 60 + 50 * std::sin(1.1 * t), 1e-6)
          << degrees << " " << r;
      EXPECT_NEAR(a.Col("wrist_pronation_deg")[r], -40 * std::sin(0.7 * t), 1e-6);
      EXPECT_NEAR(a.Col("wrist_flexion_deg")[r], 20 * std::cos(1.3 * t), 1e-6);
      EXPECT_NEAR(a.Col("wrist_deviation_deg")[r], 0.0, 1e-9);
    }
  }
}

TEST(MotRig, EveryColumnIsMappedOrIgnoredAndMapsToAHingeOrSlide) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "arm.mot", ArmMot(true));
  rfutest::WriteFile(dir / "a.yaml", ArmMotRig(""));
  ExpectScenarioError(dir / "a.yaml",
                      {"a.yaml", "motion.columns", "pelvis_tx", "neither mapped", "motion.ignore"});
  std::string b = ArmMotRig("  ignore: [pelvis_tx]\n");
  b.replace(b.find("wrist_flex: wrist_flexion"), 25, "wrist_flex: wrist_flexon");
  rfutest::WriteFile(dir / "b.yaml", b);
  ExpectScenarioError(dir / "b.yaml",
                      {"b.yaml", "motion.columns.wrist_flex", "wrist_flexon", "no joint"});
  std::string c = ArmMotRig("  ignore: [pelvis_tx]\n");
  c.replace(c.find("wrist_flex: wrist_flexion"), 25, "wrist_flex: shoulder");
  rfutest::WriteFile(dir / "c.yaml", c);
  ExpectScenarioError(dir / "c.yaml",
                      {"c.yaml", "motion.columns.wrist_flex", "shoulder", "hinge or slide"});
  std::string d = ArmMotRig("  ignore: [pelvis_tx]\n");
  d.replace(d.find("pro_sup: forearm_pronation"), 26, "pro_sub: forearm_pronation");
  rfutest::WriteFile(dir / "d.yaml", d);
  ExpectScenarioError(dir / "d.yaml", {"d.yaml", "pro_s"});
}

}  // namespace
