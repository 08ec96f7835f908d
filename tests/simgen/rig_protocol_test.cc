// A rig's calibration protocol (simgen/motion/rig_protocol.h). Independent answers: the protocol's
// closed forms (the functional hinge's (1 - cos wt)/2 profile and its derivatives, the root's
// circumduction, the posture at qpos0), the rig's own dataset without the protocol for the motion
// phase (the same samples, shifted), and finite differences across the motion's ends for the C2
// joins.

#include "simgen/motion/rig_protocol.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/generate.h"
#include "simgen/kinds/rig.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

fs::path Scenarios() { return fs::path(rfulab::kModelsDir).parent_path() / "simgen" / "scenarios"; }

// The shipped arm (free thorax, ball shoulder, elbow hinge, three wrist hinges), 10 s of its
// motion, its own phases left out.
simgen::Scenario Arm(const std::string& protocol) {
  simgen::Scenario sc = simgen::LoadScenario(Scenarios() / "arm_rig.yaml");
  sc.trials = 1;
  sc.duration_s = 10.0;
  auto& rig = sc.As<simgen::RigSpec>();
  rig.phases.clear();
  rig.score_phases.clear();
  rig.calibration.protocol = protocol;
  return sc;
}

struct ArmProtocol {
  simgen::MjModelPtr model;
  std::unique_ptr<simgen::RigMotion> motion;
  simgen::RigProtocolJoints joints;
  std::unique_ptr<simgen::RigProtocol> protocol;
  ArmProtocol(const simgen::RealismParams& realism, std::uint64_t seed) {
    const simgen::Scenario sc = Arm("standard");
    model = simgen::LoadRigModel(sc);
    const mjModel* m = model.get();
    motion = std::make_unique<simgen::RigMotion>(simgen::MakeRigMotion(sc, m));
    const auto body = [&](const char* site) {
      return m->site_bodyid[mj_name2id(m, mjOBJ_SITE, site)];
    };
    std::vector<std::vector<int>> chains;
    const std::vector<std::pair<const char*, const char*>> pairs = {
        {"imu_thorax", "imu_upper"}, {"imu_upper", "imu_fore"}, {"imu_fore", "imu_hand"}};
    for (const auto& [a, b] : pairs)
      chains.push_back(simgen::JointsBetween(m, body(a), body(b)).joints);
    joints = simgen::ResolveProtocolJoints(
        sc.As<simgen::RigSpec>().calibration, m, chains,
        {body("imu_thorax"), body("imu_upper"), body("imu_fore"), body("imu_hand")});
    protocol = std::make_unique<simgen::RigProtocol>(sc.As<simgen::RigSpec>().calibration, joints,
                                                     realism, seed, m, *motion, sc.duration_s);
  }
  const mjModel* m() const { return model.get(); }
  int Qadr(const char* joint) const {
    return m()->jnt_qposadr[mj_name2id(m(), mjOBJ_JOINT, joint)];
  }
  int Vadr(const char* joint) const { return m()->jnt_dofadr[mj_name2id(m(), mjOBJ_JOINT, joint)]; }
  const dataset::Phase& Phase(const std::string& label) const {
    for (const auto& p : protocol->phases()) {
      if (p.label == label) return p;
    }
    throw std::runtime_error("no phase " + label);
  }
};

TEST(RigProtocol, PhasesSurroundTheMotionInTheStandardOrder) {
  const ArmProtocol a({}, 1);
  std::vector<std::string> labels;
  for (const auto& p : a.protocol->phases()) labels.push_back(p.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"static_pre", "functional_pre", "together_pre",
                                              "to_motion", "motion", "from_motion", "static_post",
                                              "functional_post", "together_post"}));
  // 5 s static, 2 s posture, 12 s functional, 2 s, 10 s together, 2 s to_motion: the motion at 33
  // s.
  EXPECT_DOUBLE_EQ(a.protocol->motion_start_s(), 33.0);
  EXPECT_DOUBLE_EQ(a.Phase("motion").t_end_s, 43.0);
  EXPECT_DOUBLE_EQ(a.protocol->duration_s(), 43.0 + 2.0 + 5.0 + 2.0 + 12.0 + 2.0 + 10.0);
  // The defaults: the elbow (the only pair whose chain is one hinge) and the shoulder (one ball)
  // flex; the free thorax turns everything together.
  ASSERT_EQ(a.joints.functional.size(), 2u);
  ASSERT_EQ(a.joints.together.size(), 1u);
  EXPECT_STREQ(mj_id2name(a.m(), mjOBJ_JOINT, a.joints.together[0].joint), "thorax");
}

