// Estimation and scoring on a rig (the shipped arm): with ideal IMUs, the truth pseudo-filter, the
// true mountings and no correction, the joint angles are the simulated ones (the answer is known:
// zero error); hinge methods are not run on the ball-jointed shoulder and the three-hinge wrist,
// and score says so.

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "estimate/estimate.h"
#include "eval/score.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

simgen::Scenario Arm(const std::string& preset) {
  simgen::Scenario sc = simgen::LoadScenario(fs::path(rfulab::kModelsDir).parent_path() / "simgen" /
                                             "scenarios" / "arm_rig.yaml");
  sc.trials = 2;
  sc.duration_s = 9.0;
  sc.As<simgen::RigSpec>().phases = {
      {"static_pre", 0, 3}, {"elbow_calibration", 3, 6}, {"activities", 6, 9}};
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

// Static and linear take their correction from calibration movements (the hip abduction phases of
// the walking protocol): a rig that records none gets a status for them, not the identity scored as
// a number; one whose phases hold such a movement runs them.
TEST(RigEstimate, CalibrationMethodsWithoutCalibrationMovementsAreNotRunAndSaySo) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("ideal"), dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none", "static", "linear"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  EXPECT_FALSE(fs::exists(dir / "e/trial01/elbow_static.csv"));
  EXPECT_FALSE(fs::exists(dir / "e/trial01/elbow_linear.csv"));
  std::ifstream in(dir / "e/trial01/summary.json");
  const auto summary = dataset::ParseJson(in, dir / "e/trial01/summary.json");
  EXPECT_EQ(summary.at("pairs").at("elbow").at("methods").at("static").at("status"),
            "no_calibration");
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  EXPECT_EQ(r.skipped.size(), 3u * 2u);  // static and linear on every pair
  for (const auto& k : r.skipped) EXPECT_EQ(k.status, "no_calibration") << k.method;
  for (const auto& row : r.rmse) EXPECT_EQ(row.method, "none");
  EXPECT_NE(eval::Table2Markdown(r, false).find("calibration movements"), std::string::npos);
  // The same in memory.
  const eval::DatasetEstimates mem = eval::EstimateDataset(dataset::ReadManifest(dir / "d"), o);
  EXPECT_EQ(mem.pairs[1].SkipStatus("linear") ? *mem.pairs[1].SkipStatus("linear") : "",
            "no_calibration");
  EXPECT_FALSE(mem.trials[0].pairs[1].methods[1].run());

  // A phase labelled as the protocol's hip abduction: a calibration movement, so they run.
  simgen::Scenario sc = Arm("ideal");
  sc.As<simgen::RigSpec>().phases = {
      {"static_pre", 0, 3}, {"hip_abduction_pre", 3, 6}, {"activities", 6, 9}};
  simgen::GenerateDataset(sc, dir / "d2");
  eval::RunEstimate(dir / "d2", dir / "e2", o);
  EXPECT_TRUE(fs::exists(dir / "e2/trial01/elbow_static.csv"));
  EXPECT_TRUE(eval::ScoreEstimates(dir / "d2", dir / "e2").skipped.empty());
}

