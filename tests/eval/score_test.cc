// Scoring against exact truth: planted estimates whose errors are known by construction (constant
// joint-angle offsets, a correction a fixed angle from the ideal), Markley's mean and the
// dispersion in closed form.

#include "eval/score.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dataset/dataset.h"
#include "estimate/estimate.h"
#include "eval/tidy_csv.h"
#include "eval/walking_report.h"
#include "rfu/rfu_methods.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/generate.h"
#include "simgen/kinds/walking.h"
#include "simgen/output/omc.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

TEST(MarkleyMean, SymmetricPerturbationsAverageToTheCentreWhateverTheSigns) {
  std::mt19937_64 rng(4);
  for (int k = 0; k < 20; ++k) {
    const Quat c = rfutest::RandomQuat(rng);
    const Vec3 axis = rfutest::RandomQuat(rng).vec().normalized();
    const Quat d = rfu::QuatFromAxisAngle(axis, 0.3);
    Quat a = c * d, b = c * d.conjugate();
    b.coeffs() *= -1.0;  // the sign of a quaternion must not matter
    EXPECT_TRUE(rfutest::SameRotation(eval::MarkleyMean({a, b}), c, 1e-12));
  }
  EXPECT_TRUE(rfutest::SameRotation(eval::MarkleyMean({}), Quat::Identity(), 0.0));
}

TEST(Dispersion, ClosedFormForPairsOfTrialsAtPlusMinusDelta) {
  // Two subjects, two trials each at +-delta about different centres: every Delta = delta, n = 4,
  // chi = sqrt(4 delta^2 / 3).
  const double delta = rfu::DegToRad(2.0);
  std::vector<std::vector<Quat>> c;
  for (const Vec3& centre_axis : {Vec3(0, 0, 1), Vec3(1, 0, 0)}) {
    const Quat centre = rfu::QuatFromAxisAngle(centre_axis, 0.7);
    const Quat d = rfu::QuatFromAxisAngle(Vec3(0, 1, 0), delta);
    c.push_back({centre * d, centre * d.conjugate()});
  }
  const eval::Dispersion d = eval::DispersionOf(c);
  ASSERT_TRUE(d.defined());
  EXPECT_NEAR(d.deg, std::sqrt(4.0 * 4.0 / 3.0), 1e-9);
  EXPECT_EQ(d.corrections, 4);
  // One correction (S*T - 1 = 0) or none: no figure, a status instead of NaN.
  for (const auto& few :
       {std::vector<std::vector<Quat>>{{Quat::Identity()}}, std::vector<std::vector<Quat>>{{}}}) {
    const eval::Dispersion none = eval::DispersionOf(few);
    EXPECT_EQ(none.status, eval::DispersionStatus::kFewerThanTwoCorrections);
    EXPECT_FALSE(std::isnan(none.deg));
  }
}

// Writes estimates for `methods` with the truth joint angles plus per-subject offsets and a
// correction that is the ideal one turned by `corr_deg` about E1's z.
struct Planted {
  std::map<std::string, double>
      offset_deg;  // by subject: added to flexion; adduction gets -offset/2
  double corr_deg = 3.0;
};