TEST(RigProtocol, MovementsAreTheirClosedForms) {
  const ArmProtocol a({}, 1);
  const mjModel* m = a.m();
  std::vector<double> q(static_cast<std::size_t>(m->nq)), qd(static_cast<std::size_t>(m->nv)),
      qdd(qd.size());
  const double w = 2.0 * M_PI * 0.4, peak = rfu::DegToRad(30.0);
  // The functional movement's plateau (the envelope's 1 s ramps excluded): the elbow (range -0.2 to
  // 2.6 rad: flexed positive) follows peak (1 - cos wt)/2; the wrist's hinges stay at rest.
  const dataset::Phase& f = a.Phase("functional_pre");
  for (double tau = 1.5; tau < 10.5; tau += 0.37) {
    a.protocol->Eval(f.t_start_s + tau, q.data(), qd.data(), qdd.data());
    const int e = a.Qadr("elbow_flexion"), ev = a.Vadr("elbow_flexion");
    EXPECT_NEAR(q[static_cast<std::size_t>(e)], peak * 0.5 * (1 - std::cos(w * tau)), 1e-12);
    EXPECT_NEAR(qd[static_cast<std::size_t>(ev)], peak * 0.5 * w * std::sin(w * tau), 1e-7);
    EXPECT_NEAR(qdd[static_cast<std::size_t>(ev)], peak * 0.5 * w * w * std::cos(w * tau), 1e-5);
    EXPECT_EQ(q[static_cast<std::size_t>(a.Qadr("wrist_flexion"))], 0.0);
  }
  // The together movement: the thorax turned in the world by the circumduction's rotation vector
  // about its own origin, every joint locked at rest. The root's pose is the motion's first frame's
  // (the posture keeps a free joint where the motion begins).
  const dataset::Phase& g = a.Phase("together_pre");
  const int root = a.Qadr("thorax");
  std::vector<double> first(q.size()), v0(qd.size()), a0(qd.size());
  a.motion->Eval(0.0, first.data(), v0.data(), a0.data());
  for (double tau = 1.5; tau < 8.5; tau += 0.41) {
    a.protocol->Position(g.t_start_s + tau, q.data());
    const Vec3 v =
        0.5 * peak *
        Vec3(std::sin(w * tau), std::sin(w * tau + 2 * M_PI / 3), std::sin(w * tau + 4 * M_PI / 3));
    const auto r = static_cast<std::size_t>(root);
    const Quat q0(first[r + 3], first[r + 4], first[r + 5], first[r + 6]);
    const Quat expect = Quat(Eigen::AngleAxisd(v.norm(), v.normalized())) * q0;
    const Quat got(q[static_cast<std::size_t>(root) + 3], q[static_cast<std::size_t>(root) + 4],
                   q[static_cast<std::size_t>(root) + 5], q[static_cast<std::size_t>(root) + 6]);
    EXPECT_LT(got.angularDistance(expect), 1e-12);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(q[r + k], first[r + k]);
    EXPECT_EQ(q[static_cast<std::size_t>(a.Qadr("elbow_flexion"))], 0.0);
  }
  // The static posture after the motion: qpos0 for every hinge and ball joint, the free thorax
  // where the motion ends (10 s: the arm has turned and moved it), at rest.
  std::vector<double> last(q.size()), v1(qd.size()), a1(qd.size());
  a.motion->Eval(10.0, last.data(), v1.data(), a1.data());
  a.protocol->Eval(a.Phase("static_post").t_start_s + 2.5, q.data(), qd.data(), qdd.data());
  for (int i = 0; i < m->nq; ++i) {
    const bool in_root = i >= root && i < root + 7;
    EXPECT_NEAR(q[static_cast<std::size_t>(i)],
                in_root ? last[static_cast<std::size_t>(i)] : m->qpos0[i], 1e-15)
        << i;
  }
  for (int i = 0; i < m->nv; ++i) EXPECT_NEAR(qd[static_cast<std::size_t>(i)], 0.0, 1e-9);
  EXPECT_GT(std::abs(last[static_cast<std::size_t>(root) + 3] - m->qpos0[root + 3]), 1e-3);
}