// The calibration protocol (calibration.protocol: standard) gives a rig the movements static and
// linear need: they run, and on exact orientations (--filter truth: every IMU's frame is the
// world's, the ideal correction the identity) their corrections are the identity (within what the
// accelerometers' lever arms add), from rates that the together movement turns about three axes.
// The motion alone is scored.
TEST(RigEstimate, TheCalibrationProtocolGivesStaticAndLinearTheirMovements) {
  rfutest::TempDir dir;
  simgen::Scenario sc = Arm("ideal");
  sc.As<simgen::RigSpec>().phases.clear();
  sc.As<simgen::RigSpec>().score_phases.clear();
  sc.As<simgen::RigSpec>().calibration.protocol = "standard";
  simgen::GenerateDataset(sc, dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none", "static", "linear"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  EXPECT_TRUE(r.skipped.empty());
  EXPECT_EQ(r.scored, "the scored phases (motion)");
  int rows = 0;
  for (const auto& row : r.correction_error) {
    if (row.method == "none") continue;
    // The rates of a pair agree in the world to 1e-15 rad/s in the together phases (checked on the
    // dataset); the methods also pair the accelerometers' directions, which the movement's
    // centripetal and tangential accelerations (sensors 0.1-0.3 m from the root, about 0.8 rad/s)
    // tilt against each other: measured 0.02-0.08 deg.
    EXPECT_LT(row.rmse_deg, 0.2) << row.pair << " " << row.method;
    ++rows;
  }
  EXPECT_EQ(rows, 2 * 3 * 2);  // static, linear; three pairs; two trials
}

// The arm's first 6 s turn the elbow while the upper arm is still (no sample has both rates above
// the axis fit's 0.5 rad/s): the elbow's axis is not identified, so the hinge methods are not run
// on it, and score says why instead of scoring the placement hints' axis.
TEST(RigEstimate, AnElbowAxisTheMovementDoesNotDetermineGivesAStatus) {
  rfutest::TempDir dir;
  simgen::Scenario sc = Arm("ideal");
  sc.duration_s = 6.0;
  sc.As<simgen::RigSpec>().phases = {{"static_pre", 0, 3}, {"activities", 3, 6}};
  simgen::GenerateDataset(sc, dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none", "joint_axis", "multi_vector"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  EXPECT_FALSE(fs::exists(dir / "e/trial01/elbow_joint_axis.csv"));
  EXPECT_TRUE(fs::exists(dir / "e/trial01/elbow_multi_vector.csv"));
  std::ifstream in(dir / "e/trial01/summary.json");
  const auto summary = dataset::ParseJson(in, dir / "e/trial01/summary.json");
  EXPECT_EQ(summary.at("pairs").at("elbow").at("joint_axis").at("status"), "too_few_samples");
  EXPECT_EQ(summary.at("pairs").at("elbow").at("methods").at("joint_axis").at("status"),
            "axis_not_identified");
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  bool elbow = false;
  for (const auto& k : r.skipped) elbow |= k.joint == "elbow" && k.status == "axis_not_identified";
  EXPECT_TRUE(elbow);
  EXPECT_NE(eval::Table2Markdown(r, false).find("does not determine the joint axis"),
            std::string::npos);
}

// OpenSense-style alignment from the static_pre pose: with the simulated orientations (E = W) the
// mean static orientation and the known pose give the true mountings, and the angles are exact
// again.
TEST(RigEstimate, StaticPoseAlignmentRecoversTheTrueMountingsFromTheKnownPose) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("ideal"), dir / "d");
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.alignment = eval::Alignment::kStaticPose;
  o.methods = {"none"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  std::ifstream in(dir / "e/trial02/summary.json");
  const auto summary = dataset::ParseJson(in, dir / "e/trial02/summary.json");
  for (const char* imu : {"thorax", "upper", "fore", "hand"}) {
    EXPECT_LT(summary.at("alignments").at(imu).at("error_deg").get<double>(), 1e-6) << imu;
  }
  EXPECT_NEAR(summary.at("alignments").at("fore").at("heading_deg").get<double>(), 0.0, 1e-9);
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  for (const auto& row : r.rmse) EXPECT_LT(row.rmse_deg, 1e-6) << row.joint << " " << row.axis;
}

// The heading's sign: with the Earth field 30 deg East of North, a 9D filter's frame E is W turned
// about the vertical, and one heading q_EW must take it back. A wrong sign would leave every
// mounting ~60 deg off.
TEST(RigEstimate, StaticPoseFindsTheCommonHeadingOfTheFiltersFrames) {
  rfutest::TempDir dir;
  simgen::Scenario sc = Arm("ideal");
  simgen::EarthFieldParams earth;
  earth.declination_deg = 30.0;
  sc.field = simgen::FieldParams::Preset("earth", earth);
  simgen::GenerateDataset(sc, dir / "d");
  eval::EstimateOptions o;  // the complementary filter (9D): E's y axis is magnetic North
  o.alignment = eval::Alignment::kStaticPose;
  o.methods = {"none"};
  eval::RunEstimate(dir / "d", dir / "e", o);
  std::ifstream in(dir / "e/trial01/summary.json");
  const auto summary = dataset::ParseJson(in, dir / "e/trial01/summary.json");
  for (const char* imu : {"thorax", "upper", "fore", "hand"}) {
    const auto& a = summary.at("alignments").at(imu);
    EXPECT_LT(a.at("error_deg").get<double>(), 0.5) << imu;
    // North 30 deg East of +y_W is +y_E: W turns by +30 deg about z into E.
    EXPECT_NEAR(a.at("heading_deg").get<double>(), 30.0, 0.5) << imu;
  }
}

TEST(RigEstimate, StaticPoseNeedsTheManifestsKnownPose) {
  rfutest::TempDir dir;
  simgen::Scenario sc = Arm("ideal");
  sc.As<simgen::RigSpec>().phases = {
      {"activities", 0, 9}};  // no static_pre: no known pose in the manifest
  simgen::GenerateDataset(sc, dir / "d");
  eval::EstimateOptions o;
  o.alignment = eval::Alignment::kStaticPose;
  try {
    eval::RunEstimate(dir / "d", dir / "e", o);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no usable static_pose block"), std::string::npos)
        << e.what();
  }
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
  EXPECT_EQ(eval::AlignmentFromName("static_pose"), eval::Alignment::kStaticPose);
}

// ---------------------------------------------------------------------------------------------------------
// Estimates of another program: joint angles only, in the documented layout.

void WriteExternal(const fs::path& data, const fs::path& est, double offset_deg,
                   const std::string& manifest_extra) {
  const dataset::Manifest m = dataset::ReadManifest(data);
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& info : m.trials) {
    const fs::path dir = est / "runs" / info.id;
    fs::create_directories(dir);
    trials.push_back({{"id", info.id}, {"dir", "runs/" + info.id}});
    const dataset::Table angles = dataset::ReadTable(info.dir / "angles.csv");
    for (const auto& pair : m.json.at("pairs")) {
      const std::string joint = pair.at("joint").get<std::string>();
      for (const char* method : {"mine", "offset"}) {
        std::vector<std::string> cols = {"t_s"};
        for (const auto& a : pair.at("axis_names"))
          cols.push_back(joint + "_" + a.get<std::string>() + "_deg");
        dataset::CsvWriter w(dir / (joint + "_" + method + ".csv"), cols);
        for (std::size_t r = 0; r < angles.rows(); ++r) {
          std::vector<double> row;
          for (const auto& col : cols) row.push_back(angles.Col(col)[r]);
          if (std::string(method) == "offset")
            row[1] += offset_deg;  // a planted error on the first axis
          w.Row(row);
        }
        w.Close();
      }
    }
  }
  rfutest::WriteFile(est / "manifest.json",
                     R"({"format": "rfulab-estimates", "format_version": 1, )" + manifest_extra +
                         R"("methods": ["mine", "offset"], "trials": )" + trials.dump() + "}");
}