void PlantEstimates(const fs::path& data, const fs::path& est,
                    const std::vector<std::string>& methods,
                    const std::map<std::string, Planted>& plant) {
  const dataset::Manifest m = dataset::ReadManifest(data);
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& info : m.trials) {
    std::string subject;
    for (const auto& t : m.json.at("trials")) {
      if (t.at("id") == info.id) subject = t.at("subject");
    }
    const dataset::TrialData td = dataset::ReadTrial(m, info);
    const fs::path dir = est / info.id;
    fs::create_directories(dir);
    const auto& t = td.angles.Col("t_s");
    // Orientation estimates: the truth turned by a per-IMU heading (so the ideal correction is not
    // identity).
    std::map<std::string, std::vector<Quat>> q_ES, q_WS;
    double h = 0.1;
    for (const auto& imu : m.ImuNames()) {
      q_WS[imu] = eval::QuatSeries(td.truth.at(imu), "q_WS");
      dataset::CsvWriter w(dir / ("orientation_" + imu + ".csv"),
                           {"t_s", "q_ES_qw", "q_ES_qx", "q_ES_qy", "q_ES_qz"});
      const Quat q_EW = rfu::QuatFromAxisAngle(Vec3::UnitZ(), h);
      h += 0.2;
      for (std::size_t i = 0; i < t.size(); ++i) {
        q_ES[imu].push_back(q_EW * q_WS[imu][i]);
        const auto c = rfu::QuatToWxyz(q_ES[imu].back());
        w.Row({t[i], c[0], c[1], c[2], c[3]});
      }
      w.Close();
    }
    for (const auto& p : m.json.at("pairs")) {
      const std::string joint = p.at("joint"), prox = p.at("proximal"), dist = p.at("distal");
      for (const auto& method : methods) {
        const Planted& pl = plant.at(method);
        const double off = pl.offset_deg.at(subject);
        dataset::CsvWriter w(
            dir / (joint + "_" + method + ".csv"),
            {"t_s", "q_E1E2_qw", "q_E1E2_qx", "q_E1E2_qy", "q_E1E2_qz", joint + "_flexion_deg",
             joint + "_adduction_deg", joint + "_rotation_deg"});
        const Quat turn = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(pl.corr_deg));
        for (std::size_t i = 0; i < t.size(); ++i) {
          const Quat ideal =
              rfu::IdealCorrection(q_ES[prox][i], q_WS[prox][i], q_WS[dist][i], q_ES[dist][i]);
          const auto c = rfu::QuatToWxyz(turn * ideal);
          w.Row({t[i], c[0], c[1], c[2], c[3], td.angles.Col(joint + "_flexion_deg")[i] + off,
                 td.angles.Col(joint + "_adduction_deg")[i] - off / 2,
                 td.angles.Col(joint + "_rotation_deg")[i]});
        }
        w.Close();
      }
    }
    trials.push_back({{"id", info.id}, {"dir", info.id}});
  }
  dataset::WriteJsonFile(est / "manifest.json", {{"format", "rfulab-estimates"},
                                                 {"format_version", 1},
                                                 {"complete", true},
                                                 {"methods", methods},
                                                 {"trials", trials}});
}

class ScoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new rfutest::TempDir;
    std::ofstream(*dir_ / "w.yaml")
        << "kind: walking\nseed: 9\nsubjects: 2\ntrials: 2\nduration_s: 4\n"
           "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";
    simgen::GenerateDataset(simgen::LoadScenario(*dir_ / "w.yaml"), *dir_ / "d");
  }
  static void TearDownTestSuite() { delete dir_; }
  static rfutest::TempDir* dir_;
};
rfutest::TempDir* ScoreTest::dir_ = nullptr;

