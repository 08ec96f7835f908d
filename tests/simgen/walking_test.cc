// Walking: the hinge angles are exactly the ISB joint angles, the signals are the derivatives of
// the poses, the motion looks like gait, the population and protocol are the paper's, and a user's
// .mot file drives it.

#include "simgen/kinds/walking.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "dataset/dataset.h"
#include "rfu/euler.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;
using ::testing::ElementsAre;

const fs::path kModel = fs::path(rfulab::kModelsDir) / "lower_limb.xml";
constexpr std::size_t kN = simgen::kLimbDofs.size();

simgen::Scenario Quick(const rfutest::TempDir& dir, const std::string& extra = "",
                       const std::string& walking_extra = "") {
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 4\nsubjects: 2\ntrials: 1\nduration_s: 12\n"
         "field: {preset: plates_treadmill}\n"
         "walking: {static_s: 2, functional_s: 6, hip_abduction_s: 5, transition_s: 1"
      << walking_extra << "}\n"
      << extra;
  return simgen::LoadScenario(dir / "w.yaml");
}

class WalkingModel : public ::testing::Test {
 protected:
  WalkingModel()
      : model_(simgen::LoadModel(kModel)),
        ks_(model_.get(), kModel, {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"}),
        layout_(simgen::LimbQposLayout(model_.get(), kModel)) {
    // kLimbDofs is the model's joint order, one qpos per joint, with the knee's slide after the
    // knee's three hinges.
    for (std::size_t d = 0; d < kN; ++d) {
      const int j = mj_name2id(model_.get(), mjOBJ_JOINT, simgen::kLimbDofs[d]);
      EXPECT_EQ(model_->jnt_qposadr[j], static_cast<int>(d < 12 ? d : d + 1));
      EXPECT_EQ(layout_.adr[d], model_->jnt_qposadr[j]);
    }
    EXPECT_EQ(layout_.knee_ap, 12);
    EXPECT_EQ(model_->nq, static_cast<int>(kN) + 1);
  }
  // Evaluates the sensors at the limb's state (kLimbDofs order), the knee's slide at 0.
  void Evaluate(const std::array<double, kN>& q, const std::array<double, kN>& qd,
                const std::array<double, kN>& qdd) {
    const auto nq = static_cast<std::size_t>(model_->nq);
    std::vector<double> mq(nq, 0.0), mqd(nq, 0.0), mqdd(nq, 0.0);
    layout_.Scatter(q.data(), 0.0, mq.data());
    layout_.Scatter(qd.data(), 0.0, mqd.data());
    layout_.Scatter(qdd.data(), 0.0, mqdd.data());
    ks_.Evaluate(mq.data(), mqd.data(), mqdd.data());
  }
  Quat BodyQuat(const char* name) {
    const int b = mj_name2id(model_.get(), mjOBJ_BODY, name);
    const double* q = ks_.data()->xquat + 4 * b;
    return Quat(q[0], q[1], q[2], q[3]);
  }
  simgen::MjModelPtr model_;
  simgen::KinematicSensors ks_;
  simgen::LimbLayout layout_;
};

TEST_F(WalkingModel, NullPoseHasIsbSegmentFramesFacingPlusX) {
  std::array<double, kN> z{};
  Evaluate(z, z, z);
  // Segment X anterior = +x_W (walking direction), Y superior = +z_W, Z right = -y_W.
  const rfu::Mat3 R = BodyQuat("thigh").toRotationMatrix();
  EXPECT_TRUE(rfutest::VecNear(R.col(0), Vec3::UnitX(), 1e-12));
  EXPECT_TRUE(rfutest::VecNear(R.col(1), Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE(rfutest::VecNear(R.col(2), -Vec3::UnitY(), 1e-12));
  // Standing IMUs read +g along their "up" axis: thigh and shank x_S point down (-9.81), foot z_S
  // up.
  EXPECT_NEAR(ks_.Site(1).acc.x(), -9.81, 1e-9);
  EXPECT_NEAR(ks_.Site(3).acc.z(), 9.81, 1e-9);
}

TEST_F(WalkingModel, HingeAnglesAreExactlyTheIsbJointAngles) {
  simgen::WalkingParams p;
  const auto subjects = simgen::MakePopulation(1, p, 3);
  const simgen::WalkingMotion motion(subjects[0], p, 30, 5);
  for (const double t : {33.0, 40.1, 47.77, 52.3}) {  // inside the walking phase
    std::array<double, kN> q{}, qd{}, qdd{};
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    Evaluate(q, qd, qdd);
    const struct {
      rfu::Joint joint;
      const char *prox, *dist;
      std::size_t first;
    } joints[] = {{rfu::Joint::kHip, "pelvis", "thigh", 6},
                  {rfu::Joint::kKnee, "thigh", "shank", 9},
                  {rfu::Joint::kAnkle, "shank", "foot", 12}};
    for (const auto& j : joints) {
      const Quat q_BpBd = BodyQuat(j.prox).conjugate() * BodyQuat(j.dist);
      const rfu::JointAngles a = rfu::JointAnglesFromQuat(j.joint, q_BpBd);
      const double sign = j.joint == rfu::Joint::kKnee ? -1.0 : 1.0;  // knee qpos = -flexion
      EXPECT_NEAR(a.flexion_rad, sign * q[j.first], 1e-9) << t;
      EXPECT_NEAR(a.adduction_rad, q[j.first + 1], 1e-9) << t;
      EXPECT_NEAR(a.rotation_rad, q[j.first + 2], 1e-9) << t;
    }
  }
}

// Central differences, h = 1e-4 s: truncation ~ h^2 |jerk| and rounding ~ eps |p| / h^2 stay below
// these.
TEST_F(WalkingModel, GyroAndAccelerometerMatchFiniteDifferencesOfPoses) {
  simgen::WalkingParams p;
  p.mode = "overground";
  const auto subjects = simgen::MakePopulation(1, p, 8);
  const simgen::WalkingMotion motion(subjects[0], p, 20, 9);
  constexpr double h = 1e-4, kGyroTol = 1e-5, kAccTol = 2e-3;
  auto at = [&](double t) {
    std::array<double, kN> q{}, qd{}, qdd{};
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    Evaluate(q, qd, qdd);
  };
  // Calibration movements, gait initiation and steady walking.
  for (const double t : {7.3, 9.9, 24.0, 33.5, 39.2, 47.1}) {
    for (std::size_t i = 0; i < 4; ++i) {
      at(t - h);
      const auto a = ks_.Site(i);
      at(t + h);
      const auto b = ks_.Site(i);
      at(t);
      const auto c = ks_.Site(i);
      const Vec3 w = rfu::RotationVector(a.q_WS.conjugate() * b.q_WS) / (2 * h);
      EXPECT_TRUE(rfutest::VecNear(c.gyr, w, kGyroTol)) << "site " << i << " t " << t;
      const Vec3 acc_W = (b.p_WS_W - 2 * c.p_WS_W + a.p_WS_W) / (h * h);
      EXPECT_TRUE(
          rfutest::VecNear(c.acc, c.q_WS.conjugate() * (acc_W - Vec3(0, 0, -9.81)), kAccTol))
          << "site " << i << " t " << t;
    }
  }
}

TEST(Walking, PopulationMatchesThePaper) {
  simgen::WalkingParams p;
  const auto s = simgen::MakePopulation(10, p, 1);
  ASSERT_EQ(s.size(), 10u);
  int males = 0;
  for (const auto& x : s) {
    males += x.sex == "male";
    EXPECT_GE(x.age_years, 20);
    EXPECT_LE(x.age_years, 30);
    EXPECT_GE(x.height_m, 1.55);
    EXPECT_LE(x.height_m, 1.84);
    EXPECT_GE(x.mass_kg, 50.0);
    EXPECT_LE(x.mass_kg, 90.0);
    for (const auto& q : x.misalignment) {
      EXPECT_GE(rfu::RadToDeg(rfu::RotationAngle(q)), 3.0 - 1e-9);
      EXPECT_LE(rfu::RadToDeg(rfu::RotationAngle(q)), 15.0 + 1e-9);
    }
  }
  EXPECT_EQ(males, 7);
  EXPECT_EQ(simgen::MakePopulation(10, p, 1)[4].height_m, s[4].height_m);  // seeded
}

TEST(Walking, GeneratedDatasetLooksLikeGaitAndFollowsTheProtocol) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Quick(dir), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  ASSERT_EQ(m.trials.size(), 2u);
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  std::vector<std::string> labels;
  for (const auto& p : trial.phases) labels.push_back(p.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"static_pre", "functional_pre", "hip_abduction_pre",
                                              "walking", "static_post", "functional_post",
                                              "hip_abduction_post"}));
  const auto& walk = trial.phases[3];
  const auto& t = trial.angles.Col("t_s");
  auto range = [&](const std::string& col, double a, double b) {
    double lo = 1e9, hi = -1e9;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] < a || t[i] > b) continue;
      lo = std::min(lo, trial.angles.Col(col)[i]);
      hi = std::max(hi, trial.angles.Col(col)[i]);
    }
    return std::pair{lo, hi};
  };
  const double a = walk.t_start_s + 3, b = walk.t_end_s - 3;  // steady walking
  const auto hip = range("hip_flexion_deg", a, b), knee = range("knee_flexion_deg", a, b),
             ankle = range("ankle_flexion_deg", a, b);
  // Normal gait (docs/simulation_design.md, "Normal gait ranges"): hip ROM ~40 deg, knee ~0-60 deg,
  // ankle ~-20..+12 deg.
  EXPECT_NEAR(hip.second - hip.first, 40, 10);
  EXPECT_GT(knee.second, 45);
  EXPECT_LT(knee.first, 15);
  EXPECT_NEAR(ankle.second - ankle.first, 22, 10);
  // Shank gyro peak (norm) roughly 300-400 deg/s and |acc| roughly 4-20 m/s^2 during walking.
  const auto& shank = trial.imu.at("shank").imu;
  double peak = 0, acc_lo = 1e9, acc_hi = 0;
  for (std::size_t i = 0; i < shank.size(); ++i) {
    if (shank.t_s[i] < a || shank.t_s[i] > b) continue;
    peak = std::max(peak, rfu::RadToDeg(shank.gyr[i].norm()));
    acc_lo = std::min(acc_lo, shank.acc[i].norm());
    acc_hi = std::max(acc_hi, shank.acc[i].norm());
  }
  EXPECT_GT(peak, 250);
  EXPECT_LT(peak, 450);
  EXPECT_GT(acc_lo, 3);
  EXPECT_LT(acc_hi, 25);
  // Hip ab/adduction with the knee locked: the knee stays straight, the hip abducts.
  const auto& abd = trial.phases[2];
  const auto knee_abd = range("knee_flexion_deg", abd.t_start_s, abd.t_end_s);
  const auto hip_abd = range("hip_adduction_deg", abd.t_start_s, abd.t_end_s);
  EXPECT_NEAR(knee_abd.first, 0, 1e-9);
  EXPECT_NEAR(knee_abd.second, 0, 1e-9);
  EXPECT_LT(hip_abd.first, -15);
  // Static: every angle zero.
  for (const auto& col : simgen::JointAngleColumns()) {
    const auto r = range(col, trial.phases[0].t_start_s, trial.phases[0].t_end_s);
    EXPECT_EQ(r.first, 0.0);
    EXPECT_EQ(r.second, 0.0);
  }
}