TEST(ExternalEstimates, ExactAnglesScoreZeroAndAPlantedOffsetScoresItsSize) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("xsens_mtw"), dir / "d");
  WriteExternal(dir / "d", dir / "e", 2.5, "");
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  ASSERT_EQ(r.rmse.size(), 2u * 2u * 9u);  // trials x methods x (3 joints x 3 axes)
  for (const auto& row : r.rmse) {
    const bool planted =
        row.method == "offset" &&
        ((row.axis == "flexion" && row.joint != "wrist") || row.axis == "pronation");
    EXPECT_NEAR(row.rmse_deg, planted ? 2.5 : 0.0, 1e-12)
        << row.joint << " " << row.axis << " " << row.method;
  }
  EXPECT_TRUE(r.correction_error.empty());
  EXPECT_FALSE(r.left_out.empty());
  for (const auto& d : r.dispersion)
    EXPECT_FALSE(d.dispersion.defined()) << d.pair << " " << d.method;
  const std::string md = eval::Table2Markdown(r, false);
  EXPECT_NE(md.find("Left out: shoulder: no orientation_thorax.csv"), std::string::npos) << md;
}

TEST(ExternalEstimates, BadLayoutsNameTheFileFieldAndValue) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("ideal"), dir / "d");
  WriteExternal(dir / "d", dir / "e1", 0.0, R"("complete": false, )");
  EXPECT_THROW(eval::ScoreEstimates(dir / "d", dir / "e1"), dataset::FormatError);
  WriteExternal(dir / "d", dir / "e2", 0.0, "");
  std::string manifest = rfutest::ReadFile(dir / "e2/manifest.json");
  manifest.replace(manifest.find("runs/trial01"), 12, "../trial01");
  rfutest::WriteFile(dir / "e2/manifest.json", manifest);
  try {
    eval::ScoreEstimates(dir / "d", dir / "e2");
    ADD_FAILURE();
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("trials[0].dir"), std::string::npos) << e.what();
  }
  WriteExternal(dir / "d", dir / "e3", 0.0, "");
  rfutest::WriteFile(dir / "e3/runs/trial01/elbow_mine.csv",
                     "t_s,elbow_flexion_deg,elbow_adduction_deg,q_E1E2_qw\n0,0,0,1\n");
  try {
    eval::ScoreEstimates(dir / "d", dir / "e3");
    ADD_FAILURE();
  } catch (const dataset::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("elbow_mine.csv"), std::string::npos) << e.what();
  }
}

