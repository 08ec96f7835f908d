// The rfulab executable: exit status 2 and a one-line message naming file/field/value for bad
// input, nothing left behind that looks complete; the commands of the README work.

#include <sys/wait.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "run_rfulab.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using rfutest::Lines;
using rfutest::Rfulab;

const std::string kTiny =
    "name: cli\nseed: 2\ntrials: 1\nduration_s: 4\nanalysis: {subset_s: 2}\n"
    "motion:\n  j2: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}\n";

TEST(Cli, UnknownOptionAndMissingArgumentsExitWith2) {
  auto r = Rfulab("generate --bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  r = Rfulab("frobnicate");
  EXPECT_EQ(r.status, 2);
  r = Rfulab("");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Rfulab("--help").status, 0);
  EXPECT_EQ(Rfulab("--version").status, 0);
}

// An unknown subcommand is named, with the closest one where it is close, else with the list.
TEST(Cli, UnknownSubcommandSuggestsTheClosestOrListsThem) {
  auto r = Rfulab("genrate x.yaml --out o");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "rfulab: error: unknown subcommand 'genrate'; did you mean 'generate'?\n");
  r = Rfulab("swep s.yaml");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("unknown subcommand 'swep'; did you mean 'sweep'?"));
  r = Rfulab("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_THAT(r.output, HasSubstr("unknown subcommand 'frobnicate'; expected one of: generate, "
                                  "study, filter-eval, estimate, score, sweep, export, bench"));
}

TEST(Cli, MissingScenarioFileNamesIt) {
  rfutest::TempDir dir;
  const auto r =
      Rfulab("generate " + (dir / "nope.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("nope.yaml"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// filter-eval on a simulated dataset scores every IMU of every trial against its truth, with the
// parameters --filter-param sets; a bad one is one line, exit 2, nothing written. (The metric's
// closed forms are eval/filter_eval_test's.)
TEST(Cli, FilterEvalScoresASimulatedDatasetWithTheGivenParameters) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "g.yaml", kTiny + "imu: {preset: ideal}\n");
  const std::string d = (dir / "d").string(), o = (dir / "o").string();
  ASSERT_EQ(Rfulab("generate " + (dir / "g.yaml").string() + " --out " + d).status, 0);
  auto r = Rfulab("filter-eval " + d + " --out " + o +
                  " --filters madgwick,yi2018_6d --filter-param madgwick.beta=0");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string csv = rfutest::ReadFile(fs::path(o) / "filter_eval.csv");
  EXPECT_THAT(csv, HasSubstr("trial01/imu1,madgwick,9d,"));
  EXPECT_THAT(csv, HasSubstr("trial01/imu4,yi2018_6d,6d,,,"));
  EXPECT_EQ(Lines(csv), 1u + 4u * 2u) << csv;
  r = Rfulab("filter-eval " + d + " --out " + (dir / "o2").string() +
             " --filter-param madgwick.beta=-1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("madgwick.beta: value -1 is outside [0, 100]"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  r = Rfulab("estimate " + d + " --out " + (dir / "o3").string() + " --filter-param beta=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("expected FILTER.KEY=VALUE"));
  r = Rfulab("estimate " + d + " --out " + (dir / "o3").string() +
             " --filter madgwick --filter-param yi2018.c2=0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("the filter is 'madgwick', not 'yi2018'"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o2"));
  EXPECT_FALSE(fs::exists(dir / "o3"));
}