TEST_F(ScoreTest, PlantedOffsetsGiveExactRmseTableAnovaAndCorrectionError) {
  const fs::path est = *dir_ / "e1";
  std::map<std::string, Planted> plant;
  plant["static"] = {{{"s01", 2.0}, {"s02", 4.0}}, 3.0};
  plant["yi2021"] = {{{"s01", 1.0}, {"s02", 1.5}}, 0.5};
  PlantEstimates(*dir_ / "d", est, {"static", "yi2021"}, plant);
  const eval::ScoreResult r = eval::RunScore(*dir_ / "d", est, *dir_ / "s1", false);
  ASSERT_EQ(r.subjects, 2);
  ASSERT_EQ(r.trials, 4);
  ASSERT_EQ(r.rmse.size(), 4u * 3u * 3u * 2u);
  for (const auto& row : r.rmse) {
    const double off = plant.at(row.method).offset_deg.at(row.subject);
    const double want = row.axis == "flexion" ? off : row.axis == "adduction" ? off / 2 : 0.0;
    EXPECT_NEAR(row.rmse_deg, want, 1e-9)
        << row.trial << " " << row.joint << " " << row.axis << " " << row.method;
  }
  for (const auto& c : r.correction_error) {
    const double want = plant.at(c.method).corr_deg;
    EXPECT_NEAR(c.mean_deg, want, 1e-6) << c.trial << " " << c.pair << " " << c.method;
    EXPECT_NEAR(c.rmse_deg, want, 1e-6);
  }
  // Table 1: mean and SD over the two subjects' means.
  for (const auto& cell : r.table1) {
    if (cell.axis != "flexion") continue;
    const double a = plant.at(cell.method).offset_deg.at("s01"),
                 b = plant.at(cell.method).offset_deg.at("s02");
    EXPECT_NEAR(cell.mean_deg, (a + b) / 2, 1e-9);
    EXPECT_NEAR(cell.sd_deg, std::abs(a - b) / std::sqrt(2.0), 1e-9);
    EXPECT_EQ(cell.subjects, 2);
  }
  // ANOVA of two groups {2, 4} and {1, 1.5}: F = t^2 of the pooled two-sample t test.
  for (const auto& a : r.anova) {
    if (a.axis != "flexion") continue;
    ASSERT_TRUE(a.anova.defined());
    const double ss_between = 2 * (std::pow(3.0 - 2.125, 2) + std::pow(1.25 - 2.125, 2));
    const double ss_within = 2 * 1.0 + 2 * 0.0625;
    EXPECT_NEAR(a.anova.f, ss_between / (ss_within / 2), 1e-9);
    EXPECT_EQ(a.anova.df_between, 1);
    EXPECT_EQ(a.anova.df_within, 2);
    ASSERT_EQ(a.posthoc.size(), 1u);
  }
  // Dispersion: each trial's correction is the ideal one turned by a constant: the dispersion is
  // the ideal's.
  std::map<std::string, double> disp;
  for (const auto& d : r.dispersion) {
    if (d.pair == "all") disp[d.method] = d.dispersion.deg;
  }
  EXPECT_NEAR(disp.at("static"), disp.at("ideal"), 1e-6);
  // The files.
  for (const char* f : {"rmse.csv", "table1.csv", "table1.md", "anova.csv", "posthoc.csv",
                        "dispersion.csv", "dispersion_pair.csv", "correction_error.csv"}) {
    EXPECT_TRUE(fs::exists(*dir_ / "s1" / f)) << f;
  }
  const eval::TidyCsv rmse = eval::ReadTidyCsv(*dir_ / "s1" / "rmse.csv");
  EXPECT_EQ(rmse.columns(), (std::vector<std::string>{"subject", "trial", "joint", "axis", "method",
                                                      "reference", "rmse_deg"}));
  EXPECT_EQ(rmse.rows(), r.rmse.size());
  // Without omc_angles.csv: every row against the truth, no OMC table or file.
  for (const auto& row : rmse.cells()) EXPECT_EQ(row[5], "truth");
  EXPECT_FALSE(r.has_omc);
  EXPECT_TRUE(r.table1_omc.empty());
  EXPECT_FALSE(fs::exists(*dir_ / "s1" / "omc_error.csv"));
  EXPECT_EQ(eval::ReadTidyCsv(*dir_ / "s1" / "dispersion.csv").columns(),
            (std::vector<std::string>{"method", "dispersion_deg", "corrections", "status"}));
  const std::string md = rfutest::ReadFile(*dir_ / "s1" / "table1.md");
  EXPECT_THAT(md, ::testing::HasSubstr("| knee flex/ext | 3.0 ± 1.4 |"));
  EXPECT_THAT(eval::Table1Markdown(r, true), ::testing::HasSubstr("3.0 ± 1.4 (4.0 ± 0.5)"));
  // The same for any number of threads.
  eval::ScoreOptions one;
  one.jobs = 1;
  eval::RunScore(*dir_ / "d", est, *dir_ / "s1j1", false, one);
  for (const char* f :
       {"rmse.csv", "table1.csv", "anova.csv", "dispersion.csv", "correction_error.csv"}) {
    EXPECT_EQ(rfutest::ReadFile(*dir_ / "s1" / f), rfutest::ReadFile(*dir_ / "s1j1" / f)) << f;
  }
}

TEST_F(ScoreTest, RefusesEstimatesOfAnotherDatasetOrAnIncompleteOne) {
  const fs::path est = *dir_ / "e2";
  std::map<std::string, Planted> plant;
  plant["none"] = {{{"s01", 0.0}, {"s02", 0.0}}, 0.0};
  PlantEstimates(*dir_ / "d", est, {"none"}, plant);
  // A missing trial.
  auto j = nlohmann::json::parse(rfutest::ReadFile(est / "manifest.json"));
  j["trials"].erase(j["trials"].begin());
  dataset::WriteJsonFile(est / "manifest.json", j);
  try {
    eval::ScoreEstimates(*dir_ / "d", est);
    FAIL() << "accepted estimates without a trial";
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("field 'trials': trial 's01_t1'"));
  }
  j["complete"] = false;
  dataset::WriteJsonFile(est / "manifest.json", j);
  EXPECT_THROW(eval::ScoreEstimates(*dir_ / "d", est), dataset::FormatError);
  // Fewer rows than the dataset.
  PlantEstimates(*dir_ / "d", est, {"none"}, plant);
  const fs::path f = est / "s02_t2" / "knee_none.csv";
  std::string text = rfutest::ReadFile(f);
  text.resize(text.rfind('\n', text.size() - 2) + 1);
  rfutest::WriteFile(f, text);
  try {
    eval::ScoreEstimates(*dir_ / "d", est);
    FAIL() << "accepted a short estimate file";
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("knee_none.csv"));
  }
}

