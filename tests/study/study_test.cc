// The walking study end to end on a tiny scenario: every result file, Tables 1 and 2 beside the paper's, the
// same bytes for any number of threads, and the dataset removed unless asked to keep it.

#include <fstream>

#include "simgen/scenario.h"
#include "study/study.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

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
  for (const char* f : {"rmse.csv", "table1.csv", "table1.md", "anova.csv", "posthoc.csv", "dispersion.csv",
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
  // One thread, no figures, data kept: the tables are the same bytes.
  o.jobs = 1;
  o.figures = false;
  o.keep_data = true;
  study::RunStudy(sc, dir / "r1", o);
  for (const char* f : {"rmse.csv", "table1.csv", "anova.csv", "posthoc.csv", "dispersion.csv", "correction_error.csv",
                        "curves.csv", "deviation_curves.csv"}) {
    EXPECT_EQ(rfutest::ReadFile(dir / "r" / f), rfutest::ReadFile(dir / "r1" / f)) << f;
  }
  EXPECT_TRUE(fs::exists(dir / "r1" / "dataset" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "r1" / "estimates" / "manifest.json"));
  // An existing output is refused without overwrite.
  EXPECT_THROW(study::RunStudy(sc, dir / "r1", o), std::exception);
}

}  // namespace
