// The gimbal study end to end on a small simulated dataset: the pipeline adds no error of its own
// (truth pseudo-filter), and a real filter on noisy, biased sensors shows deviations that vary over
// time.

#include "eval/gimbal_study.h"

#include <fstream>

#include "dataset/dataset.h"
#include "simgen/kinds/gimbal.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

class GimbalStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new rfutest::TempDir;
    std::ofstream(*dir_ / "s.yaml")
        << "name: study_test\nseed: 5\ntrials: 3\nduration_s: 30\nimu: {preset: mpu9250, "
           "clock_ppm_sigma: 0}\n"
           "analysis: {subset_s: 10}\nmotion:\n  j1: {rest_start_s: 2, active_min_s: 4, "
           "active_max_s: 8}\n"
           "  j2: {rest_start_s: 2, active_min_s: 4, active_max_s: 8}\n"
           "  j3: {rest_start_s: 2, active_min_s: 4, active_max_s: 8}\n";
    simgen::GenerateGimbalDataset(simgen::LoadScenario(*dir_ / "s.yaml"), *dir_ / "data");
  }
  static void TearDownTestSuite() { delete dir_; }
  static rfutest::TempDir* dir_;
};
rfutest::TempDir* GimbalStudy::dir_ = nullptr;

TEST_F(GimbalStudy, TruthPseudoFilterGivesDeviationsBelowFiveHundredthsOfADegree) {
  const fs::path out = *dir_ / "truth";
  fs::create_directories(out);
  eval::GimbalStudyOptions o;
  o.filter.name = "truth";
  o.subset_s = 10;
  o.make_figures = false;
  const auto study = eval::RunGimbalStudy(*dir_ / "data", out, o);
  ASSERT_EQ(study.trials.size(), 3u);
  // The only error left is the 14-bit encoder's quantisation (+-0.011 deg) in theta. (The scenario
  // turns the clock error off: a drifting IMU clock is a real timing error between IMU and encoder,
  // not the pipeline's.)
  constexpr double kPipelineTolDeg = 0.05;
  dataset::TableRules all_trials;  // t_s restarts with every trial
  all_trials.time_column = "";
  const auto series = dataset::ReadTable(out / "deviation_series.csv", all_trials);
  for (const char* c : {"alpha_deg", "beta_deg", "gamma_deg", "angle_deg"}) {
    for (const double v : series.Col(c)) ASSERT_LT(std::abs(v), kPipelineTolDeg) << c;
  }
  for (const auto& t : study.trials) {
    for (const double r : t.range_rad) EXPECT_LT(rfu::RadToDeg(r), kPipelineTolDeg);
  }
}

TEST_F(GimbalStudy, ComplementaryFilterOnNoisyBiasedSensorsGivesTimeVaryingDeviations) {
  const fs::path out = *dir_ / "cf";
  fs::create_directories(out);
  eval::GimbalStudyOptions o;
  o.filter.name = "complementary";
  o.subset_s = 10;
  o.make_figures = false;
  const auto study = eval::RunGimbalStudy(*dir_ / "data", out, o);
  double max_range = 0, max_ratio = 1;
  for (const auto& t : study.trials) {
    for (std::size_t a = 0; a < 3; ++a) {
      max_range = std::max(max_range, rfu::RadToDeg(t.range_rad[a]));
      const auto [mn, mx] =
          std::minmax_element(t.subset_rmse_rad[a].begin(), t.subset_rmse_rad[a].end());
      max_ratio = std::max(max_ratio, *mx / *mn);
    }
  }
  EXPECT_GT(max_range, 0.5);  // deg: non-zero deviations
  EXPECT_GT(max_ratio, 1.5);  // not constant in time: some subset's RMSE is 1.5x another's
  // The tidy files have the documented columns and one row per trial x subset x axis.
  std::ifstream in(out / "deviation.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "trial,subset,axis,rmse_deg");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 3 * 3 * 3);
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "estimates/trial01_imu2_q_ES.csv"));
}

TEST_F(GimbalStudy, TheTruthFilterOnARecordingWithoutTruthIsAnError) {
  const fs::path copy = *dir_ / "no_truth";
  fs::copy(*dir_ / "data", copy, fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(copy)) {
    if (e.path().filename().string().rfind("truth_", 0) == 0) fs::remove(e.path());
  }
  fs::create_directories(*dir_ / "nt");
  eval::GimbalStudyOptions o;
  o.filter.name = "truth";
  o.make_figures = false;
  o.subset_s = 10;
  try {
    eval::RunGimbalStudy(copy, *dir_ / "nt", o);
    FAIL();
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("truth"));
  }
}

}  // namespace

namespace {

// The realism calibration of issue "virtual IMUs" (docs/calibration.md): the shipped paper scenario
// with the trigno_avanti preset gives deviation ranges within a factor of 1.5 of the paper's
// (2.071, 6.836, 7.082 deg) and subset RMSEs that differ significantly on at least one axis. This
// is the acceptance criterion itself, so its tolerance is the criterion's; a change of the error
// model or the filter that breaks it must recalibrate and update docs/calibration.md.
TEST(GimbalStudyCalibration, PaperScenarioMatchesThePapersDeviationSizes) {
  rfutest::TempDir dir;
  const auto sc =
      simgen::LoadScenario(fs::path(RFULAB_SOURCE_DIR) / "simgen/scenarios/paper_gimbal.yaml");
  simgen::GenerateGimbalDataset(sc, dir / "data");
  fs::create_directories(dir / "r");
  eval::GimbalStudyOptions o;
  o.filter.name = sc.analysis.filter;
  o.filter.params = sc.analysis.filter_params;
  o.subset_s = sc.analysis.subset_s;
  o.make_figures = false;
  const auto study = eval::RunGimbalStudy(dir / "data", dir / "r", o);
  const double paper[3] = {2.071, 6.836, 7.082};
  double min_p = 1.0;
  for (std::size_t a = 0; a < 3; ++a) {
    std::vector<double> r;
    for (const auto& t : study.trials) r.push_back(rfu::RadToDeg(t.range_rad[a]));
    const double ratio = eval::Mean(r) / paper[a];
    EXPECT_GE(ratio, 1 / 1.5) << eval::kDeviationAxes[a];
    EXPECT_LE(ratio, 1.5) << eval::kDeviationAxes[a];
    ASSERT_TRUE(study.anova[a].defined());
    min_p = std::min(min_p, study.anova[a].p);
  }
  EXPECT_LT(min_p, 0.05);
}

}  // namespace