// A copy of the dataset `from` with an optical reference in every trial: omc_angles.csv at the
// angles.csv sample times (`keep_rows`: only the first that many), the truth plus, per axis,
// `offset_deg` (flexion, adduction, rotation).
void PlantOmc(const fs::path& from, const fs::path& to, const std::array<double, 3>& offset_deg,
              std::size_t keep_rows = 0) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  const dataset::Manifest m = dataset::ReadManifest(to);
  for (const auto& info : m.trials) {
    const dataset::TrialData td = dataset::ReadTrial(m, info);
    dataset::CsvWriter w(info.dir / "omc_angles.csv", td.angles.columns);
    const std::size_t n = keep_rows ? keep_rows : td.angles.rows();
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> row;
      for (const auto& c : td.angles.columns) {
        const double v = td.angles.Col(c)[i];
        const double off = c == "t_s"                                   ? 0.0
                           : c.find("_flexion_") != std::string::npos   ? offset_deg[0]
                           : c.find("_adduction_") != std::string::npos ? offset_deg[1]
                                                                        : offset_deg[2];
        row.push_back(v + off);
      }
      w.Row(row);
    }
    w.Close();
  }
}

TEST_F(ScoreTest, APlantedOpticalReferenceGivesItsKnownRmseAndLeavesTheTruthsAlone) {
  // Estimates: truth + off (flexion), truth - off/2 (adduction), truth (rotation); the OMC: truth
  // + (1, 0, -0.5). Against the OMC: |off - 1|, off/2, 0.5; against the truth as before; the OMC's
  // own error (1, 0, 0.5).
  const std::array<double, 3> omc_off = {1.0, 0.0, -0.5};
  PlantOmc(*dir_ / "d", *dir_ / "d_omc", omc_off);
  const fs::path est = *dir_ / "e_omc";
  std::map<std::string, Planted> plant;
  plant["static"] = {{{"s01", 2.0}, {"s02", 4.0}}, 3.0};
  plant["yi2021"] = {{{"s01", 1.0}, {"s02", 1.5}}, 0.5};
  PlantEstimates(*dir_ / "d_omc", est, {"static", "yi2021"}, plant);
  const eval::ScoreResult r = eval::RunScore(*dir_ / "d_omc", est, *dir_ / "s_omc", false);
  ASSERT_TRUE(r.has_omc);
  ASSERT_EQ(r.rmse.size(), 2u * 4u * 3u * 3u * 2u);  // both references
  std::size_t n_truth = 0, n_omc = 0;
  for (const auto& row : r.rmse) {
    const double off = plant.at(row.method).offset_deg.at(row.subject);
    const double est_off = row.axis == "flexion" ? off : row.axis == "adduction" ? -off / 2 : 0.0;
    const double ref_off = row.reference == "omc" ? (row.axis == "flexion"     ? omc_off[0]
                                                     : row.axis == "adduction" ? omc_off[1]
                                                                               : omc_off[2])
                                                  : 0.0;
    EXPECT_NEAR(row.rmse_deg, std::abs(est_off - ref_off), 1e-9)
        << row.trial << " " << row.joint << " " << row.axis << " " << row.method << " "
        << row.reference;
    (row.reference == "omc" ? n_omc : n_truth) += 1;
  }
  EXPECT_EQ(n_truth, n_omc);
  // Table 1 against the truth is the dataset-without-OMC's; against the OMC its own means.
  const eval::ScoreResult plain = eval::ScoreEstimates(*dir_ / "d", est);
  ASSERT_EQ(plain.table1.size(), r.table1.size());
  for (std::size_t i = 0; i < r.table1.size(); ++i) {
    EXPECT_EQ(r.table1[i].mean_deg, plain.table1[i].mean_deg);
    EXPECT_EQ(r.table1[i].sd_deg, plain.table1[i].sd_deg);
  }
  ASSERT_EQ(r.table1_omc.size(), r.table1.size());
  for (const auto& c : r.table1_omc) {
    if (c.axis != "flexion") continue;
    const double a = plant.at(c.method).offset_deg.at("s01") - 1.0,
                 b = plant.at(c.method).offset_deg.at("s02") - 1.0;
    EXPECT_NEAR(c.mean_deg, (std::abs(a) + std::abs(b)) / 2, 1e-9) << c.joint << " " << c.method;
  }
  // The ANOVA against the OMC, on the groups {|2-1|, |4-1|} and {|1-1|, |1.5-1|}: means 2 and 0.25,
  // grand mean 1.125; against the truth as without the OMC.
  ASSERT_EQ(r.anova_omc.size(), r.anova.size());
  ASSERT_EQ(plain.anova.size(), r.anova.size());
  for (std::size_t i = 0; i < r.anova.size(); ++i) {
    EXPECT_EQ(r.anova[i].anova.f, plain.anova[i].anova.f);
    EXPECT_EQ(r.anova[i].reference, "truth");
    const eval::AnovaRow& a = r.anova_omc[i];
    EXPECT_EQ(a.reference, "omc");
    if (a.axis != "flexion") continue;
    ASSERT_TRUE(a.anova.defined());
    const double ss_between = 2 * (std::pow(2.0 - 1.125, 2) + std::pow(0.25 - 1.125, 2));
    const double ss_within = 2 * 1.0 + 2 * 0.0625;
    EXPECT_NEAR(a.anova.f, ss_between / (ss_within / 2), 1e-9) << a.joint;
  }
  const std::string anova_csv = rfutest::ReadFile(*dir_ / "s_omc" / "anova.csv");
  EXPECT_THAT(anova_csv, ::testing::HasSubstr("\nknee,flexion,omc,"));
  EXPECT_THAT(anova_csv, ::testing::HasSubstr("\nknee,flexion,truth,"));
  ASSERT_EQ(r.omc_error.size(), 4u * 3u * 3u);
  for (const auto& e : r.omc_error) {
    const double want = e.axis == "flexion" ? 1.0 : e.axis == "adduction" ? 0.0 : 0.5;
    EXPECT_NEAR(e.rmse_deg, want, 1e-9) << e.trial << " " << e.joint << " " << e.axis;
  }
  ASSERT_EQ(r.omc_error_table.size(), 9u);
  for (const auto& c : r.omc_error_table) {
    EXPECT_NEAR(c.mean_deg, c.axis == "flexion" ? 1.0 : c.axis == "adduction" ? 0.0 : 0.5, 1e-9);
    EXPECT_NEAR(c.sd_deg, 0.0, 1e-9);
  }
  // The files: both references in rmse.csv and table1.csv, the OMC's own error, the tables with
  // the paper's figures beside the OMC's.
  const eval::TidyCsv rmse = eval::ReadTidyCsv(*dir_ / "s_omc" / "rmse.csv");
  EXPECT_EQ(rmse.rows(), r.rmse.size());
  const std::string t1 = rfutest::ReadFile(*dir_ / "s_omc" / "table1.csv");
  EXPECT_THAT(t1, ::testing::HasSubstr("\nknee,flexion,static,truth,3,"));
  EXPECT_THAT(t1, ::testing::HasSubstr("\nknee,flexion,static,omc,2,"));  // |2-1|, |4-1|
  const eval::TidyCsv oe = eval::ReadTidyCsv(*dir_ / "s_omc" / "omc_error.csv");
  EXPECT_EQ(oe.columns(),
            (std::vector<std::string>{"subject", "trial", "joint", "axis", "rmse_deg"}));
  EXPECT_EQ(oe.rows(), r.omc_error.size());
  const std::string md = rfutest::ReadFile(*dir_ / "s_omc" / "table1.md");
  EXPECT_THAT(md, ::testing::HasSubstr("| knee flex/ext | 3.0 ± 1.4 | 1.2 ± 0.4 |"));
  EXPECT_THAT(md, ::testing::HasSubstr("against the optical reference"));
  EXPECT_THAT(md, ::testing::HasSubstr("| knee flex/ext | 2.0 ± 1.4 (4.0 ± 0.5) |"));
  EXPECT_THAT(md,
              ::testing::HasSubstr("| knee flex/ext | 1.0 ± 0.0 |\n| knee ab/add | 0.0 ± 0.0 |\n"));
  EXPECT_THAT(md, ::testing::HasSubstr("| knee int/ext | 0.5 ± 0.0 |"));
  const std::string summary = eval::WalkingSummaryText(r);
  EXPECT_THAT(summary, ::testing::HasSubstr("against the optical reference"));
  EXPECT_THAT(summary, ::testing::HasSubstr("own RMSE against the truth"));
  eval::WalkingReportInfo info;
  info.figures = false;
  eval::WriteWalkingReport(r, info, *dir_ / "s_omc");
  const std::string report = rfutest::ReadFile(*dir_ / "s_omc" / "report.md");
  EXPECT_THAT(report, ::testing::HasSubstr("## Table 1: joint angle RMSE against the truth [deg]"));
  EXPECT_THAT(report, ::testing::HasSubstr("## Table 1 against the optical reference [deg]"));
  EXPECT_THAT(report, ::testing::HasSubstr("| knee flex/ext | 2.0 ± 1.4 (4.0 ± 0.5) |"));
  EXPECT_THAT(report,
              ::testing::HasSubstr("## The optical reference's own error against the truth"));
  EXPECT_THAT(report, ::testing::HasSubstr("`omc_error.csv`"));
  // The ANOVA stays against the truth.
  for (std::size_t i = 0; i < r.anova.size(); ++i)
    EXPECT_EQ(r.anova[i].anova.f, plain.anova[i].anova.f);
}