TEST(Cli, MalformedYamlAndBadValuesExitWith2AndOneLine) {
  rfutest::TempDir dir;
  std::ofstream(dir / "bad.yaml") << "trials: [1\n";
  auto r = Rfulab("study " + (dir / "bad.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("bad.yaml"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  std::ofstream(dir / "v.yaml") << "imu: {sample_period_ms: 0}\n";
  r = Rfulab("generate " + (dir / "v.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("imu.sample_period_ms"));
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(Cli, AModelThatFailsToLoadLeavesNothingBehind) {
  rfutest::TempDir dir;
  std::ofstream(dir / "broken.xml") << "<mujoco><worldbody><body></worldbody></mujoco>";
  std::ofstream(dir / "s.yaml") << kTiny << "model: broken.xml\n";
  const auto r = Rfulab("study " + (dir / "s.yaml").string() + " --out " + (dir / "res").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("broken.xml"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "res"));
  EXPECT_FALSE(fs::exists(dir / "res.partial"));
}

TEST(Cli, GenerateWritesAReadableDatasetAndRefusesToOverwriteSilently) {
  rfutest::TempDir dir;
  std::ofstream(dir / "s.yaml") << kTiny;
  const std::string out = (dir / "d").string();
  auto r = Rfulab("generate " + (dir / "s.yaml").string() + " --out " + out + " --seed 9");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto m = dataset::ReadManifest(out);
  EXPECT_EQ(m.json.at("scenario").at("seed"), 9);
  r = Rfulab("generate " + (dir / "s.yaml").string() + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--overwrite"));
  EXPECT_EQ(
      Rfulab("generate " + (dir / "s.yaml").string() + " --out " + out + " --overwrite").status, 0);
}

TEST(Cli, StudyWritesTheDocumentedFiles) {
  rfutest::TempDir dir;
  std::ofstream(dir / "s.yaml") << kTiny;
  const auto r = Rfulab("study " + (dir / "s.yaml").string() + " --out " + (dir / "r").string() +
                        " --filter truth --no-figures");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dalpha"));
  for (const char* f : {"deviation.csv", "deviation_range.csv", "anova.csv", "report.md",
                        "summary.txt", "dataset/manifest.json"}) {
    EXPECT_TRUE(fs::exists(dir / "r" / f)) << f;
  }
}

}  // namespace

namespace {

TEST(Cli, EstimateRunsAllMethodsOnAWalkingDatasetAndRefusesUnknownMethods) {
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml") << "kind: walking\nseed: 1\nsubjects: 1\ntrials: 1\nduration_s: 8\n"
                                   "walking: {static_s: 2, functional_s: 5, hip_abduction_s: 4}\n";
  ASSERT_EQ(
      Rfulab("generate " + (dir / "w.yaml").string() + " --out " + (dir / "d").string()).status, 0);
  auto r = Rfulab("estimate " + (dir / "d").string() + " --out " + (dir / "e").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "e/manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "e/s01_t1/knee_yi2021.csv"));
  r = Rfulab("estimate " + (dir / "d").string() + " --out " + (dir / "x").string() +
             " --methods static,nope");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("nope"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x"));
  r = Rfulab("estimate " + (dir / "missing").string() + " --out " + (dir / "y").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("missing"));
}

}  // namespace

namespace {

TEST(Cli, ScoreStudyAndSweepOnAWalkingScenarioAndQuietWhenNotOnATerminal) {
  rfutest::TempDir dir;
  const std::string tiny =
      "kind: walking\nseed: 4\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
      "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";
  rfutest::WriteFile(dir / "w.yaml", tiny);
  const std::string d = (dir / "d").string(), e = (dir / "e").string();
  ASSERT_EQ(Rfulab("generate " + (dir / "w.yaml").string() + " --out " + d).status, 0);
  ASSERT_EQ(
      Rfulab("estimate " + d + " --out " + e + " --methods none,gravity --filter truth").status, 0);
  auto r = Rfulab("score " + d + " " + e + " --out " + (dir / "s").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("| knee flex/ext |"));
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "progress printed to a pipe";
  EXPECT_TRUE(fs::exists(dir / "s" / "correction_error.csv"));
  // Scoring a gimbal dataset is refused with the reason.
  rfutest::WriteFile(dir / "g.yaml", kTiny);
  ASSERT_EQ(
      Rfulab("generate " + (dir / "g.yaml").string() + " --out " + (dir / "gd").string()).status,
      0);
  r = Rfulab("score " + (dir / "gd").string() + " " + e + " --out " + (dir / "gs").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("field 'pairs'"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_FALSE(fs::exists(dir / "gs"));
  // The walking study.
  r = Rfulab("study " + (dir / "w.yaml").string() + " --out " + (dir / "r").string() +
             " --no-figures --jobs 1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Table 2"));
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "r" / "report.md"));
  // A sweep, then a bad shard and a directory of another sweep.
  rfutest::WriteFile(
      dir / "s.yaml",
      "base: w.yaml\nmethods: [none]\naxes:\n  - key: imu.preset\n    values: [ideal, mpu9250]\n");
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw").string() +
             " --no-figures");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 jobs; ran 2"));
  EXPECT_TRUE(fs::exists(dir / "sw" / "results.csv"));
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw").string() +
             " --no-figures");
  EXPECT_THAT(r.output, HasSubstr("ran 0, already done 2"));
  // A job file cut at a row boundary: --merge refuses it (exit 2, one line naming the file and
  // the counts) and writes nothing; a normal run redoes the job.
  const fs::path job = dir / "sw" / "jobs" / "job00001.csv";
  const std::string text = rfutest::ReadFile(job);
  rfutest::WriteFile(job, text.substr(0, text.find('\n', text.find('\n') + 1) + 1));
  fs::remove(dir / "sw" / "results.csv");
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw").string() +
             " --merge --no-figures");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr(job.string() + ": rows: 1 found, 12 recorded in job00001.csv.json"));
  EXPECT_FALSE(fs::exists(dir / "sw" / "results.csv"));
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw").string() +
             " --no-figures");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ran 1 (1 redone: a result file without or against its record)"));
  EXPECT_EQ(rfutest::ReadFile(job), text);
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw2").string() +
             " --shard 3/2");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--shard: value '3/2'"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
  rfutest::WriteFile(
      dir / "s.yaml",
      "base: w.yaml\nmethods: [none]\naxes:\n  - key: imu.preset\n    values: [ideal]\n");
  r = Rfulab("sweep " + (dir / "s.yaml").string() + " --out " + (dir / "sw").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("made by a different sweep"));
  EXPECT_EQ(Lines(r.output), 1u) << r.output;
}

// The long options `rfulab <command> --help` lists (without --help).
std::vector<std::string> LongOptions(const std::string& help) {
  std::vector<std::string> out;
  std::istringstream in(help);
  bool options = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Options:", 0) == 0)
      options = true;
    else if (!line.empty() && line[0] != ' ')
      options = false;
    const auto at = line.find("--");
    if (!options || at == std::string::npos || at > 6) continue;
    const auto end = line.find_first_of(" \t", at);
    const std::string name = line.substr(at, end - at);
    if (name != "--help") out.push_back(name);
  }
  return out;
}

