// Sweeps: expansion and seeds, sharding and merging to the same bytes as one run, resume without
// redoing work, nothing complete-looking from a crashed job, and one-line errors for bad sweep
// files.

#include "study/sweep.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "dataset/dataset.h"
#include "rfu/rfu_methods.h"
#include "rfulab/version.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* kBase =
    "name: tiny\nkind: walking\nseed: 21\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
    "field: {preset: earth, dipoles: [{p_m: [0, -0.35, 0.5], moment_Am2: [0.2, 0.8, 0.5]}]}\n"
    "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";

const char* kSweep =
    "name: t\nbase: base.yaml\nseeds: 2\nmethods: [none, gravity]\naxes:\n"
    "  - {key: 'field.dipoles[0].moment_Am2', name: moment, values: [[0, 0, 0], [0.2, 0.8, 0.5], "
    "[0.4, 1.6, 1.0]], "
    "labels: [0, 1, 2]}\n"
    "  - {key: rfu.gravity_smoothing_time_s, values: [0.5, 2]}\n";

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rfutest::WriteFile(dir_ / "base.yaml", kBase);
    rfutest::WriteFile(dir_ / "s.yaml", kSweep);
  }
  study::SweepOptions Quiet() const {
    study::SweepOptions o;
    o.figures = false;
    return o;
  }
  rfutest::TempDir dir_;
};

