// Per-block calibration (eval/block_calibration.h): planted frame offsets in separate calibration
// recordings come back as static's and linear's corrections for a trial recorded apart from them,
// and a simulated block's trials are aligned and corrected from its calibration recordings.

#include "eval/block_calibration.h"

#include <algorithm>
#include <fstream>

#include "dataset/dataset.h"
#include "estimate/estimate.h"
#include "rfu/rfu_methods.h"
#include "rfu/rfu_params.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

constexpr double kPeriod_s = 0.01;

// One sensor carried by two filters whose frames differ by q_E1E2 (a1_E1 = q_E1E2 a2_E2): still,
// then from 2 s to 8 s turning at 1 rad/s about its own x axis (a calibration movement in which
// both "segments" rotate together), then still to 10 s.
rfu::PairData CalibrationRecording(const Quat& q_E1E2) {
  rfu::PairData d;
  const Quat q0(Eigen::AngleAxisd(0.4, Vec3(0.2, 1.0, 0.3).normalized()));
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * kPeriod_s;
    const double theta = std::clamp(t - 2.0, 0.0, 6.0);
    const Quat q_E1S = q0 * Quat(Eigen::AngleAxisd(theta, Vec3::UnitX()));
    const Vec3 gyr = (t > 2.0 && t < 8.0) ? Vec3(Vec3::UnitX()) : Vec3(Vec3::Zero());
    const Vec3 acc = q_E1S.conjugate() * Vec3(0, 0, 9.81);
    d.t_s.push_back(t);
    d.q_E1S1.push_back(q_E1S);
    d.q_E2S2.push_back(q_E1E2.conjugate() * q_E1S);
    d.gyr1.push_back(gyr), d.gyr2.push_back(gyr);
    d.acc1.push_back(acc), d.acc2.push_back(acc);
    d.mag1_uT.push_back(Vec3(20, 0, -40)), d.mag2_uT.push_back(Vec3(20, 0, -40));
  }
  d.together = {{2.0, 8.0}};
  return d;
}

// A trial recording of 5 s with no calibration movement.
rfu::PairData TrialRecording() {
  rfu::PairData d;
  for (int k = 0; k <= 500; ++k) {
    d.t_s.push_back(k * kPeriod_s);
    d.q_E1S1.push_back(Quat::Identity());
    d.q_E2S2.push_back(Quat::Identity());
    d.gyr1.push_back(Vec3::Zero()), d.gyr2.push_back(Vec3::Zero());
    d.acc1.push_back(Vec3(0, 0, 9.81)), d.acc2.push_back(Vec3(0, 0, 9.81));
    d.mag1_uT.push_back(Vec3(20, 0, -40)), d.mag2_uT.push_back(Vec3(20, 0, -40));
  }
  return d;
}

