// The walking study end to end on a tiny scenario: every result file, Tables 1 and 2 beside the
// paper's, the same bytes for any number of threads, and the dataset removed unless asked to keep
// it.

#include "study/study.h"

#include <fstream>

#include "dataset/dataset.h"
#include "dataset/imu_csv.h"
#include "estimate/estimate.h"
#include "eval/score.h"
#include "eval/tidy_csv.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const char* kTiny =
    "name: tiny_walk\nkind: walking\nseed: 8\nsubjects: 2\ntrials: 2\nduration_s: 3\n"
    "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";

TEST(WalkingStudy, WritesTablesReportAndFiguresAndTheSameBytesForAnyThreads) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "w.yaml", kTiny);
  const simgen::Scenario sc = simgen::LoadScenario(dir / "w.yaml");
  study::StudyOptions o;
  o.jobs = 2;
  const std::string text = study::RunStudy(sc, dir / "r", o);
  EXPECT_THAT(text, HasSubstr("Table 1"));
  EXPECT_THAT(text, HasSubstr("(4.0 ± 0.5)"));  // the paper's knee flexion, static
  EXPECT_THAT(text, HasSubstr("| yi2021 |"));
  EXPECT_THAT(text, HasSubstr("2.89"));  // the paper's Table 2, yi2021
  for (const char* f :
       {"rmse.csv", "table1.csv", "table1.md", "anova.csv", "posthoc.csv", "dispersion.csv",
        "correction_error.csv", "curves.csv", "deviation_curves.csv", "alignment.csv", "report.md",
        "paper_table1.csv", "joint_angles.png", "deviation.png", "rmse_bars.png"}) {
    EXPECT_TRUE(fs::exists(dir / "r" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "r" / "dataset"));
  EXPECT_FALSE(fs::exists(dir / "r" / "estimates"));
  EXPECT_FALSE(fs::exists(dir / "r.partial"));
  const std::string report = rfutest::ReadFile(dir / "r" / "report.md");
  EXPECT_THAT(report, HasSubstr("## Table 2"));
  EXPECT_THAT(report, HasSubstr("![joint angles](joint_angles.png)"));
  // One thread, no figures, data kept (CSV files, the estimates written and read back, where the
  // first run kept HDF5 scratch and its estimates in memory): the tables are the same bytes.
  o.jobs = 1;
  o.figures = false;
  o.keep_data = true;
  study::RunStudy(sc, dir / "r1", o);
  for (const char* f :
       {"rmse.csv", "table1.csv", "anova.csv", "posthoc.csv", "dispersion.csv",
        "correction_error.csv", "curves.csv", "deviation_curves.csv", "alignment.csv"}) {
    EXPECT_EQ(rfutest::ReadFile(dir / "r" / f), rfutest::ReadFile(dir / "r1" / f)) << f;
  }
  EXPECT_TRUE(fs::exists(dir / "r1" / "dataset" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "r1" / "dataset" / "trials"));  // CSV, as asked
  EXPECT_TRUE(fs::exists(dir / "r1" / "estimates" / "manifest.json"));
  // An existing output is refused without overwrite.
  EXPECT_THROW(study::RunStudy(sc, dir / "r1", o), std::exception);
}

