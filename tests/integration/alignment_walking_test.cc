// Joint angles from estimates (rfu/alignment.h) on simulated walking (simgen): with the true
// orientations, mountings and correction they reproduce the simulation's exact angles; the
// functional-calibration alignment is compared with the true mounting.

#include <fstream>

#include "dataset/dataset.h"
#include "rfu/alignment.h"
#include "rfu/euler.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

// Simulated walking, true orientations (E = W for both IMUs), true mountings, identity correction:
// the joint angles computed through the whole chain equal the simulation's exact angles. Then the
// alignment estimated from the protocol's calibration phases is compared with the true mounting.
TEST(JointAnglesFromEstimates, TruthInputsReproduceTheSimulatedAnglesAndAlignmentIsClose) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 6\nsubjects: 1\ntrials: 1\nduration_s: 10\n"
         "imu: {preset: ideal}\nwalking: {static_s: 2, functional_s: 8, hip_abduction_s: 3}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  auto q_SB = [&](const std::string& imu) {
    const auto& q = m.json.at("subjects")[0].at("mountings").at(imu).at("q_SB");
    return rfu::QuatFromWxyz(q[0], q[1], q[2], q[3]);
  };
  auto q_WS = [&](const std::string& imu, std::size_t i) {
    const auto& t = trial.truth.at(imu);
    return rfu::QuatFromWxyz(t.Col("q_WS_qw")[i], t.Col("q_WS_qx")[i], t.Col("q_WS_qy")[i],
                             t.Col("q_WS_qz")[i]);
  };
  const struct {
    rfu::Joint joint;
    const char *prox, *dist, *name;
  } pairs[] = {{rfu::Joint::kHip, "pelvis", "thigh", "hip"},
               {rfu::Joint::kKnee, "thigh", "shank", "knee"},
               {rfu::Joint::kAnkle, "shank", "foot", "ankle"}};
  for (std::size_t i = 0; i < trial.angles.rows(); i += 7) {
    for (const auto& p : pairs) {
      const auto a = rfu::JointAnglesFromEstimates(p.joint, q_WS(p.prox, i), q_SB(p.prox),
                                                   Quat::Identity(), q_WS(p.dist, i), q_SB(p.dist));
      const std::string j = p.name;
      ASSERT_NEAR(rfu::RadToDeg(a.flexion_rad), trial.angles.Col(j + "_flexion_deg")[i], 1e-6)
          << j << " " << i;
      ASSERT_NEAR(rfu::RadToDeg(a.adduction_rad), trial.angles.Col(j + "_adduction_deg")[i], 1e-6)
          << j;
      ASSERT_NEAR(rfu::RadToDeg(a.rotation_rad), trial.angles.Col(j + "_rotation_deg")[i], 1e-6)
          << j;
    }
  }
  // Alignment from the calibration phases: static_pre for Y, functional_pre for Z (hint: the true
  // Z).
  const auto& st = trial.phases[0];
  const auto& fn = trial.phases[1];
  for (const char* imu : {"thigh", "shank", "foot"}) {
    const auto& s = trial.imu.at(imu).imu;
    std::vector<Vec3> acc, gyr;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.t_s[i] >= st.t_start_s && s.t_s[i] <= st.t_end_s) acc.push_back(s.acc[i]);
      if (s.t_s[i] >= fn.t_start_s && s.t_s[i] <= fn.t_end_s) gyr.push_back(s.gyr[i]);
    }
    const auto r = rfu::AlignSegment(acc, gyr, q_SB(imu) * Vec3::UnitZ());
    ASSERT_EQ(r.status, rfu::AlignmentStatus::kOk) << imu;
    // In the functional movement hip, knee and ankle flex about parallel Z axes (ab/adduction and
    // rotation stay 0), so every segment turns about its own Z and the static posture has Y exactly
    // up: the alignment is exact but for the filter-free numerics of averaging; 0.5 deg leaves room
    // for the ramps' transients.
    EXPECT_LT(rfu::RadToDeg(rfu::AngleBetween(r.q_SB, q_SB(imu))), 0.5) << imu;
  }
}

}  // namespace