// docs/cli.md and the README show every subcommand with every option the binary has: the synopsis
// lines "build/rfulab <command> ..." (continuation lines indented) name each long option of
// `<command> --help`, and docs/cli.md has a section "## <command>".
TEST(Cli, DocsSynopsisListsEverySubcommandAndOption) {
  const auto help = Rfulab("--help");
  ASSERT_EQ(help.status, 0);
  std::vector<std::string> commands;
  {
    std::istringstream in(help.output.substr(help.output.find("Subcommands:")));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line) && line.rfind("  ", 0) == 0) {
      commands.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  ASSERT_GE(commands.size(), 7u);
  for (const char* doc : {"docs/cli.md", "README.md"}) {
    const std::string text = rfutest::ReadFile(fs::path(RFULAB_SOURCE_DIR) / doc);
    for (const auto& c : commands) {
      // The synopsis of c: its line and the indented lines that continue it.
      const std::string head = "build/rfulab " + c + " ";
      const auto at = text.find(head);
      ASSERT_NE(at, std::string::npos) << doc << ": no synopsis for " << c;
      std::string synopsis = text.substr(at, text.find('\n', at) - at);
      for (auto next = text.find('\n', at) + 1; text.compare(next, 4, "    ") == 0;
           next = text.find('\n', next) + 1) {
        synopsis += text.substr(next, text.find('\n', next) - next);
      }
      for (const auto& opt : LongOptions(Rfulab(c + " --help").output)) {
        EXPECT_THAT(synopsis, HasSubstr(opt)) << doc << ": " << c << " synopsis lacks " << opt;
      }
    }
  }
  const std::string cli_md = rfutest::ReadFile(fs::path(RFULAB_SOURCE_DIR) / "docs/cli.md");
  for (const auto& c : commands) EXPECT_THAT(cli_md, HasSubstr("\n## " + c + "\n")) << c;
}

