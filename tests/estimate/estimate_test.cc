// The estimation pipeline over simulated datasets: all eight methods on a walking and a gimbal
// dataset; with the truth pseudo-filter and no correction the joint angles are the simulated ones
// up to the alignment error. Estimates in memory score as their files do, and the file sink writes
// the bytes RunEstimate writes.

#include "estimate/estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <set>

#include "dataset/dataset.h"
#include "eval/score.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

double RmseInWalking(const dataset::TrialData& truth, const dataset::Table& est,
                     const std::string& col) {
  const auto& walk = *std::find_if(truth.phases.begin(), truth.phases.end(),
                                   [](const auto& p) { return p.label == "walking"; });
  double s = 0;
  int n = 0;
  for (std::size_t i = 0; i < est.rows(); ++i) {
    const double t = est.Col("t_s")[i];
    if (t < walk.t_start_s || t > walk.t_end_s) continue;
    const double d = est.Col(col)[i] - truth.angles.Col(col)[i];
    s += d * d;
    ++n;
  }
  return std::sqrt(s / n);
}

TEST(Estimate, WalkingDatasetEveryMethodEveryPairAndExactAnglesFromTheTruth) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 3\nsubjects: 1\ntrials: 1\nduration_s: 15\n"
         "walking: {static_s: 3, functional_s: 8, hip_abduction_s: 6}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  eval::RunEstimate(dir / "d", dir / "e", o);
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const fs::path t = dir / "e" / m.trials[0].id;
  for (const char* joint : {"hip", "knee", "ankle"}) {
    for (const auto& method : rfu::RfuMethodNames()) {
      ASSERT_TRUE(fs::exists(t / (std::string(joint) + "_" + method + ".csv")))
          << joint << " " << method;
    }
  }
  // E1 = E2 = W: "none" is the ideal correction, so the angles differ from the truth only through
  // the estimated alignments (thigh, shank, foot within ~1 deg of their true mountings).
  for (const char* joint : {"knee", "ankle"}) {
    const auto est = dataset::ReadTable(t / (std::string(joint) + "_none.csv"));
    for (const char* axis : {"flexion", "adduction", "rotation"}) {
      EXPECT_LT(RmseInWalking(trial, est, fmt::format("{}_{}_deg", joint, axis)), 2.0)
          << joint << " " << axis;
    }
  }
  // static: the knee and ankle segments rotate together in the hip ab/adduction with the knee
  // locked, and the truth frames agree, so the correction is ~identity and the angles as good as
  // with none.
  const auto knee_static = dataset::ReadTable(t / "knee_static.csv");
  EXPECT_LT(RmseInWalking(trial, knee_static, "knee_flexion_deg"), 2.0);
  // The summary reports the alignment errors against the true mountings and each method's status.
  std::ifstream in(t / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_LT(summary.at("alignments").at("shank").at("error_deg").get<double>(), 2.0);
  EXPECT_EQ(summary.at("pairs").at("knee").at("methods").at("static").at("status"), "ok");
  // Bad method names are refused before anything is written.
  eval::EstimateOptions bad;
  bad.methods = {"nope"};
  EXPECT_THROW(eval::RunEstimate(dir / "d", dir / "x", bad), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST(Estimate, TheSameBytesForAnyNumberOfJobs) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml") << "kind: walking\nseed: 5\nsubjects: 2\ntrials: 2\nduration_s: 6\n"
                                   "walking: {static_s: 2, functional_s: 4, hip_abduction_s: 3}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  eval::EstimateOptions o;
  o.methods = {"none", "heading", "yi2021"};  // the two with windowed state, and the reference
  o.jobs = 1;
  eval::RunEstimate(dir / "d", dir / "e1", o);
  o.jobs = 3;  // 4 trials on 3 threads: some thread takes two, finishing out of order
  eval::RunEstimate(dir / "d", dir / "e3", o);
  // manifest; per trial 4 orientations, 3 pairs x 3 methods, summary
  ASSERT_EQ(rfutest::Tree(dir / "e1").size(), 1u + 4u * (4u + 3u * 3u + 1u));
  EXPECT_TRUE(rfutest::SameTree(dir / "e1", dir / "e3"));
}

TEST(Estimate, GimbalDatasetGivesCorrectionsForTheJ2PairWithStatuses) {
  rfutest::TempDir dir;
  std::ofstream(dir / "g.yaml")
      << "seed: 2\ntrials: 1\nduration_s: 20\nanalysis: {subset_s: 10}\n"
         "motion:\n  j2: {rest_start_s: 1, active_min_s: 4, active_max_s: 6}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "g.yaml"), dir / "d");
  eval::EstimateOptions o;
  eval::RunEstimate(dir / "d", dir / "e", o);
  const fs::path t = dir / "e" / "trial01";
  // No calibration movement on the gimbal: static and linear are not run (no files; the identity
  // they would give is not a correction), and the summary and the manifest say why.
  for (const auto& method : rfu::RfuMethodNames()) {
    const bool calibration = rfu::FindRfuMethod(method).uses_calibration_movements;
    EXPECT_EQ(fs::exists(t / ("j2_" + method + ".csv")), !calibration) << method;
  }
  std::ifstream in(t / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  for (const char* method : {"static", "linear"})
    EXPECT_EQ(summary.at("pairs").at("j2").at("methods").at(method).at("status"), "no_calibration");
  std::ifstream mi(dir / "e" / "manifest.json");
  const auto manifest = nlohmann::json::parse(mi);
  EXPECT_EQ(manifest.at("pairs")[0].at("skipped").at("static"), "no_calibration");
  const auto yi = dataset::ReadTable(t / "j2_yi2021.csv");
  EXPECT_TRUE(yi.Has("fusion_weight"));
  // The gimbal's axes are its design's (AxisSource::kAuto): the manifest's j2_S3 and, through the
  // null pose, j2 in the proximal IMU.
  const auto& axis = summary.at("pairs").at("j2").at("joint_axis");
  EXPECT_EQ(axis.at("status"), "known");
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const rfu::Vec3 j2_S3 = m.gimbal->j2_S3.normalized();
  const rfu::Vec3 j2_S2 = m.gimbal->q_S3S2_null.conjugate() * j2_S3;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(axis.at("j2_S2")[k].get<double>(), j2_S3[k], 1e-12);
    EXPECT_NEAR(axis.at("j1_S1")[k].get<double>(), j2_S2[k], 1e-12);
  }
}

// Identified on the gimbal instead, the axis is not determined: the proximal IMU turns about j1
// alone, so Seel's residual sees only the angle between the axis and j1 (docs/rfu.md,
// "Identifiability"); the methods that rest on it are not run and say why, for the whole dataset.
// Known axes on a dataset that declares none are refused.
TEST(Estimate, AnAxisTheMovementDoesNotDetermineIsAStatusNotANumber) {
  rfutest::TempDir dir;
  std::ofstream(dir / "g.yaml") << "seed: 2\ntrials: 2\nduration_s: 30\nanalysis: {subset_s: 10}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "g.yaml"), dir / "d");
  eval::EstimateOptions o;
  o.axis_source = eval::AxisSource::kIdentified;
  // Seel's residual alone: its valley is the movement's own. (With the accelerometer residual, the
  // accelerations at a centre found this poorly (observability 1e-4) can pull the axis to a wrong
  // point of the valley that then looks determined: docs/rfu.md, "Identifiability".)
  o.joint_axis.residual = rfu::JointAxisResidual::kGyr;
  o.methods = {"none", "joint_axis", "heading", "multi_vector"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  std::ifstream mi(dir / "e" / "manifest.json");
  const auto manifest = nlohmann::json::parse(mi);
  EXPECT_EQ(manifest.at("pairs")[0].at("skipped").at("joint_axis"), "axis_not_identified");
  EXPECT_EQ(manifest.at("pairs")[0].at("skipped").at("heading"), "axis_not_identified");
  EXPECT_FALSE(manifest.at("pairs")[0].at("skipped").contains("multi_vector"));
  for (const char* trial : {"trial01", "trial02"}) {
    EXPECT_FALSE(fs::exists(dir / "e" / trial / "j2_joint_axis.csv"));
    EXPECT_TRUE(fs::exists(dir / "e" / trial / "j2_multi_vector.csv"));
    std::ifstream in(dir / "e" / trial / "summary.json");
    const auto summary = nlohmann::json::parse(in);
    EXPECT_EQ(summary.at("pairs").at("j2").at("methods").at("joint_axis").at("status"),
              "axis_not_identified");
    const auto& axis = summary.at("pairs").at("j2").at("joint_axis");
    // Too few samples, or a flat cost.
    EXPECT_NE(axis.at("status"), "ok") << trial;
    EXPECT_LT(axis.at("identifiability").get<double>(), 0.05) << trial;
  }
  // The header in memory (what a caller estimating trial after trial passes) says the same, and
  // one trial estimated on its own gives the same status.
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const eval::DatasetEstimates header = eval::EstimatesHeader(m, o);
  std::set<std::string> skipped;
  for (const auto& k : header.pairs[0].skipped) skipped.insert(k.method + ":" + k.status);
  EXPECT_EQ(skipped, (std::set<std::string>{"heading:axis_not_identified",
                                            "joint_axis:axis_not_identified"}));
  const eval::TrialEstimates t = eval::EstimateTrial(m, m.trials[0], o);
  EXPECT_EQ(t.pairs[0].methods[1].not_run, "axis_not_identified");

  rfutest::TempDir w;
  std::ofstream(w / "w.yaml") << "kind: walking\nseed: 3\nsubjects: 1\ntrials: 1\nduration_s: 10\n";
  simgen::GenerateDataset(simgen::LoadScenario(w / "w.yaml"), w / "d");
  o.axis_source = eval::AxisSource::kKnown;
  try {
    eval::RunEstimate(w / "d", w / "e", o);
    ADD_FAILURE() << "known axes accepted on a walking dataset";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--joint-axis known"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(w / "e"));
}

// ---------------------------------------------------------------------------------------------------
// Estimates in memory (EstimateDataset), the file sink (WriteEstimates) and score of either.

void ExpectSameScore(const eval::ScoreResult& a, const eval::ScoreResult& b) {
  EXPECT_EQ(a.methods, b.methods);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.scored, b.scored);
  EXPECT_EQ(a.left_out, b.left_out);
  ASSERT_FALSE(a.rmse.empty());
  ASSERT_FALSE(a.correction_error.empty());
  ASSERT_EQ(a.rmse.size(), b.rmse.size());
  for (std::size_t i = 0; i < a.rmse.size(); ++i) {
    EXPECT_EQ(a.rmse[i].joint + a.rmse[i].axis + a.rmse[i].method,
              b.rmse[i].joint + b.rmse[i].axis + b.rmse[i].method);
    EXPECT_EQ(a.rmse[i].rmse_deg, b.rmse[i].rmse_deg) << a.rmse[i].joint << " " << a.rmse[i].axis;
  }
  ASSERT_EQ(a.correction_error.size(), b.correction_error.size());
  for (std::size_t i = 0; i < a.correction_error.size(); ++i) {
    EXPECT_EQ(a.correction_error[i].mean_deg, b.correction_error[i].mean_deg);
    EXPECT_EQ(a.correction_error[i].rmse_deg, b.correction_error[i].rmse_deg);
  }
  ASSERT_EQ(a.orientation.size(), b.orientation.size());
  for (std::size_t i = 0; i < a.orientation.size(); ++i) {
    EXPECT_EQ(a.orientation[i].error.total_rmse_deg, b.orientation[i].error.total_rmse_deg);
    EXPECT_EQ(a.orientation[i].error.inclination_rmse_deg,
              b.orientation[i].error.inclination_rmse_deg);
  }
  ASSERT_EQ(a.dispersion.size(), b.dispersion.size());
  for (std::size_t i = 0; i < a.dispersion.size(); ++i) {
    EXPECT_EQ(a.dispersion[i].dispersion.deg, b.dispersion[i].dispersion.deg);
    EXPECT_EQ(a.dispersion[i].dispersion.status, b.dispersion[i].dispersion.status);
  }
}

TEST(EstimateInMemory, ScoresAsTheFilesRunEstimateWritesAndTheSinkWritesTheSameBytes) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml") << "kind: walking\nseed: 5\nsubjects: 2\ntrials: 1\nduration_s: 6\n"
                                   "walking: {static_s: 2, functional_s: 4, hip_abduction_s: 3}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  eval::EstimateOptions o;  // complementary filter, functional calibration
  o.methods = {"none", "static", "heading", "yi2021"};
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const eval::DatasetEstimates est = eval::EstimateDataset(m, o);
  ASSERT_EQ(est.trials.size(), 2u);
  ASSERT_EQ(est.trials[0].pairs.size(), 3u);
  EXPECT_EQ(est.alignment, "functional");
  EXPECT_TRUE(est.trials[0].pairs[1].angles);
  EXPECT_EQ(est.trials[0].pairs[1].methods[3].fusion_weight.size(),
            est.trials[0].pairs[1].t_s.size());
  eval::RunEstimate(dir / "d", dir / "e", o);
  eval::WriteEstimates(est, dir / "e2", false);
  EXPECT_TRUE(rfutest::SameTree(dir / "e", dir / "e2"));
  ExpectSameScore(eval::ScoreEstimates(m, est), eval::ScoreEstimates(dir / "d", dir / "e"));
  // Estimated on demand (each trial when its score needs it, two at once): the same scores, with
  // each trial estimated once.
  std::atomic<int> calls{0};
  eval::ScoreOptions so;
  so.jobs = 2;
  const eval::ScoreResult on_demand = eval::ScoreEstimates(
      m, eval::EstimatesHeader(m, o),
      [&](const dataset::TrialInfo& info) {
        ++calls;
        return eval::EstimateTrial(m, info, o);
      },
      so);
  EXPECT_EQ(calls.load(), 2);
  ExpectSameScore(on_demand, eval::ScoreEstimates(dir / "d", dir / "e"));
}

TEST(EstimateInMemory, ExactAnglesScoreZeroAndAPlantedOffsetScoresItsSize) {
  // An ideal rig (the shipped arm), the truth pseudo-filter, the true mountings and no correction:
  // the estimated angles are the simulated ones, so the RMSE is zero; an offset planted on one axis
  // in memory is scored as exactly that offset.
  rfutest::TempDir dir;
  simgen::Scenario sc = simgen::LoadScenario(fs::path(rfulab::kModelsDir).parent_path() / "simgen" /
                                             "scenarios" / "arm_rig.yaml");
  sc.trials = 1;
  sc.duration_s = 4.0;
  sc.As<simgen::RigSpec>().phases = {{"static_pre", 0, 1}, {"activities", 1, 4}};
  sc.imu.preset = "ideal";
  sc.imu.errors = simgen::ImuErrorParams::Preset("ideal");
  simgen::GenerateDataset(sc, dir / "d");
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.alignment = eval::Alignment::kTruth;
  o.methods = {"none"};
  eval::DatasetEstimates est = eval::EstimateDataset(m, o);
  constexpr double kExactTol = 1e-6;  // deg: double rounding through the quaternion products
  for (const auto& row : eval::ScoreEstimates(m, est).rmse) {
    EXPECT_LT(row.rmse_deg, kExactTol) << row.joint << " " << row.axis;
  }
  constexpr double kOffsetDeg = 2.5;
  for (auto& a : est.trials[0].pairs[1].methods[0].angles_deg) a[0] += kOffsetDeg;
  const eval::ScoreResult r = eval::ScoreEstimates(m, est);
  ASSERT_EQ(r.rmse.size(), 9u);  // 3 pairs x 3 axes, method none
  for (const auto& row : r.rmse) {
    const bool planted = row.joint == m.pairs[1].joint && row.axis == m.pairs[1].axis_names[0];
    EXPECT_NEAR(row.rmse_deg, planted ? kOffsetDeg : 0.0, kExactTol)
        << row.joint << " " << row.axis;
  }
  // The same offset planted in estimates made on demand is scored as that offset.
  const eval::ScoreResult planted_on_demand =
      eval::ScoreEstimates(m, eval::EstimatesHeader(m, o), [&](const dataset::TrialInfo& info) {
        eval::TrialEstimates t = eval::EstimateTrial(m, info, o);
        for (auto& a : t.pairs[1].methods[0].angles_deg) a[0] += kOffsetDeg;
        return t;
      });
  ASSERT_EQ(planted_on_demand.rmse.size(), 9u);
  for (const auto& row : planted_on_demand.rmse) {
    const bool planted = row.joint == m.pairs[1].joint && row.axis == m.pairs[1].axis_names[0];
    EXPECT_NEAR(row.rmse_deg, planted ? kOffsetDeg : 0.0, kExactTol)
        << row.joint << " " << row.axis;
  }
  // An estimator that answers with another trial's estimates is refused, naming both.
  try {
    eval::ScoreEstimates(m, eval::EstimatesHeader(m, o), [&](const dataset::TrialInfo& info) {
      eval::TrialEstimates t = eval::EstimateTrial(m, info, o);
      t.trial = "other";
      return t;
    });
    ADD_FAILURE() << "no error";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 'trial01'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'other'"), std::string::npos) << e.what();
  }
  // Estimates of another dataset (a trial missing) are refused, naming the trial.
  est.trials.clear();
  try {
    eval::ScoreEstimates(m, est);
    ADD_FAILURE() << "no error";
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 'trial01'"), std::string::npos) << e.what();
  }
}

}  // namespace