TEST(RigProtocol, TheMotionIsJoinedWithContinuousVelocityAndAcceleration) {
  const ArmProtocol a({}, 1);
  const mjModel* m = a.m();
  const std::size_t nq = static_cast<std::size_t>(m->nq), nv = static_cast<std::size_t>(m->nv);
  std::vector<double> q1(nq), v1(nv), a1(nv), q2(nq), v2(nv), a2(nv);
  // The arm moves at 10 s (its motion cut there): the join at the motion's end is not at rest.
  for (const double t0 : {a.protocol->motion_start_s(), a.Phase("motion").t_end_s}) {
    constexpr double d = 1e-3;
    a.protocol->Eval(t0 - d, q1.data(), v1.data(), a1.data());
    a.protocol->Eval(t0 + d, q2.data(), v2.data(), a2.data());
    double dq = 0, dv = 0, da = 0;
    for (std::size_t i = 0; i < nv; ++i) {
      dv = std::max(dv, std::abs(v2[i] - v1[i]));
      da = std::max(da, std::abs(a2[i] - a1[i]));
    }
    for (std::size_t i = 0; i < nq; ++i) dq = std::max(dq, std::abs(q2[i] - q1[i]));
    // Over 2 ms: position by velocity x 2 ms, velocity by acceleration x 2 ms, acceleration by
    // jerk x 2 ms; a step in acceleration (a C1 join) would leave da of the order of the arm's
    // accelerations (several rad/s^2).
    EXPECT_LT(dq, 0.02) << t0;
    EXPECT_LT(dv, 0.1) << t0;
    EXPECT_LT(da, 0.5) << t0;
  }
  // And inside the motion phase the protocol is the motion itself, exactly.
  std::vector<double> qm(nq), vm(nv), am(nv);
  a.protocol->Eval(a.protocol->motion_start_s() + 7.25, q1.data(), v1.data(), a1.data());
  a.motion->Eval(7.25, qm.data(), vm.data(), am.data());
  EXPECT_EQ(q1, qm);
  EXPECT_EQ(v1, vm);
  EXPECT_EQ(a1, am);
}

TEST(RigProtocol, RealismOffsetsThePosturePerRepetitionAndUnlocksTheLockedJoints) {
  simgen::RealismParams r;
  r.posture_sd_deg = 2.0;
  r.knee_unlock_deg = 5.0;
  const ArmProtocol a(r, 7);
  const mjModel* m = a.m();
  std::vector<double> pre(static_cast<std::size_t>(m->nq)), post(pre.size()), tog(pre.size());
  a.protocol->Position(a.Phase("static_pre").t_start_s + 2.5, pre.data());
  a.protocol->Position(a.Phase("static_post").t_start_s + 2.5, post.data());
  const std::size_t e = static_cast<std::size_t>(a.Qadr("elbow_flexion"));
  EXPECT_NE(pre[e], 0.0);
  EXPECT_NE(pre[e], post[e]);        // each repetition its own
  EXPECT_LT(std::abs(pre[e]), 0.2);  // 2 deg SD: within 5.7 SD
  // The together movement bends the "locked" elbow by at most 5 deg.
  double most = 0.0;
  for (double tau = 0; tau < 10; tau += 0.05) {
    a.protocol->Position(a.Phase("together_pre").t_start_s + tau, tog.data());
    most = std::max(most, std::abs(tog[e]));
  }
  EXPECT_GT(most, 0.0);
  EXPECT_LE(most, rfu::DegToRad(5.0) + 1e-12);
}