// rfulab export: NED and scalar-last, checked against the definitions (NED = (North, East, Down):
// an ENU vector (e, n, u) is (n, e, -u); q_NED_S = R q_ENU_S with R the pi turn about (1, 1,
// 0)/sqrt(2), built here with Eigen), sensor-frame files byte for byte, the manifest recording it,
// rfulab's readers refusing the copy, and the way back giving the original numbers to 1e-12.
TEST(Cli, ExportToNedScalarLastAndBackGivesTheOriginalNumbers) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "s.yaml", kTiny);
  ASSERT_EQ(
      Rfulab("generate " + (dir / "s.yaml").string() + " --out " + (dir / "d").string()).status, 0);
  const auto r = Rfulab("export " + (dir / "d").string() + " --out " + (dir / "ned").string() +
                        " --frame ned --quat-order xyzw");
  ASSERT_EQ(r.status, 0) << r.output;
  const dataset::Manifest m = dataset::ReadManifest(dir / "d");
  const fs::path rel = fs::relative(m.trials.front().dir, dir / "d");
  const std::string imu = m.imus.front().name;
  // Sensor-frame signals are untouched.
  EXPECT_EQ(rfutest::ReadFile(dir / "d" / rel / (imu + ".csv")),
            rfutest::ReadFile(dir / "ned" / rel / (imu + ".csv")));
  // The truth: the columns name their order; orientations and positions converted.
  dataset::TableRules any;
  any.allow_nan_everywhere_else = true;
  const dataset::Table a = dataset::ReadTable(dir / "d" / rel / ("truth_" + imu + ".csv"), any);
  const dataset::Table b = dataset::ReadTable(dir / "ned" / rel / ("truth_" + imu + ".csv"), any);
  EXPECT_EQ(b.columns[2], "q_WS_qx");
  EXPECT_EQ(b.columns[5], "q_WS_qw");
  const Eigen::Quaterniond R(Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()));
  for (std::size_t i = 0; i < a.rows(); i += 37) {
    const Eigen::Quaterniond q_ENU_S(a.Col("q_WS_qw")[i], a.Col("q_WS_qx")[i], a.Col("q_WS_qy")[i],
                                     a.Col("q_WS_qz")[i]);
    const Eigen::Quaterniond q_NED_S(b.Col("q_WS_qw")[i], b.Col("q_WS_qx")[i], b.Col("q_WS_qy")[i],
                                     b.Col("q_WS_qz")[i]);
    EXPECT_LT(q_NED_S.angularDistance(R * q_ENU_S), 1e-12) << i;
    EXPECT_EQ(b.Col("p_WS_W_x_m")[i], a.Col("p_WS_W_y_m")[i]);
    EXPECT_EQ(b.Col("p_WS_W_y_m")[i], a.Col("p_WS_W_x_m")[i]);
    EXPECT_EQ(b.Col("p_WS_W_z_m")[i], -a.Col("p_WS_W_z_m")[i]);
    EXPECT_EQ(b.Col("mag_true_x_uT")[i], a.Col("mag_true_x_uT")[i]);  // in S: unchanged
  }
  const std::string manifest = rfutest::ReadFile(dir / "ned" / "manifest.json");
  EXPECT_THAT(manifest, HasSubstr("\"frame\": \"ned\""));
  EXPECT_THAT(manifest, HasSubstr("\"quat_order\": \"xyzw\""));
  EXPECT_THAT(manifest, HasSubstr("NED (x North, y East, z Down)"));
  // rfulab's own readers refuse the copy, saying how to convert it back.
  const auto est = Rfulab("estimate " + (dir / "ned").string() + " --out " + (dir / "e").string());
  EXPECT_EQ(est.status, 2);
  EXPECT_THAT(est.output, HasSubstr("field 'export'"));
  EXPECT_THAT(est.output, HasSubstr("--frame enu --quat-order wxyz"));
  EXPECT_EQ(Lines(est.output), 1u);
  // And back: the original numbers to 1e-12, the same column names and manifest.
  ASSERT_EQ(Rfulab("export " + (dir / "ned").string() + " --out " + (dir / "back").string() +
                   " --frame enu --quat-order wxyz")
                .status,
            0);
  for (const auto& e : fs::recursive_directory_iterator(dir / "d")) {
    if (!e.is_regular_file() || e.path().extension() != ".csv") continue;
    const fs::path f = fs::relative(e.path(), dir / "d");
    if (f.filename() == "phases.csv") {  // labels, not numbers: copied
      EXPECT_EQ(rfutest::ReadFile(dir / "d" / f), rfutest::ReadFile(dir / "back" / f));
      continue;
    }
    const dataset::Table x = dataset::ReadTable(dir / "d" / f, any),
                         y = dataset::ReadTable(dir / "back" / f, any);
    ASSERT_EQ(x.columns, y.columns) << f;
    for (std::size_t c = 0; c < x.columns.size(); ++c) {
      for (std::size_t i = 0; i < x.rows(); ++i) {
        ASSERT_NEAR(x.values[c][i], y.values[c][i], 1e-12)
            << f << " " << x.columns[c] << " row " << i;
      }
    }
  }
  EXPECT_EQ(rfutest::ReadFile(dir / "d" / "manifest.json"),
            rfutest::ReadFile(dir / "back" / "manifest.json"));
  EXPECT_NO_THROW(dataset::ReadManifest(dir / "back"));
}