TEST_F(ScoreTest, AnOpticalReferenceThatIsShortOrMissingInSomeTrialsIsRefused) {
  // omc_angles.csv ending before the walking phase does.
  PlantOmc(*dir_ / "d", *dir_ / "d_short", {0, 0, 0}, 20);
  const fs::path est = *dir_ / "e_short";
  std::map<std::string, Planted> plant;
  plant["none"] = {{{"s01", 0.0}, {"s02", 0.0}}, 0.0};
  PlantEstimates(*dir_ / "d_short", est, {"none"}, plant);
  try {
    eval::ScoreEstimates(*dir_ / "d_short", est);
    FAIL() << "accepted a short optical reference";
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("omc_angles.csv: column 'hip_flexion_deg'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("is outside it"));
  }
  // One trial without it.
  PlantOmc(*dir_ / "d", *dir_ / "d_mixed", {0, 0, 0});
  fs::remove(*dir_ / "d_mixed" / "trials" / "s02_t1" / "omc_angles.csv");
  try {
    eval::ScoreEstimates(*dir_ / "d_mixed", est);
    FAIL() << "accepted an optical reference in some trials only";
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("trial 's02_t1' has no omc_angles.csv"));
  }
}

TEST_F(ScoreTest, AnErrorFreeOmcAtItsOwnRateScoresLikeTheTruth) {
  // simgen's OMC with every error off, at 100 Hz, driven by the dataset's own angles (cubic
  // between the IMU-rate samples; the pelvis at rest, which no joint angle sees): scored at the
  // IMU times it must agree with the truth up to the two resamplings.
  const fs::path data = *dir_ / "d_sim_omc";
  fs::remove_all(data);
  fs::copy(*dir_ / "d", data, fs::copy_options::recursive);
  const dataset::Manifest m = dataset::ReadManifest(data);
  const fs::path kModelFile = fs::path(rfulab::kModelsDir) / "lower_limb.xml";
  const simgen::MjModelPtr model = simgen::LoadModel(kModelFile);
  for (const auto& info : m.trials) {
    const dataset::TrialData td = dataset::ReadTrial(m, info);
    const auto& t = td.angles.Col("t_s");
    const std::vector<std::string> cols = {
        "hip_flexion_deg",   "hip_adduction_deg",   "hip_rotation_deg",
        "knee_flexion_deg",  "knee_adduction_deg",  "knee_rotation_deg",
        "ankle_flexion_deg", "ankle_adduction_deg", "ankle_rotation_deg"};
    simgen::OmcTrialSpec spec;
    spec.model = model.get();
    const simgen::LimbLayout layout = simgen::LimbQposLayout(model.get(), kModelFile);
    spec.position = [&](double time, double* q) {
      std::fill(q, q + model->nq, 0.0);
      for (std::size_t j = 0; j < cols.size(); ++j) {
        const double deg = eval::InterpolateCubic(t, td.angles.Col(cols[j]), {time})[0];
        // qpos: knee flexion negated; the joints from hip_flexion on (kLimbDofs[6..14]).
        q[static_cast<std::size_t>(layout.adr[6 + j])] = rfu::DegToRad(j == 3 ? -deg : deg);
      }
    };
    spec.duration_s = t.back();
    simgen::WriteOmcTrial(simgen::OmcParams::Exact(), spec, info.dir);
  }
  const fs::path est = *dir_ / "e_sim_omc";
  std::map<std::string, Planted> plant;
  plant["static"] = {{{"s01", 2.0}, {"s02", 4.0}}, 3.0};
  PlantEstimates(data, est, {"static"}, plant);
  const eval::ScoreResult r = eval::ScoreEstimates(data, est);
  ASSERT_TRUE(r.has_omc);
  // 100 Hz of a gait signal read back at the IMU times: below 1e-3 deg measured (knee flexion).
  constexpr double kResampleTol = 0.005;
  for (const auto& e : r.omc_error) {
    EXPECT_LT(e.rmse_deg, kResampleTol) << e.joint << " " << e.axis;
  }
  ASSERT_EQ(r.table1_omc.size(), r.table1.size());
  for (std::size_t i = 0; i < r.table1.size(); ++i)
    EXPECT_NEAR(r.table1_omc[i].mean_deg, r.table1[i].mean_deg, kResampleTol);
}