TEST_F(SweepTest, ExpandsTheGridTimesReplicatesWithDeterministicSeeds) {
  const study::SweepSpec s = study::LoadSweep(dir_ / "s.yaml");
  ASSERT_EQ(s.jobs.size(), 3u * 2u * 2u);
  EXPECT_EQ(s.axes[1].name, "rfu_gravity_smoothing_time_s");
  EXPECT_EQ(s.jobs[0].id, "job00000");
  // Last axis fastest, replicates innermost; common seeds: a replicate has the same seed at every
  // grid point.
  EXPECT_EQ(s.jobs[2].value, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(s.jobs[4].value, (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(s.jobs[0].seed, s.jobs[4].seed);
  EXPECT_NE(s.jobs[0].seed, s.jobs[1].seed);
  EXPECT_LT(s.jobs[0].seed, 1ULL << 53);
  EXPECT_EQ(study::LoadSweep(dir_ / "s.yaml").fingerprint, s.fingerprint);
  // per_job seeds differ between grid points; a changed base scenario changes the fingerprint.
  rfutest::WriteFile(dir_ / "p.yaml", std::string(kSweep) + "seed_mode: per_job\n");
  const study::SweepSpec p = study::LoadSweep(dir_ / "p.yaml");
  EXPECT_NE(p.jobs[0].seed, p.jobs[4].seed);
  EXPECT_NE(p.fingerprint, s.fingerprint);
}

TEST_F(SweepTest, FourShardsMergedEqualOneRunByteForByte) {
  const study::SweepSpec s = study::LoadSweep(dir_ / "s.yaml");
  study::SweepOptions one = Quiet();
  one.jobs = 2;
  const auto r = study::RunSweep(s, dir_ / "whole", one);
  EXPECT_TRUE(r.merged);
  EXPECT_EQ(r.ran, 12);
  std::vector<fs::path> shards;
  for (int i = 1; i <= 4; ++i) {
    study::SweepOptions o = Quiet();
    o.shard = i, o.shards = 4, o.jobs = 1;
    shards.push_back(dir_ / ("shard" + std::to_string(i)));
    const auto sr = study::RunSweep(s, shards.back(), o);
    EXPECT_EQ(sr.ran, 3);
    EXPECT_FALSE(sr.merged);
    EXPECT_FALSE(fs::exists(shards.back() / "results.csv"));
  }
  study::SweepOptions m = Quiet();
  m.merge_only = true;
  m.merge_from = shards;
  const auto mr = study::RunSweep(s, dir_ / "merged", m);
  EXPECT_TRUE(mr.merged);
  EXPECT_EQ(mr.ran, 0);
  for (const char* f : {"results.csv", "summary.csv", "report.md", "sweep.json"}) {
    EXPECT_EQ(rfutest::ReadFile(dir_ / "whole" / f), rfutest::ReadFile(dir_ / "merged" / f)) << f;
  }
  // The tidy results: one row per subject, trial, joint, axis, method and metric, for every job.
  const std::string results = rfutest::ReadFile(dir_ / "whole" / "results.csv");
  EXPECT_EQ(results.substr(0, results.find('\n')),
            "job,moment,rfu_gravity_smoothing_time_s,replicate,seed,subject,trial,joint,axis,"
            "method,metric,"
            "value");
  const std::size_t rows =
      static_cast<std::size_t>(std::count(results.begin(), results.end(), '\n')) - 1;
  EXPECT_EQ(rows, 12u * 2u * (3u * 3u + 3u));  // (9 angle RMSEs + 3 correction errors) per method
  const auto j = nlohmann::json::parse(rfutest::ReadFile(dir_ / "whole" / "sweep.json"));
  EXPECT_EQ(j.at("complete"), true);
}

TEST_F(SweepTest, ResumesWithoutRedoingAndRedoesOnlyWhatIsMissing) {
  const study::SweepSpec s = study::LoadSweep(dir_ / "s.yaml");
  study::SweepOptions half = Quiet();
  half.shard = 1, half.shards = 2;
  EXPECT_EQ(study::RunSweep(s, dir_ / "o", half).ran, 6);
  // The whole sweep in the same directory: only the other half runs, then it merges.
  auto r = study::RunSweep(s, dir_ / "o", Quiet());
  EXPECT_EQ(r.ran, 6);
  EXPECT_EQ(r.skipped, 6);
  EXPECT_TRUE(r.merged);
  const std::string before = rfutest::ReadFile(dir_ / "o" / "results.csv");
  // A crashed job leaves its scratch directory and no result; the rerun redoes that job alone.
  fs::remove(dir_ / "o" / "jobs" / "job00005.csv");
  fs::create_directories(dir_ / "o" / "tmp" / "job00005" / "dataset.partial");
  r = study::RunSweep(s, dir_ / "o", Quiet());
  EXPECT_EQ(r.ran, 1);
  EXPECT_EQ(rfutest::ReadFile(dir_ / "o" / "results.csv"), before);
  EXPECT_FALSE(fs::exists(dir_ / "o" / "tmp"));
  // Merging with a job missing is an error naming the count and the first missing job.
  fs::remove(dir_ / "o" / "jobs" / "job00007.csv");
  study::SweepOptions m = Quiet();
  m.merge_only = true;
  try {
    study::RunSweep(s, dir_ / "o", m);
    FAIL() << "merged with a job missing";
  } catch (const dataset::FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1 of 12 jobs have no result (first: job00007)"));
  }
}

// FNV-1a 64 (the FNV authors' definition: offset basis 14695981039346656037, prime
// 1099511628211), as 16 hex digits: what a job's record holds of its file's bytes.
std::string Fnv1a64Hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// The text of `study::RunSweep`'s refusal (dataset::FormatError), or "" if it merged.
std::string MergeError(const study::SweepSpec& s, const fs::path& out,
                       const std::vector<fs::path>& from = {}) {
  study::SweepOptions m;
  m.figures = false;
  m.merge_only = true;
  m.merge_from = from;
  try {
    study::RunSweep(s, out, m);
  } catch (const dataset::FormatError& e) {
    return e.what();
  }
  return "";
}

const char* kTwoJobs =
    "name: two\nbase: base.yaml\nmethods: [none]\naxes:\n  - {key: imu.preset, values: [ideal, "
    "mpu9250]}\n";

// Each job's file has a record (rows, FNV-1a 64 of its bytes); a file cut at a row boundary,
// altered with the same rows, or without its record (an older rfulab's) is refused by --merge
// naming the file and the counts or checksums, before anything is written; a normal run redoes such
// a job, and the intact sweep merges to the same bytes as before.
TEST_F(SweepTest, MergeRefusesAJobFileCutAlteredOrWithoutItsRecord) {
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");  // the FNV authors' test vector
  rfutest::WriteFile(dir_ / "two.yaml", kTwoJobs);
  const study::SweepSpec s = study::LoadSweep(dir_ / "two.yaml");
  const fs::path o = dir_ / "o", job = o / "jobs" / "job00001.csv";
  ASSERT_TRUE(study::RunSweep(s, o, Quiet()).merged);
  const std::vector<std::string> outputs = {"results.csv", "summary.csv", "report.md",
                                            "sweep.json"};
  std::map<std::string, std::string> merged;
  for (const auto& f : outputs) merged[f] = rfutest::ReadFile(o / f);
  const std::string text = rfutest::ReadFile(job);
  const std::size_t rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1;
  ASSERT_EQ(rows, 12u);  // 9 angle RMSEs and 3 correction errors
  const auto record = nlohmann::json::parse(rfutest::ReadFile(o / "jobs" / "job00001.csv.json"));
  EXPECT_EQ(record.at("rows"), rows);
  EXPECT_EQ(record.at("fnv1a64"), Fnv1a64Hex(text));
  EXPECT_EQ(record.at("job"), "job00001");
  auto refused = [&](const std::string& want) {
    for (const char* f : {"results.csv", "summary.csv", "report.md"}) fs::remove(o / f);
    const std::string msg = MergeError(s, o);
    EXPECT_THAT(msg, HasSubstr(want));
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const char* f : {"results.csv", "summary.csv", "report.md"})
      EXPECT_FALSE(fs::exists(o / f)) << f << " written by a refused merge";
  };
  // Cut after 6 of its 12 rows (the line boundary a copy stopped at).
  std::size_t cut = 0;
  for (int line = 0; line < 7; ++line) cut = text.find('\n', cut) + 1;
  rfutest::WriteFile(job, text.substr(0, cut));
  refused(job.string() + ": rows: 6 found, 12 recorded in job00001.csv.json");
  // The same rows, one digit changed.
  std::string altered = text;
  const std::size_t digit = altered.find_last_of("0123456789");
  altered[digit] = altered[digit] == '1' ? '2' : '1';
  rfutest::WriteFile(job, altered);
  refused(job.string() + ": checksum (FNV-1a 64 of its bytes): " + Fnv1a64Hex(altered) +
          " found, " + Fnv1a64Hex(text) + " recorded in job00001.csv.json");
  // A normal run redoes the job (deterministic: the same bytes).
  auto r = study::RunSweep(s, o, Quiet());
  EXPECT_EQ(r.ran, 1);
  EXPECT_EQ(r.redone, 1);
  EXPECT_TRUE(r.merged);
  for (const auto& f : outputs) EXPECT_EQ(rfutest::ReadFile(o / f), merged[f]) << f;
  // A job file without its record (an rfulab before records): refused by --merge, redone by a run.
  fs::remove(o / "jobs" / "job00000.csv.json");
  refused((o / "jobs" / "job00000.csv").string() + ": no record job00000.csv.json");
  EXPECT_THAT(MergeError(s, o), HasSubstr("rerun its shard without --merge"));
  r = study::RunSweep(s, o, Quiet());
  EXPECT_EQ(r.ran, 1);
  EXPECT_EQ(r.redone, 1);
  // The intact sweep merges to the same bytes as before.
  EXPECT_EQ(MergeError(s, o), "");
  for (const auto& f : outputs) EXPECT_EQ(rfutest::ReadFile(o / f), merged[f]) << f;
}

// A job file whose record agrees but whose cell is not of its column's type: one line naming the
// file, the line, the column and the value.
TEST_F(SweepTest, MergeNamesFileLineColumnAndValueOfABadCell) {
  rfutest::WriteFile(dir_ / "two.yaml", kTwoJobs);
  const study::SweepSpec s = study::LoadSweep(dir_ / "two.yaml");
  const fs::path o = dir_ / "o", job = o / "jobs" / "job00000.csv";
  ASSERT_TRUE(study::RunSweep(s, o, Quiet()).merged);
  fs::remove(o / "results.csv");
  std::string text = rfutest::ReadFile(job);
  const std::size_t row2 = text.find('\n', text.find('\n') + 1) + 1;  // line 3
  const std::size_t end = text.find('\n', row2), value = text.rfind(',', end) + 1;
  text.replace(value, end - value, "1.5x");
  rfutest::WriteFile(job, text);
  auto record = nlohmann::json::parse(rfutest::ReadFile(o / "jobs" / "job00000.csv.json"));
  record["fnv1a64"] = Fnv1a64Hex(text);
  rfutest::WriteFile(o / "jobs" / "job00000.csv.json", record.dump(2) + "\n");
  EXPECT_THAT(MergeError(s, o), HasSubstr(job.string() + ": line 3: column 'value': value '1.5x': "
                                                         "expected a number"));
  EXPECT_FALSE(fs::exists(o / "results.csv"));
}

// --merge-from copies each job's file and then its record; a shard's cut file is refused naming it.
TEST_F(SweepTest, MergeFromCopiesTheRecordsAndRefusesAShardsCutJobFile) {
  rfutest::WriteFile(dir_ / "two.yaml", kTwoJobs);
  const study::SweepSpec s = study::LoadSweep(dir_ / "two.yaml");
  std::vector<fs::path> shards;
  for (int i = 1; i <= 2; ++i) {
    study::SweepOptions o = Quiet();
    o.shard = i, o.shards = 2;
    shards.push_back(dir_ / ("shard" + std::to_string(i)));
    ASSERT_EQ(study::RunSweep(s, shards.back(), o).ran, 1);
  }
  const fs::path cut = shards[1] / "jobs" / "job00001.csv";
  const std::string text = rfutest::ReadFile(cut);
  rfutest::WriteFile(cut, text.substr(0, text.find('\n') + 1));  // the header alone
  EXPECT_THAT(MergeError(s, dir_ / "m", shards),
              HasSubstr(cut.string() + ": rows: 0 found, 12 recorded in job00001.csv.json"));
  EXPECT_FALSE(fs::exists(dir_ / "m" / "results.csv"));
  rfutest::WriteFile(cut, text);
  EXPECT_EQ(MergeError(s, dir_ / "m", shards), "");
  for (int i = 0; i < 2; ++i) {
    const std::string f = "jobs/job0000" + std::to_string(i) + ".csv.json";
    EXPECT_EQ(rfutest::ReadFile(dir_ / "m" / f), rfutest::ReadFile(shards[i] / f)) << f;
  }
  EXPECT_EQ(rfutest::Listing(dir_ / "m" / "jobs"),
            (std::vector<std::string>{"job00000.csv", "job00000.csv.json", "job00001.csv",
                                      "job00001.csv.json"}));
}

TEST_F(SweepTest, RefusesADirectoryOfAnotherSweep) {
  study::SweepOptions half = Quiet();
  half.shard = 2, half.shards = 12;
  study::RunSweep(study::LoadSweep(dir_ / "s.yaml"), dir_ / "o", half);
  rfutest::WriteFile(dir_ / "base.yaml", std::string(kBase) + "imu: {preset: mpu9250}\n");
  try {
    study::RunSweep(study::LoadSweep(dir_ / "s.yaml"), dir_ / "o", half);
    FAIL() << "reused a directory of another sweep";
  } catch (const simgen::ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'fingerprint'"));
  }
}

// Every shipped sweep file passes the key check against the scenario's field tables and expands
// into jobs whose scenarios load.
// The sweep's rfu.<key> table and the RFU registry's param_keys name the same parameters: every key
// a method reads can be swept, and every sweepable key is read by some method.
TEST(RfuSweepKeys, AreTheRegistrysParameterKeys) {
  std::set<std::string> from_registry;
  for (const rfu::RfuMethodInfo& m : rfu::RfuMethods())
    from_registry.insert(m.param_keys.begin(), m.param_keys.end());
  const std::vector<std::string> table = study::RfuSweepKeys();
  EXPECT_EQ(std::set<std::string>(table.begin(), table.end()), from_registry);
  EXPECT_EQ(std::set<std::string>(table.begin(), table.end()).size(), table.size());  // unique
}

TEST(ShippedSweeps, Load) {
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(
           std::filesystem::path(RFULAB_SOURCE_DIR) / "study/sweeps")) {
    if (e.path().extension() != ".yaml" || e.path().stem().string().rfind("base", 0) == 0) continue;
    SCOPED_TRACE(e.path().string());
    const study::SweepSpec spec = study::LoadSweep(e.path());
    EXPECT_FALSE(spec.jobs.empty());
    ++files;
  }
  EXPECT_GE(files, 5u);
}

TEST_F(SweepTest, AFiltersParameterIsAnAxis) {
  rfutest::WriteFile(dir_ / "f.yaml",
                     "base: base.yaml\nfilter: yi2018\naxes: [{key: analysis.yi2018.c2, values: "
                     "[0.05, 0.2]}]\n");
  const study::SweepSpec spec = study::LoadSweep(dir_ / "f.yaml");
  EXPECT_EQ(spec.jobs.size(), 2u);
  EXPECT_EQ(spec.axes[0].labels, (std::vector<std::string>{"0.05", "0.2"}));
}

TEST_F(SweepTest, BadSweepFilesGiveOneLineErrorsNamingFieldAndValue) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"base: base.yaml\naxis: []\n", "field 'axis': unknown key (did you mean 'axes'?)"},
      {"base: nope.yaml\naxes: [{key: imu.preset, values: [ideal]}]\n",
       "field 'base': value 'nope.yaml'"},
      {"base: base.yaml\naxes: [{key: rfu.yi_windw, values: [1]}]\n",
       "did you mean 'rfu.yi_window'"},
      {"base: base.yaml\naxes: [{key: rfu.yi_window, values: [1]}]\n", "RfuParams.yi.window = 1"},
      {"base: base.yaml\naxes: [{key: rfu.smoothing_time_s, values: [1]}]\n",
       "rfu.gravity_smoothing_time_s (gravity) and rfu.joint_axis_smoothing_time_s"},
      {"base: base.yaml\naxes: [{key: imu.preset, values: [ideal, nonsense]}]\n", "nonsense"},
      {"base: base.yaml\naxes: [{key: 'field.dipoles[3].p_m', values: [[0, 0, 0]], labels: [a]}]\n",
       "no list element [3]"},
      {"base: base.yaml\naxes: [{key: imu.gyr.bias_sigma_dps, values: [[1, 2, 3]]}]\n",
       "needs 'labels'"},
      {"base: base.yaml\naxes: [{key: imu.preset, values: [ideal], labels: [a, b]}]\n",
       "expected a list of 1 labels"},
      {"base: base.yaml\naxes: [{key: imu.preset, name: method, values: [ideal]}]\n",
       "field 'axes[0].name'"},
      {"base: base.yaml\nseeds: 0\naxes: [{key: imu.preset, values: [ideal]}]\n",
       "field 'seeds': value '0'"},
      {"base: base.yaml\naxes: [{key: imu.presett, values: [ideal]}]\n", "imu.presett"},
      // Scenario keys are checked against the scenario's field tables before any job is set up.
      {"base: base.yaml\naxes: [{key: walking.sped_m_s, values: [1]}]\n",
       "field 'axes[0].key': value 'walking.sped_m_s': unknown key (did you mean "
       "'walking.speed_m_s'?)"},
      {"base: base.yaml\naxes: [{key: encoders.rate_hz, values: [100]}]\n",
       "field 'axes[0].key': value 'encoders.rate_hz': belongs to kind 'gimbal'"},
      {"base: base.yaml\naxes: [{key: rfu.yi_window, values: [20.5]}]\n", "expected an integer"},
      // A filter's parameters are scenario keys of the filter registry.
      {"base: base.yaml\naxes: [{key: analysis.madgwik.beta, values: [0.1]}]\n",
       "unknown key (did you mean 'analysis.madgwick'?)"},
      {"base: base.yaml\naxes: [{key: analysis.madgwick.betta, values: [0.1]}]\n",
       "unknown key (did you mean 'analysis.madgwick.beta'?)"},
      {"base: base.yaml\naxes: [{key: analysis.madgwick.beta, values: [-1]}]\n",
       "field 'analysis.madgwick.beta': value '-1'"},
      {"base: [\n", "malformed YAML"},
      {"name: \"open\nbase: b.yaml\n", "double-quoted string opened at column 7 is never closed"},
  };
  for (const auto& [text, want] : cases) {
    rfutest::WriteFile(dir_ / "bad.yaml", text);
    try {
      study::LoadSweep(dir_ / "bad.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const simgen::ScenarioError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(want)) << text;
      EXPECT_THAT(msg, HasSubstr("bad.yaml")) << text;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

// A rig base scenario: its motion file is relative to it (the job's copy lives elsewhere), the
// hinge methods run on the elbow only, and each job's rows name the rig's joints and axes.
TEST_F(SweepTest, RunsRigScenarios) {
  const fs::path shipped = fs::path(rfulab::kModelsDir).parent_path() / "simgen" / "scenarios";
  fs::create_directories(dir_ / "rig");
  fs::copy_file(shipped / "arm_motion.csv", dir_ / "rig" / "motion.csv");
  rfutest::WriteFile(
      dir_ / "rig" / "arm.yaml",
      "kind: rig\nmodel: " + (fs::path(rfulab::kModelsDir) / "arm.xml").string() +
          "\ntrials: 1\nduration_s: 30\nmotion: {file: motion.csv}\n"
          "imus:\n  - {name: upper, site: imu_upper}\n  - {name: fore, site: imu_fore}\n"
          "  - {name: hand, site: imu_hand}\n"
          "pairs:\n  - {joint: elbow, proximal: upper, distal: fore}\n"
          "  - {joint: wrist, proximal: fore, distal: hand, sequence: YZX,"
          " axis_names: [pronation, flexion, deviation]}\n");
  rfutest::WriteFile(dir_ / "rig.yaml",
                     "name: r\nbase: rig/arm.yaml\nseeds: 1\nmethods: [none, joint_axis]\n"
                     "axes:\n  - {key: imu.preset, values: [ideal, xsens_mtw]}\n");
  const study::SweepSpec s = study::LoadSweep(dir_ / "rig.yaml");
  const auto r = study::RunSweep(s, dir_ / "out", Quiet());
  EXPECT_TRUE(r.merged);
  EXPECT_EQ(r.ran, 2);
  const std::string results = rfutest::ReadFile(dir_ / "out" / "results.csv");
  // (30 s: the first 6 s of the arm's motion turn the elbow with the upper arm still, which leaves
  // its axis unidentified: joint_axis is then not run, status axis_not_identified.)
  EXPECT_THAT(results, HasSubstr(",elbow,flexion,joint_axis,rmse_deg,"));
  EXPECT_THAT(results, HasSubstr(",wrist,pronation,none,rmse_deg,"));
  EXPECT_EQ(results.find(",wrist,pronation,joint_axis,"), std::string::npos);
}

}  // namespace