TEST(Walking, TrueMountingsAndThePlatesFieldAreRecorded) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Quick(dir, "imu: {preset: ideal}\n"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto& subj = m.json.at("subjects")[0];
  ASSERT_TRUE(subj.at("mountings").contains("shank"));
  const auto& q = subj.at("mountings").at("shank").at("q_SB");
  const Quat q_SB = rfu::QuatFromWxyz(q[0], q[1], q[2], q[3]);
  // At the static pose the segment frame is W-aligned up to the ISB turn: q_WB = Rx(90 deg). Hence
  // the true q_WS from the truth file must equal q_WB * q_SB*.
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const auto& tr = trial.truth.at("shank");
  const Quat q_WS = rfu::QuatFromWxyz(tr.Col("q_WS_qw")[0], tr.Col("q_WS_qx")[0],
                                      tr.Col("q_WS_qy")[0], tr.Col("q_WS_qz")[0]);
  const Quat q_WB = rfu::QuatFromAxisAngle(Vec3::UnitX(), M_PI / 2);
  EXPECT_TRUE(rfutest::SameRotation(q_WS, q_WB * q_SB.conjugate(), 1e-9));
  const double mis = subj.at("mountings").at("shank").at("misalignment_deg").get<double>();
  EXPECT_GE(mis, 3.0 - 1e-9);
  EXPECT_LE(mis, 15.0 + 1e-9);
  // With plates beside the treadmill the field at the shank changes as the leg swings.
  const auto& walk = trial.phases[3];
  double lo = 1e9, hi = 0;
  for (std::size_t i = 0; i < tr.rows(); ++i) {
    if (tr.Col("t_s")[i] < walk.t_start_s + 2 || tr.Col("t_s")[i] > walk.t_end_s - 2) continue;
    const double n =
        Vec3(tr.Col("mag_true_x_uT")[i], tr.Col("mag_true_y_uT")[i], tr.Col("mag_true_z_uT")[i])
            .norm();
    lo = std::min(lo, n);
    hi = std::max(hi, n);
  }
  EXPECT_GT(hi - lo, 2.0);  // uT
}