TEST(InterpolateCubic, ExactAtTheSamplesAndForQuadraticsAndCloseForGait) {
  // A 100 Hz source read at 74 Hz-like instants.
  std::vector<double> ts, quad, gait;
  auto g = [](double t) {
    return 30 * std::sin(2 * std::numbers::pi * 0.9 * t) +
           8 * std::sin(2 * std::numbers::pi * 2.7 * t + 1) +
           2 * std::sin(2 * std::numbers::pi * 5.4 * t + 2);
  };
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    ts.push_back(t);
    quad.push_back(3 - 2 * t + 0.7 * t * t);
    gait.push_back(g(t));
  }
  std::vector<double> at;
  for (int k = 0; k * 0.0135 <= 5.0; ++k) at.push_back(k * 0.0135);
  const std::vector<double> q = eval::InterpolateCubic(ts, quad, at);
  const std::vector<double> y = eval::InterpolateCubic(ts, gait, at);
  double worst = 0;
  for (std::size_t k = 0; k < at.size(); ++k) {
    if (at[k] > 0.01 && at[k] < 4.99) {  // the ends' one-sided slopes are first order
      EXPECT_NEAR(q[k], 3 - 2 * at[k] + 0.7 * at[k] * at[k], 1e-12) << at[k];
    }
    worst = std::max(worst, std::abs(y[k] - g(at[k])));
  }
  EXPECT_LT(worst, 0.01);  // deg, for gait-like content up to 5.4 Hz at 100 Hz
  EXPECT_EQ(eval::InterpolateCubic(ts, gait, ts), gait);  // the samples themselves
  // Outside the span (beyond 1e-9 s) and bad sources: NaN.
  const std::vector<double> out = eval::InterpolateCubic(ts, gait, {-0.001, 5.0 + 1e-10, 5.01});
  EXPECT_TRUE(std::isnan(out[0]));
  EXPECT_FALSE(std::isnan(out[1]));
  EXPECT_TRUE(std::isnan(out[2]));
  EXPECT_TRUE(std::isnan(eval::InterpolateCubic({0.0}, {1.0}, {0.0})[0]));
  EXPECT_TRUE(std::isnan(eval::InterpolateCubic({0.0, 0.0}, {1.0, 2.0}, {0.0})[0]));
}