// Orientation estimates scored against the simulated q_WS with BROAD's metric: planted errors in E
// (a heading offset, a tilt) come out as themselves.
TEST(ExternalEstimates, OrientationFilesAreScoredAgainstTheTruthWithBroadsMetric) {
  rfutest::TempDir dir;
  simgen::GenerateDataset(Arm("xsens_mtw"), dir / "d");
  WriteExternal(dir / "d", dir / "e", 0.0, "");
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const rfu::Quat heading(Eigen::AngleAxisd(rfu::DegToRad(3.0), rfu::Vec3::UnitZ()));
  const rfu::Quat tilt(Eigen::AngleAxisd(rfu::DegToRad(2.0), rfu::Vec3::UnitX()));
  for (const auto& info : m.trials) {
    for (const auto& [imu, error] : {std::pair{"thorax", heading}, std::pair{"upper", tilt}}) {
      const dataset::Table truth =
          dataset::ReadTable(info.dir / ("truth_" + std::string(imu) + ".csv"));
      dataset::CsvWriter w(dir / "e/runs" / info.id / ("orientation_" + std::string(imu) + ".csv"),
                           {"t_s", "q_ES_qw", "q_ES_qx", "q_ES_qy", "q_ES_qz"});
      const std::vector<rfu::Quat> q_WS = eval::QuatSeries(truth, "q_WS");
      for (std::size_t i = 0; i < q_WS.size(); ++i) {
        const auto q =
            rfu::QuatToWxyz(error * q_WS[i]);  // q_err = q_est q_ref* = the planted error
        w.Row({truth.Col("t_s")[i], q[0], q[1], q[2], q[3]});
      }
      w.Close();
    }
  }
  const eval::ScoreResult r = eval::ScoreEstimates(dir / "d", dir / "e");
  ASSERT_EQ(r.orientation.size(), 4u);  // 2 trials x 2 IMUs
  for (const auto& o : r.orientation) {
    const bool h = o.imu == "thorax";
    EXPECT_NEAR(o.error.total_rmse_deg, h ? 3.0 : 2.0, 1e-9) << o.imu;
    EXPECT_NEAR(o.error.heading_rmse_deg, h ? 3.0 : 0.0, 1e-9) << o.imu;
    // BROAD's inclination is 2 acos(sqrt(w^2 + z^2)): next to zero the acos of a number within an
    // ulp of 1 is ~1e-8 rad (8e-7 deg), the formula's own floor, hence 2e-6 deg for the zero case.
    EXPECT_NEAR(o.error.inclination_rmse_deg, h ? 0.0 : 2.0, h ? 2e-6 : 1e-9) << o.imu;
  }
}

}  // namespace