TEST(RigProtocol, TheDatasetHoldsTheProtocolsPhasesAndTheMotionUnchanged) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("none"), dir / "plain");
  simgen::GenerateDataset(Arm("standard"), dir / "cal");
  const dataset::Manifest man = dataset::ReadManifest(dir / "cal");
  EXPECT_EQ(man.json.at("score_phases"), nlohmann::json::array({"motion"}));
  EXPECT_DOUBLE_EQ(man.json.at("calibration").at("motion_start_s").get<double>(), 33.0);
  EXPECT_EQ(man.json.at("static_pose").at("phase"), "static_pre");
  const std::vector<dataset::Phase> phases =
      dataset::ReadPhases(dir / "cal/trials/trial01/phases.csv");
  ASSERT_EQ(phases.size(), 9u);
  EXPECT_EQ(phases[4].label, "motion");
  EXPECT_DOUBLE_EQ(phases[4].t_start_s, 33.0);
  EXPECT_DOUBLE_EQ(phases[4].t_end_s, 43.0);
  EXPECT_EQ(phases[8].label, "together_post");
  const dataset::Manifest plain = dataset::ReadManifest(dir / "plain");
  EXPECT_DOUBLE_EQ(man.trials[0].duration_s, 76.0);
  EXPECT_DOUBLE_EQ(plain.trials[0].duration_s, 10.0);
  // The motion phase's samples are the plain dataset's, 33 s later (3300 samples of 10 ms).
  const dataset::Table a = dataset::ReadTable(dir / "plain/trials/trial01/angles.csv");
  const dataset::Table b = dataset::ReadTable(dir / "cal/trials/trial01/angles.csv");
  ASSERT_GT(b.rows(), a.rows() + 3300);
  for (std::size_t r = 0; r < a.rows(); r += 7) {
    ASSERT_NEAR(b.Col("t_s")[r + 3300], a.Col("t_s")[r] + 33.0, 1e-9);
    for (const char* c : {"elbow_flexion_deg", "shoulder_flexion_deg", "wrist_pronation_deg"})
      EXPECT_NEAR(b.Col(c)[r + 3300], a.Col(c)[r], 1e-9) << c << " row " << r;
  }
}

}  // namespace

namespace {

// A model whose root is an unnamed <freejoint/>: the default together joint has no name, and the
// manifest names it by its id.
TEST(RigProtocol, AnUnnamedFreeRootIsTheTogetherJointAndNamedByItsId) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "m.xml", R"(<mujoco model="two">
  <worldbody>
    <body name="a" pos="0 0 1"><freejoint/><geom size="0.05"/><site name="s1"/>
      <body name="b" pos="0 0 -0.3"><joint name="h" type="hinge" axis="0 1 0"/>
        <geom size="0.05"/><site name="s2" pos="0 0 -0.1"/></body></body>
  </worldbody>
</mujoco>
)");
  std::string csv = "t_s,h_deg\n";
  for (int i = 0; i <= 40; ++i) csv += fmt::format("{},{}\n", 0.05 * i, 30.0 * std::sin(0.15 * i));
  rfutest::WriteFile(dir / "h.csv", csv);
  rfutest::WriteFile(dir / "r.yaml",
                     "kind: rig\nmodel: m.xml\ntrials: 1\nmotion: {file: h.csv}\n"
                     "imus:\n  - {name: upper, site: s1}\n  - {name: lower, site: s2}\n"
                     "pairs:\n  - {joint: h, proximal: upper, distal: lower}\n"
                     "calibration: {protocol: standard}\nimu: {preset: ideal}\n");
  simgen::GenerateDataset(simgen::LoadScenario(dir / "r.yaml"), dir / "d");
  const dataset::Manifest man = dataset::ReadManifest(dir / "d");
  const auto& cal = man.json.at("calibration");
  ASSERT_EQ(cal.at("together").size(), 1u);
  EXPECT_EQ(cal.at("together")[0].at("joint"), "joint0");
  EXPECT_EQ(cal.at("together")[0].at("type"), "free");
  EXPECT_EQ(cal.at("functional")[0].at("joint"), "h");
}

}  // namespace