TEST_F(ScoreTest, AlignmentSummaryReadsSummaryJsonAndRefusesBadFieldsByName) {
  const fs::path est = *dir_ / "e_align";
  const auto m = dataset::ReadManifest(*dir_ / "d");
  const auto write_all = [&](const nlohmann::json& summary) {
    for (const auto& t : m.trials) {
      fs::create_directories(est / t.id);
      dataset::WriteJsonFile(est / t.id / "summary.json", summary);
    }
  };
  write_all({{"alignments",
              {{"thigh", {{"method", "functional, gravity"}, {"error_deg", 1.25}}},
               {"shank", {{"method", "none"}}}}}});
  const fs::path out = *dir_ / "align_out";
  fs::create_directories(out);
  eval::WriteAlignmentSummary(*dir_ / "d", est, out);
  const std::string csv = rfutest::ReadFile(out / "alignment.csv");
  EXPECT_THAT(csv, ::testing::HasSubstr("s01,s01_t1,thigh,functional; gravity,1.25\n"));
  EXPECT_THAT(csv, ::testing::Not(::testing::HasSubstr("shank")));  // no error_deg: not listed
  const std::vector<std::pair<nlohmann::json, std::string>> bad = {
      {nlohmann::json::array({1}),
       "field '(top level)': value [...] (an array of 1): expected an object"},
      {{{"alignments", 3}}, "field 'alignments': value 3"},
      {{{"alignments", {{"thigh", "x"}}}}, "field 'alignments.thigh': value \"x\""},
      {{{"alignments", {{"thigh", {{"error_deg", "1"}}}}}},
       "field 'alignments.thigh.error_deg': value \"1\": expected a number"},
      {{{"alignments", {{"thigh", {{"error_deg", 1.0}, {"method", 2}}}}}},
       "field 'alignments.thigh.method': value 2"},
  };
  for (const auto& [summary, want] : bad) {
    write_all(summary);
    try {
      eval::WriteAlignmentSummary(*dir_ / "d", est, out);
      ADD_FAILURE() << "accepted " << summary.dump();
    } catch (const dataset::FormatError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("summary.json: " + want)) << summary.dump();
    }
  }
}