TEST(Walking, OutputIsByteIdenticalForAnyNumberOfJobs) {
  rfutest::TempDir dir;
  const auto sc = Quick(dir);
  simgen::GenerateOptions one, two;
  one.jobs = 1;
  two.jobs = 2;
  simgen::GenerateDataset(sc, dir / "a", one);
  simgen::GenerateDataset(sc, dir / "b", two);
  EXPECT_TRUE(rfutest::SameTree(dir / "a", dir / "b"));
}

TEST(Walking, BadMotFilesAreRejectedWithFileAndLine) {
  rfutest::TempDir dir;
  std::ofstream(dir / "bad.mot") << "x\nendheader\ntime\thip_flexion_r\n0\t1\n0.1\tabc\n";
  try {
    simgen::MotFile f(dir / "bad.mot", {}, "walking.motion_in_degrees");
    FAIL();
  } catch (const simgen::ScenarioError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bad.mot:5"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("abc"));
  }
  std::ofstream(dir / "nohdr.mot") << "time\thip\n";
  EXPECT_THROW(simgen::MotFile(dir / "nohdr.mot", {}, "walking.motion_in_degrees"),
               simgen::ScenarioError);
}

}  // namespace

namespace {

// Stance on a treadmill: with the pelvis lowest in double support and highest at mid-stance (the
// inverted pendulum), the right ankle moves little vertically between 10 % and 40 % of the cycle (a
// wrongly phased pelvis bob adds its 2.4 cm peak-to-peak to the ankle instead).
TEST_F(WalkingModel, TheStanceAnkleStaysLowWhenThePelvisBobsInPhase) {
  simgen::WalkingParams p;
  p.stride_variability_pct = 0;
  p.amplitude_sd_pct = 0;
  p.offset_sd_deg = 0;
  auto s = simgen::MakePopulation(1, p, 2)[0];
  s.height_m = 1.75;  // the model's nominal stature (no rescaling needed for this check)
  s.stride_hz = 1.0;
  s.amplitude.fill(1.0);
  s.offset_deg.fill(0.0);
  const simgen::WalkingMotion motion(s, p, 40, 3);
  const double t_walk = motion.phases()[3].t_start_s;
  const int foot = mj_name2id(model_.get(), mjOBJ_BODY, "foot");
  double lo = 1e9, hi = -1e9;
  for (int cycle = 10; cycle < 20; ++cycle) {
    for (double pct = 0.10; pct <= 0.40; pct += 0.02) {
      std::array<double, kN> q{}, qd{}, qdd{};
      // Amplitude modulation (3 %) is the only variation left.
      motion.Eval(t_walk + cycle + pct, q.data(), qd.data(), qdd.data());
      Evaluate(q, qd, qdd);
      const double z = ks_.data()->xpos[3 * foot + 2];
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  EXPECT_LT(hi - lo, 0.025);  // m
}

TEST(Walking, AnOvergroundMotFileProgressesWithoutJumpingBack) {
  rfutest::TempDir dir;
  {
    std::ofstream mot(dir / "over.mot");
    mot << "over\ninDegrees=yes\nendheader\ntime\tpelvis_tx\tpelvis_rotation\thip_flexion_r\n";
    for (int i = 0; i <= 1000; ++i) {
      const double t = 0.01 * i;
      mot << t << '\t' << 2.0 + 1.3 * t + 0.01 * std::sin(2 * M_PI * t) << '\t'
          << 170 + 3 * std::sin(2 * M_PI * t) << '\t' << 20 * std::sin(2 * M_PI * t) << '\n';
    }
  }
  simgen::WalkingParams p;
  p.mode = "overground";
  p.motion_file = dir / "over.mot";
  const simgen::WalkingMotion motion(simgen::MakePopulation(1, p, 1)[0], p, 0, 1);
  const auto& walk = *std::find_if(motion.phases().begin(), motion.phases().end(),
                                   [](const auto& ph) { return ph.label == "walking"; });
  EXPECT_NEAR(walk.t_end_s - walk.t_start_s, 10.0, 1e-12);
  double max_speed = 0, max_rot = 0;
  for (double t = walk.t_start_s - 1; t < walk.t_end_s + 5; t += 0.01) {
    std::array<double, kN> q{}, qd{}, qdd{};
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    max_speed = std::max(max_speed, std::abs(qd[0]));
    max_rot = std::max(max_rot, std::abs(q[5]));
  }
  std::array<double, kN> q{}, qd{}, qdd{};
  motion.Eval(walk.t_end_s + 3, q.data(), qd.data(), qdd.data());
  EXPECT_LT(max_speed, 1.5);  // the file's 1.3 m/s, never a jump back to the start
  // Progression: the mean speed over the envelope's integral (the file's 10 s and the two 2-s
  // transitions around it, half of each).
  EXPECT_NEAR(q[0], 1.3 * (10.0 + 2.0), 0.2);
  EXPECT_LT(rfu::RadToDeg(max_rot),
            4.0);  // the lab heading (170 deg) is removed; the 3-deg swing stays
}

}  // namespace

// walking.calibration per_block: one recording of the calibration phases before a subject's trials
// and one after; each trial its own recording (a still start and the walking); the recordings in
// time order on the block's clock. The calibration recordings hold exactly the protocol's
// calibration movements (the rigid motion there depends on no seed): their angles are those of the
// per_trial protocol's calibration phases, sample for sample.
TEST(Walking, PerBlockCalibrationRecordsTheCalibrationsOnceBeforeAndAfterTheBlock) {
  rfutest::TempDir dir;
  const std::string common =
      "kind: walking\nseed: 5\nsubjects: 2\ntrials: 3\nduration_s: 6\nimu: {sample_period_ms: "
      "10}\n";
  const std::string phases = "static_s: 2, functional_s: 3, hip_abduction_s: 3, transition_s: 1";
  std::ofstream(dir / "trial.yaml") << common << "walking: {" << phases << "}\n";
  std::ofstream(dir / "block.yaml")
      << common << "walking: {" << phases << ", calibration: per_block, block_rest_s: 30}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "trial.yaml"), dir / "t");
  simgen::GenerateDataset(simgen::LoadScenario(dir / "block.yaml"), dir / "b");
  const dataset::Manifest mt = dataset::ReadManifest(dir / "t");
  const dataset::Manifest mb = dataset::ReadManifest(dir / "b");
  EXPECT_TRUE(mt.calibrations.empty());
  ASSERT_EQ(mb.trials.size(), 6u);
  ASSERT_EQ(mb.calibrations.size(), 4u);
  EXPECT_EQ(mb.calibrations[0].id, "s01_cal_pre");
  EXPECT_EQ(mb.calibrations[1].id, "s01_cal_post");
  EXPECT_TRUE(fs::is_directory(dir / "b" / "calibrations" / "s02_cal_post"));
  auto labels = [](const dataset::TrialData& d) {
    std::vector<std::string> out;
    for (const auto& p : d.phases) out.push_back(p.label);
    return out;
  };
  const dataset::TrialData pre = dataset::ReadTrial(mb, mb.calibrations[0]);
  const dataset::TrialData post = dataset::ReadTrial(mb, mb.calibrations[1]);
  EXPECT_THAT(labels(pre), ElementsAre("static_pre", "functional_pre", "hip_abduction_pre"));
  EXPECT_THAT(labels(post), ElementsAre("static_post", "functional_post", "hip_abduction_post"));
  // Pre: 2 + 1 + 3 + 1 + 3 = 10 s; a trial: rest 2 + 1 + walking 6 = 9 s; 30 s between recordings.
  EXPECT_DOUBLE_EQ(pre.info.duration_s, 10.0);
  EXPECT_DOUBLE_EQ(*mb.calibrations[0].block_start_s, 0.0);
  for (int k = 0; k < 3; ++k) {
    const dataset::TrialInfo& info = mb.trials[static_cast<std::size_t>(k)];
    EXPECT_EQ(info.calibration_pre, "s01_cal_pre");
    EXPECT_EQ(info.calibration_post, "s01_cal_post");
    EXPECT_DOUBLE_EQ(*info.block_start_s, 10.0 + 30.0 + k * (9.0 + 30.0));
    EXPECT_DOUBLE_EQ(info.duration_s, 9.0);
  }
  EXPECT_DOUBLE_EQ(*mb.calibrations[1].block_start_s, 10.0 + 30.0 + 3 * (9.0 + 30.0));
  const dataset::TrialData trial = dataset::ReadTrial(mb, mb.trials[4]);
  EXPECT_THAT(labels(trial), ElementsAre("rest", "walking"));
  // The per_trial protocol's calibration phases, sample for sample: before walking from 0 s, after
  // it from the static_post phase's start.
  const dataset::TrialData whole = dataset::ReadTrial(mt, mt.trials[0]);
  const double post_start = whole.phases[4].t_start_s;
  ASSERT_EQ(whole.phases[4].label, "static_post");
  const std::size_t post_row = static_cast<std::size_t>(std::llround(post_start / 0.01));
  ASSERT_NEAR(whole.angles.Col("t_s")[post_row], post_start, 1e-9);
  ASSERT_GT(pre.angles.rows(), 900u);
  for (const std::string col :
       {"hip_flexion_deg", "hip_adduction_deg", "knee_flexion_deg", "ankle_flexion_deg"}) {
    double moved = 0.0;
    for (std::size_t i = 0; i < pre.angles.rows(); ++i) {
      ASSERT_EQ(pre.angles.Col(col)[i], whole.angles.Col(col)[i]) << col << " row " << i;
      moved = std::max(moved, std::abs(pre.angles.Col(col)[i]));
    }
    for (std::size_t i = 0; i < post.angles.rows(); ++i) {
      ASSERT_NEAR(post.angles.Col(col)[i], whole.angles.Col(col)[post_row + i], 1e-9)
          << col << " row " << i;
    }
    EXPECT_GT(moved, 5.0) << col;  // the functional movement or the abduction moves it
  }
  // The still start of a trial: every joint at its neutral angle.
  for (std::size_t i = 0; trial.angles.Col("t_s")[i] <= 2.0; ++i)
    EXPECT_EQ(trial.angles.Col("knee_flexion_deg")[i], 0.0);
}