// The identity test (issue #30): the methods on exact orientations, first trial of each subject.
// Independent answers: `none` is the identity, so its correction is 0; and every figure equals
// what `estimate --filter truth` and `score` give on those trials, where score measures the angle
// to the ideal correction it computes from the simulated orientations (not assumed the identity).
TEST(WalkingStudy, TheIdentityTestIsEachMethodsCorrectionOnExactOrientations) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "w.yaml", kTiny);
  const simgen::Scenario sc = simgen::LoadScenario(dir / "w.yaml");
  study::StudyOptions o;
  o.figures = false;
  o.keep_data = true;
  study::RunStudy(sc, dir / "r", o);
  EXPECT_THAT(rfutest::ReadFile(dir / "r" / "report.md"), HasSubstr("## Identity test"));
  const eval::TidyCsv t = eval::ReadTidyCsv(dir / "r" / "identity_test.csv");
  ASSERT_EQ(t.columns(), (std::vector<std::string>{"method", "joint", "trials",
                                                   "correction_error_deg", "status"}));
  const dataset::Manifest m = dataset::ReadManifest(dir / "r" / "dataset");
  dataset::Manifest firsts = m;
  firsts.trials.clear();
  std::set<std::string> subjects;
  for (const auto& info : m.trials) {
    if (subjects.insert(*info.subject).second) firsts.trials.push_back(info);
  }
  ASSERT_GE(firsts.trials.size(), 2u);
  ASSERT_LT(firsts.trials.size(), m.trials.size());  // the test uses a subset
  eval::EstimateOptions e;
  e.filter.name = "truth";
  const eval::ScoreResult r = eval::ScoreEstimates(firsts, eval::EstimateDataset(firsts, e));
  int rows = 0;
  for (const auto& row : t.cells()) {
    const std::string &method = row[0], &joint = row[1];
    if (row[4] != "ok") continue;
    const double got = std::stod(row[3]);
    double sum = 0.0;
    int n = 0;
    for (const auto& c : r.correction_error) {
      if (c.method == method && c.pair == joint) sum += c.rmse_deg, ++n;
    }
    ASSERT_EQ(n, static_cast<int>(firsts.trials.size())) << method << " " << joint;
    EXPECT_NEAR(got, sum / n, 1e-9 * (1.0 + got)) << method << " " << joint;
    if (method == "none") {
      EXPECT_LT(got, 1e-9) << joint;
    }
    ++rows;
  }
  EXPECT_GE(rows, 3 * 5);
}

// A magnetometer at a quarter of the IMU rate (imu.mag_sample_period_ms = 4 x 13.5 ms): a quarter
// of the rows
// (+-1) hold a field sample and the others nan; the field samples are exactly the full-rate
// dataset's readings at those rows (the same seeds, the same error draws) and every other column is
// the same bytes; estimate and the study run on it, with a 9D and a 6D filter.
// A study driven by the user's motion file names it, and sets no paper figures beside its tables
// (the paper's are for its level-walking protocol).
TEST(WalkingStudy, AMotionFileStudyNamesTheFileAndShowsNoPaperFigures) {
  rfutest::TempDir dir;
  {
    std::ofstream mot(dir / "squat.mot");
    mot << "squat\nnRows=201\nnColumns=3\ninDegrees=yes\nendheader\ntime\thip_flexion_r\tknee_"
           "angle_r\n";
    for (int i = 0; i <= 200; ++i) {
      const double t = 0.01 * i;
      mot << t << '\t' << 40 * (1 - std::cos(M_PI * t)) << '\t' << -45 * (1 - std::cos(M_PI * t))
          << '\n';
    }
  }
  rfutest::WriteFile(dir / "w.yaml",
                     "name: squats\nkind: walking\nseed: 8\nsubjects: 1\ntrials: 1\n"
                     "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: "
                     "0.5, motion_file: squat.mot}\n");
  study::StudyOptions o;
  o.figures = false;
  const std::string text = study::RunStudy(simgen::LoadScenario(dir / "w.yaml"), dir / "r", o);
  EXPECT_THAT(text, Not(HasSubstr("(paper)")));
  EXPECT_THAT(text, Not(HasSubstr("(4.0 ± 0.5)")));  // the paper's knee flexion, static
  const std::string report = rfutest::ReadFile(dir / "r" / "report.md");
  EXPECT_THAT(report, HasSubstr("# Study of the motion file `squat.mot`"));
  EXPECT_THAT(report, Not(HasSubstr("(4.0 ± 0.5)")));
}