TEST_F(ScoreTest, RealEstimatesOfTheTruthFilterHaveNoCorrectionErrorWithoutCorrection) {
  // Estimated by the pipeline with the truth pseudo-filter: E = W for every IMU, the ideal
  // correction is the identity, so `none` is exactly right and every other method's error is its
  // own.
  eval::EstimateOptions o;
  o.filter.name = "truth";
  o.methods = {"none", "gravity"};
  const fs::path est = *dir_ / "e3";
  eval::RunEstimate(*dir_ / "d", est, o);
  const eval::ScoreResult r = eval::ScoreEstimates(*dir_ / "d", est);
  for (const auto& c : r.correction_error) {
    if (c.method == "none")
      EXPECT_LT(c.rmse_deg, 1e-5) << c.trial << " " << c.pair;
    else
      EXPECT_GT(c.rmse_deg, 0.0);
  }
}

// One subject with one trial: the ANOVA has no within-group freedom (n = k) and a per-joint
// dispersion has one correction (S*T - 1 = 0). No file may hold "nan": the cells are empty and a
// status says why (docs/cli.md "Undefined figures", docs/evaluation.md).
TEST(ScoreUndefined, OneSubjectOneTrialGivesStatusesNotNan) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 2\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
         "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  std::map<std::string, Planted> plant;
  plant["none"] = {{{"s01", 1.0}}, 1.0};
  plant["static"] = {{{"s01", 2.0}}, 2.0};
  PlantEstimates(dir / "d", dir / "e", {"none", "static"}, plant);
  const eval::ScoreResult r = eval::RunScore(dir / "d", dir / "e", dir / "s", false);
  ASSERT_FALSE(r.anova.empty());
  for (const auto& a : r.anova) EXPECT_EQ(a.anova.status, eval::AnovaStatus::kNoWithinGroupFreedom);
  // Table 1's SD over one subject: an empty cell and a status, "n/a" in the Markdown.
  ASSERT_FALSE(r.table1.empty());
  for (const auto& c : r.table1) EXPECT_FALSE(c.sd_defined()) << c.joint << c.axis << c.method;
  const std::string t1 = rfutest::ReadFile(dir / "s" / "table1.csv");
  EXPECT_THAT(
      t1, ::testing::HasSubstr("joint,axis,method,reference,mean_deg,sd_deg,subjects,status\n"));
  EXPECT_THAT(t1, ::testing::HasSubstr("knee,flexion,none,truth,1,,1,one_subject\n"));
  EXPECT_THAT(rfutest::ReadFile(dir / "s" / "table1.md"), ::testing::HasSubstr("1.0 ± n/a"));
  for (const auto& d : r.dispersion) {
    // Per joint one correction: undefined. Pooled over the three joints: three corrections, each
    // its own subject mean, so chi = 0 (defined, and documented as saying nothing).
    if (d.pair == "all") {
      EXPECT_EQ(d.dispersion.status, eval::DispersionStatus::kOk) << d.method;
      EXPECT_EQ(d.dispersion.corrections, 3);
      EXPECT_NEAR(d.dispersion.deg, 0.0, 1e-6);
    } else {
      EXPECT_EQ(d.dispersion.status, eval::DispersionStatus::kFewerThanTwoCorrections)
          << d.pair << d.method;
    }
  }
  for (const auto& e : fs::recursive_directory_iterator(dir / "s")) {
    if (!e.is_regular_file()) continue;
    // "nan" as a word, any case (not inside a longer word).
    std::string text = rfutest::ReadFile(e.path());
    for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto word = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
    };
    for (auto at = text.find("nan"); at != std::string::npos; at = text.find("nan", at + 1)) {
      const bool alone =
          (at == 0 || !word(text[at - 1])) && (at + 3 == text.size() || !word(text[at + 3]));
      EXPECT_FALSE(alone) << e.path() << " at byte " << at;
    }
  }
  const std::string anova = rfutest::ReadFile(dir / "s" / "anova.csv");
  EXPECT_THAT(anova, ::testing::HasSubstr("knee,flexion,truth,,0,0,,no_within_group_freedom,"));
  const std::string disp = rfutest::ReadFile(dir / "s" / "dispersion_pair.csv");
  EXPECT_THAT(disp, ::testing::HasSubstr("knee,static,,1,fewer_than_two_corrections\n"));
}

}  // namespace