TEST(BlockCalibration, StaticAndLinearTakeTheBlocksPlantedCorrections) {
  const Quat A =
      Quat(Eigen::AngleAxisd(0.35, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(0.09, Vec3::UnitX()));
  const Quat B(Eigen::AngleAxisd(0.61, Vec3::UnitZ()));
  const rfu::PairData pre = CalibrationRecording(A), post = CalibrationRecording(B);
  const rfu::PairData trial = TrialRecording();
  // Pre at 0 s, the trial at 20 s, post at 40 s on the block's clock.
  const rfu::PairData joined = eval::JoinBlock({{&pre, 0.0}, {&trial, 20.0}, {&post, 40.0}});
  ASSERT_EQ(joined.t_s.size(), pre.t_s.size() + trial.t_s.size() + post.t_s.size());
  ASSERT_EQ(joined.together.size(), 2u);
  EXPECT_DOUBLE_EQ(joined.together[1].t_start_s, 42.0);
  EXPECT_DOUBLE_EQ(joined.t_s[pre.t_s.size()], 20.0);
  const rfu::RfuParams params;
  const rfu::RfuResult st = eval::SliceResult(rfu::EstimateCorrection("static", joined, params),
                                              pre.t_s.size(), trial.t_s.size());
  const rfu::RfuResult li = eval::SliceResult(rfu::EstimateCorrection("linear", joined, params),
                                              pre.t_s.size(), trial.t_s.size());
  ASSERT_EQ(st.q_E1E2.size(), trial.t_s.size());
  EXPECT_EQ(st.status, rfu::RfuStatus::kOk);
  EXPECT_EQ(li.status, rfu::RfuStatus::kOk);
  for (std::size_t i = 0; i < trial.t_s.size(); i += 50) {
    EXPECT_LT(rfu::AngleBetween(st.q_E1E2[i], A), 1e-9) << i;
    // Brennan's interpolation on the block's clock: from the end of the first movement (8 s) to
    // the start of the last (42 s).
    const double u = (20.0 + trial.t_s[i] - 8.0) / (42.0 - 8.0);
    EXPECT_LT(rfu::AngleBetween(li.q_E1E2[i], A.slerp(u, B)), 1e-9) << i;
  }
  // The trial alone has no calibration movement.
  EXPECT_EQ(rfu::EstimateCorrection("static", trial, params).status,
            rfu::RfuStatus::kNoCalibration);
  // Recordings must not overlap on the block's clock.
  EXPECT_THROW(eval::JoinBlock({{&pre, 0.0}, {&trial, 5.0}}), std::invalid_argument);
  EXPECT_THROW(eval::SliceResult(st, 400, 200), std::out_of_range);
}

// A simulated block whose IMUs slip by a planted 8 deg between trials: per block, every trial is
// aligned from the calibration recording before the block (seated as the first trial), so the
// second trial's alignments are those of the first seating; per trial, the second trial calibrates
// its own slipped seating and its alignments are 8 deg from the first.
TEST(BlockCalibration, ASimulatedBlockIsAlignedAndCorrectedFromItsCalibrationRecordings) {
  rfutest::TempDir dir;
  auto generate = [&](const std::string& name, const std::string& calibration) {
    std::ofstream(dir / (name + ".yaml"))
        << "kind: walking\nseed: 11\nsubjects: 1\ntrials: 2\nduration_s: 10\n"
           "walking: {static_s: 3, functional_s: 8, hip_abduction_s: 6, calibration: "
        << calibration << "}\nrealism: {slip_min_deg: 8, slip_max_deg: 8}\n";
    simgen::GenerateDataset(simgen::LoadScenario(dir / (name + ".yaml")), dir / name);
    eval::EstimateOptions o;
    o.methods = {"static", "linear", "none"};
    return eval::EstimateDataset(dataset::ReadManifest(dir / name), o);
  };
  const eval::DatasetEstimates block = generate("block", "per_block");
  const eval::DatasetEstimates own = generate("own", "per_trial");
  ASSERT_EQ(block.trials.size(), 2u);
  for (const auto& t : block.trials) {
    EXPECT_EQ(t.calibration_pre, "s01_cal_pre");
    EXPECT_EQ(t.calibration_post, "s01_cal_post");
  }
  EXPECT_TRUE(own.trials[1].calibration_pre.empty());
  for (std::size_t k = 0; k < block.trials[1].alignments.size(); ++k) {
    const auto& a1 = block.trials[0].alignments[k];
    const auto& a2 = block.trials[1].alignments[k];
    EXPECT_EQ(a1.q_SB.coeffs(), a2.q_SB.coeffs()) << a1.imu;  // from one recording
    if (a1.imu == "thigh" || a1.imu == "shank") {
      EXPECT_LT(*a2.error_deg, 2.0) << a2.imu;  // the first seating: the manifest's mounting
      const auto& o2 = own.trials[1].alignments[k];
      EXPECT_NEAR(*o2.error_deg, 8.0, 2.0) << o2.imu;  // its own seating: the planted slip
    }
  }
  // static: one correction for the whole block, the same in both trials; linear moves on between
  // them.
  const auto& knee1 = block.trials[0].pairs[1];
  const auto& knee2 = block.trials[1].pairs[1];
  ASSERT_EQ(knee1.joint, "knee");
  ASSERT_EQ(knee1.methods[0].method, "static");
  const Quat s1 = knee1.methods[0].q_E1E2.front();
  EXPECT_EQ(knee1.methods[0].status, rfu::RfuStatus::kOk);
  EXPECT_TRUE(knee1.methods[0].run());
  EXPECT_EQ(s1.coeffs(), knee1.methods[0].q_E1E2.back().coeffs());
  EXPECT_EQ(s1.coeffs(), knee2.methods[0].q_E1E2.front().coeffs());
  EXPECT_GT(rfu::AngleBetween(knee1.methods[1].q_E1E2.front(), knee2.methods[1].q_E1E2.front()),
            0.0);
}

}  // namespace
