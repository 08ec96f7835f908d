// The bad-input catalogue of docs/robustness.md, end to end through the rfulab binary. Every case
// must exit with status 2 and print exactly one line on stderr that names the file, the line or
// field, and the offending value, print nothing on stdout, and leave no output directory behind
// (nor a staging one). Datasets are made by `rfulab generate` (the shipped quick_gimbal scenario)
// and then corrupted.

#include <algorithm>
#include <nlohmann/json.hpp>

#include "run_cli.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

class BadInput : public ::testing::Test {
 protected:
  // Runs rfulab with `args` and `--out <out>` and checks the contract; returns stderr.
  std::string Refused(std::vector<std::string> args, const std::vector<std::string>& mentions) {
    args.insert(args.end(), {"--out", out_.string()});
    const robust::Result r = robust::Rfulab(args, logs_.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
    EXPECT_EQ(r.err.rfind("rfulab: error: ", 0), 0u) << r.err;
    EXPECT_EQ(r.out, "");
    for (const auto& m : mentions) EXPECT_THAT(r.err, HasSubstr(m));
    EXPECT_FALSE(fs::exists(out_)) << "an output directory was left behind";
    EXPECT_FALSE(fs::exists(out_.string() + ".partial")) << "a staging directory was left behind";
    return r.err;
  }

  rfutest::TempDir tmp_;
  rfutest::TempDir logs_;
  fs::path out_ = tmp_ / "out";
};

// ---------------------------------------------------------------------------------------------------------
// Scenarios: rfulab generate <scenario.yaml>

class BadScenario : public BadInput {
 protected:
  std::string Generate(const std::string& yaml, std::vector<std::string> mentions) {
    rfutest::WriteFile(file_, yaml);
    mentions.push_back(file_.string());
    return Refused({"generate", file_.string()}, mentions);
  }
  fs::path file_ = tmp_ / "s.yaml";
};

TEST_F(BadScenario, MalformedYaml) {
  Generate("name: x\n  trials: 2\n", {":2:", "malformed YAML"});
  Generate("trials: [1, 2\nseed: 3\n", {":2:", "malformed YAML", "end of sequence flow not found"});
  Generate("imu:\n\tpreset: mpu9250\n", {":2:", "malformed YAML"});
  Generate("imu: {preset: mpu9250\n", {"malformed YAML"});
  Generate("trials: *nowhere\n", {":1:", "malformed YAML", "anchor"});
  Generate("trials: 2\nname: \"unclosed\nseed: 3\n", {":2:", "malformed YAML", "never closed"});
}

TEST_F(BadScenario, NestingDeeperThanTheParserAllows) {
  Generate("a: " + std::string(5000, '[') + "\n", {"malformed YAML", "nested deeper than"});
}

TEST_F(BadScenario, NotAScenarioAtAll) {
  Generate("", {"empty scenario"});
  Generate("- 1\n- 2\n", {"field '(top level)'", "must be a mapping"});
  fs::create_directories(tmp_ / "dir.yaml");
  Refused({"generate", (tmp_ / "dir.yaml").string()}, {"dir.yaml", "is a directory"});
}

TEST_F(BadScenario, UnknownKeysNameTheClosestValidKey) {
  Generate("trails: 3\n", {":1:", "unknown key 'trails'", "did you mean 'trials'"});
  Generate(
      "seed: 1\nmotion:\n  j2:\n    amplitude_dge: 10\n",
      {":4:", "unknown key 'motion.j2.amplitude_dge'", "did you mean 'motion.j2.amplitude_deg'"});
  Generate("kind: walking\nwalking:\n  speeed_m_s: 1\n",
           {":3:", "unknown key 'walking.speeed_m_s'", "did you mean 'walking.speed_m_s'"});
  Generate("field:\n  heading_zones: [{center_m: [0, 0, 0], raduis_m: 1}]\n",
           {"unknown key 'field.heading_zones[0].raduis_m'",
            "did you mean 'field.heading_zones[0].radius_m'"});
  Generate("seed: 1\nseed: 2\n", {":2:", "'seed' appears twice"});
}

TEST_F(BadScenario, AListOrMappingUsedAsAKey) {
  Generate("? [a, b]\n: 1\n",
           {":1:", "field '(top level)'", "a key must be a plain name, not a list"});
  Generate("imu:\n  attached:\n    ? {x: 1}\n    : {moment_Am2: 1}\n",
           {":3:", "field 'imu.attached'", "not a mapping"});
}

TEST_F(BadScenario, OutOfRangeValues) {
  Generate("duration_s: -5\n", {"field 'duration_s'", "value '-5'", "within [1, 86400]"});
  Generate("trials: 0\n", {"field 'trials'", "value '0'", "within"});
  Generate("seed: -1\n", {"field 'seed'", "value '-1'"});
  Generate("imu: {sample_period_ms: 0.01}\n", {"field 'imu.sample_period_ms'", "value '0.01'"});
  Generate("encoders: {resolution_bits: 64}\n", {"field 'encoders.resolution_bits'", "value '64'"});
  Generate("field: {earth_inclination_deg: 91}\n",
           {"field 'field.earth_inclination_deg'", "value '91'"});
  Generate("motion: {j1: {f_min_hz: 3, f_max_hz: 1}}\n",
           {"field 'motion.j1.f_max_hz'", "value '1'", "f_min_hz"});
  Generate("duration_s: 20\nanalysis: {subset_s: 40}\n",
           {"field 'analysis.subset_s'", "value '40'", "duration_s"});
}

TEST_F(BadScenario, NonFiniteValues) {
  Generate("duration_s: .nan\n", {"field 'duration_s'", "value '.nan'", "finite"});
  Generate("duration_s: .inf\n", {"field 'duration_s'", "value '.inf'", "finite"});
  Generate("imu: {sample_period_ms: -.inf}\n",
           {"field 'imu.sample_period_ms'", "value '-.inf'", "finite"});
  Generate("imu: {gyr: {bias_sigma_dps: [0, .nan, 0]}}\n",
           {"field 'imu.gyr.bias_sigma_dps[1]'", "value '.nan'"});
  Generate("field: {gradient_uT_per_m: [[0, 0, 0], [0, .inf, 0], [0, 0, 0]]}\n",
           {"field 'field.gradient_uT_per_m[1][1]'", "value '.inf'"});
  // Not YAML's spelling of NaN or infinity, and beyond the range of a double: not numbers at all.
  Generate("duration_s: nan\n", {"field 'duration_s'", "value 'nan'", "must be a number"});
  Generate("duration_s: 1e999\n", {"field 'duration_s'", "value '1e999'", "must be a number"});
}

TEST_F(BadScenario, WrongTypes) {
  Generate("trials: 2.5\n", {"field 'trials'", "value '2.5'", "integer"});
  Generate("trials: [1, 2]\n", {"field 'trials'", "must be an integer"});
  Generate("kind: treadmill\n", {"field 'kind'", "value 'treadmill'", "gimbal, walking"});
  Generate("imu: 5\n", {"field 'imu'", "must be a mapping"});
}

TEST_F(BadScenario, ControlCharactersInAValueStayOnOneLine) {
  const std::string err = Generate("kind: \"gim\\nbal\"\n", {"field 'kind'", "gim\\nbal"});
  EXPECT_THAT(err, ::testing::Not(HasSubstr("gim\nbal")));
}

TEST_F(BadScenario, MissingModel) {
  Generate("model: nothere\n",
           {"field 'model'", "value 'nothere'", "no such shipped model", "gimbal, lower_limb"});
  rfutest::WriteFile(file_, "model: models/nothere.xml\n");
  Refused({"generate", file_.string()}, {(tmp_ / "models/nothere.xml").string(), "does not exist"});
}

TEST_F(BadScenario, InvalidModel) {
  const fs::path model = tmp_ / "m.xml";
  rfutest::WriteFile(file_, "model: m.xml\n");
  rfutest::WriteFile(model,
                     "<mujoco><worldbody><body name=\"a\" bogus=\"1\"><geom size=\"0.1\"/></body>"
                     "</worldbody></mujoco>");
  Refused({"generate", file_.string()}, {model.string(), "bogus"});
  rfutest::WriteFile(model, "this is not XML");
  Refused({"generate", file_.string()}, {model.string(), "XML"});
  rfutest::WriteFile(model, "");
  Refused({"generate", file_.string()}, {model.string(), "EMPTY"});
  // Valid MJCF, but not a gimbal: the IMU sites are missing.
  rfutest::WriteFile(
      model,
      "<mujoco><worldbody><body name=\"a\"><geom size=\"0.1\"/></body></worldbody></mujoco>");
  Refused({"generate", file_.string()}, {model.string(), "no site named 'imu1'"});
  // A walking scenario on the gimbal: the limb's joints are missing.
  rfutest::WriteFile(file_, "kind: walking\nmodel: gimbal\n");
  Refused({"generate", file_.string()}, {"models/gimbal.xml", "no joint named 'pelvis_tx'"});
}

TEST_F(BadScenario, MissingMotionFile) {
  Generate("kind: walking\nwalking: {motion_file: nope.mot}\n",
           {"field 'walking.motion_file'", "value 'nope.mot'"});
}

TEST_F(BadScenario, BadSeedOption) {
  rfutest::WriteFile(file_, "trials: 1\n");
  Refused({"generate", file_.string(), "--seed", "-3"}, {"--seed", "-3"});
}

// ---------------------------------------------------------------------------------------------------------
// Datasets: rfulab estimate <dataset>

class BadDataset : public BadInput {
 protected:
  // One generated dataset per test process, copied for each test.
  static void SetUpTestSuite() {
    source_ = new rfutest::TempDir();
    const auto r = robust::Rfulab(
        {"generate", std::string(RFULAB_SOURCE_DIR) + "/simgen/scenarios/quick_gimbal.yaml",
         "--out", (source_->path() / "d").string()},
        source_->path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete source_;
    source_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(fs::exists(source_->path() / "d/manifest.json"));
    fs::copy(source_->path() / "d", data_, fs::copy_options::recursive);
  }

  std::string Estimate(const std::vector<std::string>& mentions) {
    return Refused({"estimate", data_.string(), "--jobs", "1"}, mentions);
  }
  fs::path Trial(const std::string& file) const { return data_ / "trials/trial01" / file; }
  json Manifest() const {
    return json::parse(rfutest::ReadFile(source_->path() / "d/manifest.json"));
  }
  void SetManifest(const json& j) const { rfutest::WriteFile(data_ / "manifest.json", j.dump(2)); }

  static rfutest::TempDir* source_;
  fs::path data_ = tmp_ / "d";
};

rfutest::TempDir* BadDataset::source_ = nullptr;

// Column indices of <imu>.csv.
constexpr std::size_t kT = 0, kGyrX = 1, kAccZ = 6, kMagY = 8;

TEST_F(BadDataset, TruncatedRow) {
  auto lines = robust::ReadLines(Trial("imu2.csv"));
  auto cells = robust::Cells(lines[99]);
  cells.resize(9);
  lines[99] = robust::Join(cells);
  robust::WriteLines(Trial("imu2.csv"), lines);
  Estimate({Trial("imu2.csv").string() + ":100:", "row has 9 cells", "header has 10 columns"});
}

TEST_F(BadDataset, FileCutInTheMiddleOfTheLastRow) {
  const std::string bytes = rfutest::ReadFile(Trial("imu2.csv"));
  const std::size_t lines = static_cast<std::size_t>(std::count(bytes.begin(), bytes.end(), '\n'));
  rfutest::WriteFile(Trial("imu2.csv"), bytes.substr(0, bytes.size() - 30));
  Estimate(
      {Trial("imu2.csv").string() + ":" + std::to_string(lines) + ":", "cells", "truncated row"});
}

TEST_F(BadDataset, FileCutAtARowBoundary) {
  auto lines = robust::ReadLines(Trial("imu3.csv"));
  const std::size_t rows = lines.size() - 1;
  lines.resize(1000);
  robust::WriteLines(Trial("imu3.csv"), lines);
  Estimate({Trial("imu3.csv").string() + ": 999 data rows", "field 'trials[0].imu_samples'",
            "value " + std::to_string(rows)});
}

TEST_F(BadDataset, EmptyFile) {
  rfutest::WriteFile(Trial("imu2.csv"), "");
  Estimate({Trial("imu2.csv").string() + ":1:", "empty file"});
}

TEST_F(BadDataset, NonNumericCells) {
  robust::SetCell(Trial("imu2.csv"), 100, kGyrX, "abc");
  Estimate({Trial("imu2.csv").string() + ":100:", "column 'gyr_x_rad_s'", "value 'abc'",
            "not a number"});
  robust::SetCell(Trial("imu2.csv"), 100, kGyrX, "");
  Estimate(
      {Trial("imu2.csv").string() + ":100:", "column 'gyr_x_rad_s'", "value ''", "not a number"});
  robust::SetCell(Trial("imu2.csv"), 100, kGyrX, "0.5 0.5");
  Estimate({Trial("imu2.csv").string() + ":100:", "value '0.5 0.5'"});
}

TEST_F(BadDataset, ControlCharactersInACellStayOnOneLine) {
  robust::SetCell(Trial("imu2.csv"), 100, kGyrX, std::string("1\0002", 3));
  Estimate({Trial("imu2.csv").string() + ":100:", "value '1\\x002'"});
  robust::SetCell(Trial("imu2.csv"), 100, kGyrX, "1\r2");
  Estimate({Trial("imu2.csv").string() + ":100:", "value '1\\r2'"});
}

TEST_F(BadDataset, NanAndInfCells) {
  robust::SetCell(Trial("imu2.csv"), 100, kAccZ, "nan");
  Estimate(
      {Trial("imu2.csv").string() + ":100:", "column 'acc_z_m_s2'", "value 'nan'", "not finite"});
  robust::SetCell(Trial("imu2.csv"), 100, kAccZ, "0.1");
  robust::SetCell(Trial("imu2.csv"), 200, kMagY, "-inf");
  Estimate(
      {Trial("imu2.csv").string() + ":200:", "column 'mag_y_uT'", "value '-inf'", "not finite"});
  // One magnetometer column nan and the others not: not a row without a field sample (all three
  // nan).
  robust::SetCell(Trial("imu2.csv"), 200, kMagY, "nan");
  Estimate(
      {Trial("imu2.csv").string() + ":200:", "column 'mag_y_uT'", "value 'nan'", "all three nan"});
  robust::SetCell(Trial("imu2.csv"), 200, kMagY, "1e999");
  Estimate({Trial("imu2.csv").string() + ":200:", "column 'mag_y_uT'", "value '1e999'",
            "out of the range"});
  robust::SetCell(Trial("imu2.csv"), 200, kT, "inf");
  Estimate({Trial("imu2.csv").string() + ":200:", "column 't_s'", "value 'inf'", "not finite"});
}

TEST_F(BadDataset, DuplicateTimestamps) {
  const auto lines = robust::ReadLines(Trial("imu2.csv"));
  const std::string t100 = robust::Cells(lines[99])[kT];
  robust::SetCell(Trial("imu2.csv"), 101, kT, t100);
  Estimate({Trial("imu2.csv").string() + ":101:", "column 't_s'", "time " + t100,
            "does not increase", "previous " + t100});
}

TEST_F(BadDataset, DecreasingTimestamps) {
  robust::SetCell(Trial("imu2.csv"), 101, kT, "0.5");
  Estimate({Trial("imu2.csv").string() + ":101:", "column 't_s'", "time 0.5", "does not increase"});
}

TEST_F(BadDataset, GapInTimeFromMissingRows) {
  // The same 100 samples missing from every IMU: the IMUs still agree, the manifest's period does
  // not.
  for (const char* imu : {"imu1.csv", "imu2.csv", "imu3.csv", "imu4.csv"}) {
    auto lines = robust::ReadLines(Trial(imu));
    lines.erase(lines.begin() + 499, lines.begin() + 599);
    robust::WriteLines(Trial(imu), lines);
  }
  const std::string t = robust::Cells(robust::ReadLines(Trial("imu1.csv"))[499])[kT];
  Estimate({Trial("imu1.csv").string() + ":500:", "column 't_s'", "value '" + t + "'", "a gap of",
            "trials[0].imu_sample_period_s"});
}

TEST_F(BadDataset, GapInTimeFromShiftedTimestamps) {
  for (const char* imu : {"imu1.csv", "imu2.csv", "imu3.csv", "imu4.csv"}) {
    auto lines = robust::ReadLines(Trial(imu));
    for (std::size_t i = 999; i < lines.size(); ++i) {
      auto cells = robust::Cells(lines[i]);
      cells[kT] = std::to_string(std::stod(cells[kT]) + 100.0);
      lines[i] = robust::Join(cells);
    }
    robust::WriteLines(Trial(imu), lines);
  }
  Estimate({Trial("imu1.csv").string() + ":1000:", "column 't_s'", "a gap of 100."});
}

TEST_F(BadDataset, WrongUnitInTheHeader) {
  auto lines = robust::ReadLines(Trial("imu2.csv"));
  lines[0].replace(lines[0].find("gyr_x_rad_s"), 11, "gyr_x_dps");
  robust::WriteLines(Trial("imu2.csv"), lines);
  Estimate({Trial("imu2.csv").string() + ":1:", "column 'gyr_x_dps'", "wrong unit", "gyr_x_rad_s"});
}

TEST_F(BadDataset, MissingOrMisplacedImuFile) {
  fs::remove(Trial("imu2.csv"));
  Estimate({"manifest.json", "field 'trials[0]'", Trial("imu2.csv").string(), "is missing"});
  fs::create_directories(Trial("imu2.csv"));
  Estimate({Trial("imu2.csv").string(), "is a directory"});
}

TEST_F(BadDataset, BadGroundTruthAndPhases) {
  robust::SetCell(Trial("truth_imu1.csv"), 50, 2, "zz");
  Estimate({Trial("truth_imu1.csv").string() + ":50:", "column 'q_WS_qw'", "value 'zz'"});
  fs::copy_file(source_->path() / "d/trials/trial01/truth_imu1.csv", Trial("truth_imu1.csv"),
                fs::copy_options::overwrite_existing);
  robust::SetCell(Trial("phases.csv"), 2, 1, "soon");
  Estimate({Trial("phases.csv").string() + ":2:", "'soon'"});
}

TEST_F(BadDataset, ManifestOfAnotherFormatVersion) {
  json m = Manifest();
  m["format_version"] = 2;
  SetManifest(m);
  Estimate(
      {(data_ / "manifest.json").string(), "field 'format_version'", "value 2", "not supported"});
  m["format_version"] = "1";
  SetManifest(m);
  Estimate({"field 'format_version'", "value \"1\""});
}

TEST_F(BadDataset, ManifestOfAnotherFormat) {
  json m = Manifest();
  m["format"] = "rfulab-estimates";
  SetManifest(m);
  Estimate({(data_ / "manifest.json").string(), "field 'format'", "value \"rfulab-estimates\"",
            "rfulab-dataset"});
  m["format"] = json::array({json::array({1, 2}), 3});
  SetManifest(m);
  Estimate({"field 'format'", "value [...]"});
}

TEST_F(BadDataset, ManifestNotComplete) {
  json m = Manifest();
  m["complete"] = false;
  SetManifest(m);
  Estimate({(data_ / "manifest.json").string(), "field 'complete'", "value false", "not finished"});
  m.erase("complete");
  SetManifest(m);
  Estimate({"field 'complete'", "missing"});
}

TEST_F(BadDataset, MalformedManifest) {
  const std::string text = rfutest::ReadFile(data_ / "manifest.json");
  rfutest::WriteFile(data_ / "manifest.json", text.substr(0, text.size() / 2));
  Estimate({(data_ / "manifest.json").string(), "malformed JSON", "line"});
  rfutest::WriteFile(data_ / "manifest.json", "");
  Estimate({(data_ / "manifest.json").string(), "malformed JSON"});
  // A number beyond the range of a double.
  std::string big = text;
  big.replace(big.find("\"duration_s\": 30.0"), 18, "\"duration_s\": 1e400");
  rfutest::WriteFile(data_ / "manifest.json", big);
  Estimate({(data_ / "manifest.json").string(), "malformed JSON", "1e400"});
  // Nesting that would overflow the stack of a recursive printer or copier.
  std::string deep = text;
  deep.insert(deep.find('{') + 1,
              "\"x\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  rfutest::WriteFile(data_ / "manifest.json", deep);
  Estimate({(data_ / "manifest.json").string(), "nested deeper than 64 levels"});
}

TEST_F(BadDataset, ManifestWithBadTrialOrImuEntries) {
  json m = Manifest();
  m["imus"][1]["name"] = "../imu1";
  SetManifest(m);
  Estimate({"field 'imus[1].name'", "value \"../imu1\"", "plain file name"});
  m = Manifest();
  m["trials"][1]["id"] = "trial01";
  SetManifest(m);
  Estimate({"field 'trials[1].id'", "value \"trial01\"", "appears twice"});
  m = Manifest();
  m["trials"][0]["imu_samples"] = -5;
  SetManifest(m);
  Estimate({"field 'trials[0].imu_samples'", "value -5"});
  m = Manifest();
  m["trials"][0]["duration_s"] = -30;
  SetManifest(m);
  Estimate({"field 'trials[0].duration_s'", "positive"});
  m = Manifest();
  m["units"]["angular_rate"] = "deg/s";
  SetManifest(m);
  Estimate({"field 'units.angular_rate'", "value \"deg/s\"", "rad/s"});
}

TEST_F(BadDataset, ManifestWithBadGimbalGeometry) {
  json m = Manifest();
  m["gimbal"]["q_S3S2_null"] = "x";
  SetManifest(m);
  Estimate({(data_ / "manifest.json").string(), "field 'gimbal.q_S3S2_null'", "value \"x\""});
  m = Manifest();
  m["imus"] = json::array({m["imus"][0]});  // imu1 only: the gimbal block names imu2 and imu3
  SetManifest(m);
  Estimate({"field 'gimbal.proximal_imu'", "value \"imu2\"", "not one of the manifest's imus"});
}

TEST_F(BadDataset, StagingDirectoryIsNotADataset) {
  // Even a staging directory whose manifest is written: the run never moved it into place.
  const fs::path staging = tmp_ / "d2.partial";
  fs::rename(data_, staging);
  Refused({"estimate", staging.string()}, {staging.string(), "staging directory"});
}

TEST_F(BadDataset, NotADataset) {
  fs::remove(data_ / "manifest.json");
  Estimate({(data_ / "manifest.json").string(), "no manifest"});
}

// ---------------------------------------------------------------------------------------------------------
// Estimates: rfulab score <dataset> <estimates>

class BadEstimates : public BadInput {
 protected:
  // One small walking dataset and its estimates per test process, the estimates copied for each
  // test.
  static void SetUpTestSuite() {
    source_ = new rfutest::TempDir();
    rfutest::WriteFile(
        source_->path() / "w.yaml",
        "kind: walking\nseed: 4\nsubjects: 2\ntrials: 1\nduration_s: 4\nimu: {preset: ideal}\n"
        "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n");
    auto r = robust::Rfulab({"generate", (source_->path() / "w.yaml").string(), "--out",
                             (source_->path() / "d").string()},
                            source_->path());
    ASSERT_EQ(r.status, 0) << r.err;
    r = robust::Rfulab(
        {"estimate", (source_->path() / "d").string(), "--out", (source_->path() / "e").string()},
        source_->path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete source_;
    source_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(fs::exists(source_->path() / "e/manifest.json"));
    fs::copy(source_->path() / "e", est_, fs::copy_options::recursive);
  }

  std::string Score(const std::vector<std::string>& mentions) {
    return Refused({"score", (source_->path() / "d").string(), est_.string()}, mentions);
  }
  json Manifest() const { return json::parse(rfutest::ReadFile(est_ / "manifest.json")); }
  void SetManifest(const json& j) const { rfutest::WriteFile(est_ / "manifest.json", j.dump(2)); }
  std::string File() const { return (est_ / "manifest.json").string(); }

  static rfutest::TempDir* source_;
  fs::path est_ = tmp_ / "e";
};

rfutest::TempDir* BadEstimates::source_ = nullptr;

TEST_F(BadEstimates, TheUncorruptedEstimatesScore) {
  const robust::Result r = robust::Rfulab(
      {"score", (source_->path() / "d").string(), est_.string(), "--out", out_.string()},
      logs_.path());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out_ / "rmse.csv"));
}

TEST_F(BadEstimates, TrialsThatAreNotAListOfTrialObjects) {
  json m = Manifest();
  m["trials"] = 5;
  SetManifest(m);
  Score({File(), "field 'trials'", "value 5", "expected a list of trials"});
  m["trials"] = json::array({7});
  SetManifest(m);
  Score({File(), "field 'trials[0]'", "value 7", "with a string 'id'"});
  m["trials"] = json::array({{{"dir", "s01_t1"}}});
  SetManifest(m);
  Score({File(), "field 'trials[0]'", "with a string 'id'"});
  m["trials"] = json::array({{{"id", 3}}});
  SetManifest(m);
  Score({File(), "field 'trials[0]'", "with a string 'id'"});
}

TEST_F(BadEstimates, ATrialOfTheDatasetIsMissing) {
  json m = Manifest();
  m["trials"].erase(m["trials"].begin());
  SetManifest(m);
  Score({File(), "field 'trials'", "is missing (estimates of another dataset?)"});
}

TEST_F(BadEstimates, MethodsFormatVersionAndCompleteness) {
  json m = Manifest();
  m["methods"] = json::array({"static", 4});
  SetManifest(m);
  Score({File(), "field 'methods'", "value 4", "not a name"});
  m = Manifest();
  m["format_version"] = 2;
  SetManifest(m);
  Score({File(), "field 'format_version'", "value 2"});
  m["format_version"] = 1;
  m["complete"] = false;
  SetManifest(m);
  Score({File(), "field 'complete'", "value false"});
}

TEST_F(BadEstimates, MalformedOrDeeplyNestedManifest) {
  rfutest::WriteFile(est_ / "manifest.json", "{\"format\": ");
  Score({File(), "malformed JSON"});
  rfutest::WriteFile(est_ / "manifest.json", std::string(100000, '[') + std::string(100000, ']'));
  Score({File(), "nested deeper than"});
}

TEST_F(BadEstimates, AnEstimateFileWithANonNumericCell) {
  const fs::path f = est_ / "s01_t1" / "knee_static.csv";
  std::string text = rfutest::ReadFile(f);
  const std::size_t row3 = [&] {
    std::size_t p = 0;
    for (int i = 0; i < 3; ++i) p = text.find('\n', p) + 1;
    return p;
  }();
  text.replace(row3, text.find(',', row3) - row3, "oops");
  rfutest::WriteFile(f, text);
  Score({f.string(), ":4:", "oops"});
}

}  // namespace