TEST(MagnetometerRate, AQuarterRateMagnetometerWritesNanRowsAndTheStudyRunsOnIt) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "full.yaml", kTiny);
  rfutest::WriteFile(dir / "quarter.yaml",
                     std::string(kTiny) + "imu: {mag_sample_period_ms: 54}\n");
  const simgen::Scenario full = simgen::LoadScenario(dir / "full.yaml");
  const simgen::Scenario quarter = simgen::LoadScenario(dir / "quarter.yaml");
  EXPECT_EQ(full.imu.mag_sample_period_ms, full.imu.sample_period_ms);  // the default
  simgen::GenerateDataset(full, dir / "d_full");
  simgen::GenerateDataset(quarter, dir / "d_quarter");
  const dataset::Manifest m = dataset::ReadManifest(dir / "d_quarter");
  const dataset::TrialInfo& trial = m.trials.front();
  for (const char* imu : {"pelvis", "thigh", "shank", "foot"}) {
    const fs::path rel = fs::relative(trial.dir, dir / "d_quarter") / (std::string(imu) + ".csv");
    const dataset::ImuRecording q = dataset::ReadImuCsv(dir / "d_quarter" / rel);
    const dataset::ImuRecording f = dataset::ReadImuCsv(dir / "d_full" / rel);
    ASSERT_EQ(q.imu.size(), f.imu.size());
    std::size_t with_field = 0;
    for (std::size_t i = 0; i < q.imu.size(); ++i) {
      ASSERT_EQ(q.imu.gyr[i], f.imu.gyr[i]) << imu << " row " << i;
      ASSERT_EQ(q.imu.acc[i], f.imu.acc[i]) << imu << " row " << i;
      if (i % 4 == 0) {
        ASSERT_EQ(q.imu.mag_uT[i], f.imu.mag_uT[i]) << imu << " row " << i;
        ++with_field;
      } else {
        ASSERT_TRUE(q.imu.mag_uT[i].array().isNaN().all()) << imu << " row " << i;
      }
    }
    const double n = static_cast<double>(q.imu.size());
    EXPECT_NEAR(static_cast<double>(with_field), n / 4.0, 1.0) << imu;
  }
  EXPECT_THAT(rfutest::ReadFile(dir / "d_quarter" / "manifest.json"),
              HasSubstr("\"mag_sample_period_ms\": 54"));
  for (const char* filter : {"robust", "robust_6d"}) {
    study::StudyOptions o;
    o.filter = filter;
    o.figures = false;
    const std::string text = study::RunStudy(quarter, dir / (std::string("r_") + filter), o);
    EXPECT_THAT(text, HasSubstr("Table 1")) << filter;
    EXPECT_TRUE(fs::exists(dir / (std::string("r_") + filter) / "rmse.csv")) << filter;
  }
}

}  // namespace

// A rig: a copy of the shipped arm scenario whose relative paths (the model, the motion) live
// elsewhere.
std::string ArmRig(double duration_s) {
  const fs::path shipped = fs::path(rfulab::kModelsDir).parent_path() / "simgen" / "scenarios";
  std::string text = rfutest::ReadFile(shipped / "arm_rig.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("model: ../../models/arm.xml",
          "model: " + (fs::path(rfulab::kModelsDir) / "arm.xml").string());
  replace("file: arm_motion.csv", "file: " + (shipped / "arm_motion.csv").string());
  replace("trials: 2", "trials: 2\nduration_s: " + std::to_string(duration_s));
  replace("{phase: activities, t_start_s: 6, t_end_s: 30}",
          "{phase: activities, t_start_s: 6, t_end_s: 9}");
  return text;
}

TEST(RigStudy, Table1OverTheRigsPairsWithTheMethodsThatNeedAHingeLeftOutOfTheOthers) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "arm.yaml", ArmRig(9.0));
  const simgen::Scenario sc = simgen::LoadScenario(dir / "arm.yaml");
  study::StudyOptions o;
  o.figures = false;
  const std::string text = study::RunStudy(sc, dir / "r", o);
  EXPECT_THAT(text, HasSubstr("| wrist pronation |"));
  EXPECT_THAT(text, HasSubstr("| shoulder abduction |"));
  EXPECT_THAT(text, HasSubstr("not run"));
  for (const char* f :
       {"rmse.csv", "table1.csv", "table1.md", "anova.csv", "dispersion.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir / "r" / f)) << f;
  }
  const std::string table1 = rfutest::ReadFile(dir / "r" / "table1.csv");
  EXPECT_THAT(table1, HasSubstr("elbow,flexion,yi2021,"));
  EXPECT_EQ(table1.find("shoulder,flexion,yi2021,"), std::string::npos);
  EXPECT_THAT(rfutest::ReadFile(dir / "r" / "report.md"), HasSubstr("--alignment truth"));
}
