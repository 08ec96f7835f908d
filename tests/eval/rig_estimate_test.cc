// Estimation and scoring on a rig (the shipped arm): with ideal IMUs, the truth pseudo-filter, the
// true mountings and no correction, the joint angles are the simulated ones (the answer is known:
// zero error); hinge methods are not run on the ball-jointed shoulder and the three-hinge wrist,
// and score says so.

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dataset/dataset.h"
#include "eval/estimate.h"
#include "eval/score.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

simgen::Scenario Arm(const std::string& preset) {
  simgen::Scenario sc = simgen::LoadScenario(fs::path(rfulab::kModelsDir).parent_path() / "simgen" /
                                             "scenarios" / "arm_rig.yaml");
  sc.trials = 2;
  sc.duration_s = 9.0;
  sc.rig.phases = {{"static_pre", 0, 3}, {"elbow_calibration", 3, 6}, {"activities", 6, 9}};
  sc.imu.preset = preset;
  sc.imu.errors = simgen::ImuErrorParams::Preset(preset);
  return sc;
}

TEST(RigEstimate, TruthFilterTrueMountingsAndNoCorrectionReproduceTheAnglesExactly) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("ideal"), dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.alignment = eval::Alignment::kTruth;
  o.methods = {"none", "joint_axis", "heading"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  // Not a hinge: no file, and the summary says why.
  EXPECT_FALSE(fs::exists(dir / "e/trial01/shoulder_joint_axis.csv"));
  EXPECT_FALSE(fs::exists(dir / "e/trial01/wrist_heading.csv"));
  EXPECT_TRUE(fs::exists(dir / "e/trial01/elbow_joint_axis.csv"));
  std::ifstream in(dir / "e/trial01/summary.json");
  const auto summary = dataset::ParseJson(in, dir / "e/trial01/summary.json");
  EXPECT_EQ(summary.at("pairs").at("shoulder").at("methods").at("joint_axis").at("status"),
            "not_hinge");
  EXPECT_EQ(summary.at("pairs").at("elbow").at("methods").at("joint_axis").at("status"), "ok");

  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  EXPECT_EQ(r.scored, "the scored phases (activities)");
  ASSERT_EQ(r.joints, (std::vector<std::string>{"shoulder", "elbow", "wrist"}));
  EXPECT_EQ(r.joint_axes[2], (std::vector<std::string>{"pronation", "flexion", "deviation"}));
  std::set<std::string> seen;
  for (const auto& row : r.rmse) {
    seen.insert(row.joint + "_" + row.axis + "_" + row.method);
    if (row.method == "none") {
      EXPECT_LT(row.rmse_deg, 1e-6) << row.joint << " " << row.axis;
    }
  }
  EXPECT_EQ(seen.size(),
            3u * 3u + 3u * 2u);  // none everywhere; joint_axis and heading on the elbow only
  EXPECT_EQ(r.skipped.size(), 4u);
  for (const auto& ce : r.correction_error) {
    if (ce.method == "none") {
      EXPECT_LT(ce.rmse_deg, 1e-6);
    }
  }
  EXPECT_NE(eval::Table1Markdown(r, false).find("not run"), std::string::npos);
}

TEST(RigEstimate, RealisticImusGiveErrorsThatTheScoreReports) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("xsens_mtw"), dir / "d");
  eval::EstimateOptions o;  // complementary filter; auto alignment = truth for a rig
  o.methods = {"none", "gravity"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  double worst = 0.0;
  for (const auto& row : r.rmse) worst = std::max(worst, row.rmse_deg);
  EXPECT_GT(worst, 0.01);  // noise and field distortion are there
  EXPECT_LT(worst, 90.0);
  EXPECT_EQ(r.table1.size(), 9u * 2u);
}

TEST(RigEstimate, FunctionalAlignmentIsRefusedOnARig) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("ideal"), dir / "d");
  eval::EstimateOptions o;
  o.alignment = eval::Alignment::kFunctional;
  try {
    eval::RunEstimate(dir / "d", dir / "e", o);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--alignment functional"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "e"));
  EXPECT_THROW(eval::AlignmentFromName("static"), std::invalid_argument);
}

}  // namespace