// A dataset calibrated per block: export converts its calibration recordings as it does its trials,
// so the copy and the way back are whole datasets.
TEST(Cli, ExportCarriesABlocksCalibrationRecordings) {
  rfutest::TempDir dir;
  rfutest::WriteFile(dir / "b.yaml",
                     "kind: walking\nsubjects: 1\ntrials: 2\nduration_s: 4\nwalking: {static_s: 2, "
                     "functional_s: 3, hip_abduction_s: 3, calibration: per_block}\n");
  ASSERT_EQ(
      Rfulab("generate " + (dir / "b.yaml").string() + " --out " + (dir / "d").string()).status, 0);
  ASSERT_EQ(Rfulab("export " + (dir / "d").string() + " --out " + (dir / "ned").string() +
                   " --frame ned --quat-order xyzw")
                .status,
            0);
  ASSERT_EQ(Rfulab("export " + (dir / "ned").string() + " --out " + (dir / "back").string() +
                   " --frame enu --quat-order wxyz")
                .status,
            0);
  const dataset::Manifest m = dataset::ReadManifest(dir / "back");
  ASSERT_EQ(m.calibrations.size(), 2u);
  const std::string truth = "calibrations/s01_cal_pre/truth_thigh.csv";
  EXPECT_NE(rfutest::ReadFile(dir / "d" / truth), rfutest::ReadFile(dir / "ned" / truth));
  EXPECT_EQ(rfutest::ReadFile(dir / "d" / "calibrations/s01_cal_post/phases.csv"),
            rfutest::ReadFile(dir / "back" / "calibrations/s01_cal_post/phases.csv"));
}

}  // namespace
