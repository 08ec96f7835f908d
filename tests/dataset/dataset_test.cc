// Tests of dataset/dataset.h: the manifest reader (accepts a hand-written v1 dataset, rejects each
// defect with a message naming manifest.json, the field and the value), phases, StagedDir and the
// atomic file writers.

#include "dataset/dataset.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "dataset/table_store.h"
#include "test_util.h"

namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;
using rfutest::Listing;
using rfutest::ReadFile;
using rfutest::WriteFile;

template <class E>
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected another exception type, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected an exception, nothing was thrown";
  return {};
}

constexpr const char* kImuCsv =
    "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_uT,"
    "mag_z_uT\n"
    "0,0.1,0.2,0.3,0,0,9.81,20,0,-40\n"
    "0.005,0.1,0.2,0.3,0,0,9.81,20,0,-40\n";

json MinimalManifest() {
  return json{{"format", "rfulab-dataset"},
              {"format_version", 1},
              {"complete", true},
              {"units", dataset::UnitsJson()},
              {"model", {{"name", "gimbal"}}},
              {"imus", json::array({{{"name", "imu_outer"}}})},
              {"trials", json::array({{{"id", "trial_001"}, {"duration_s", 2.5}}})}};
}

// A minimal valid dataset, written by hand (not by the simulator), with `manifest` as
// manifest.json.
class DatasetDir {
 public:
  DatasetDir() : dir_(tmp_ / "ds") {
    fs::create_directories(dir_ / "trials" / "trial_001");
    WriteFile(dir_ / "trials" / "trial_001" / "imu_outer.csv", kImuCsv);
  }
  void WriteManifest(const json& j) { WriteFile(manifest(), j.dump(2) + "\n"); }
  const fs::path& dir() const { return dir_; }
  fs::path manifest() const { return dir_ / "manifest.json"; }

  // ReadManifest's error for `j`; checks the message is one line and names manifest.json.
  std::string ManifestError(const json& j) {
    WriteManifest(j);
    return Error();
  }
  std::string Error() {
    const std::string msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadManifest(dir_); });
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "error message is not one line: " << msg;
    EXPECT_THAT(msg, HasSubstr(manifest().string()));
    return msg;
  }

 private:
  rfutest::TempDir tmp_;
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------------
// Manifest

TEST(ReadManifest, AcceptsMinimalHandWrittenDataset) {
  DatasetDir ds;
  ds.WriteManifest(MinimalManifest());
  const dataset::Manifest m = dataset::ReadManifest(ds.dir());
  EXPECT_EQ(m.dir, fs::absolute(ds.dir()));
  EXPECT_EQ(m.model.name, "gimbal");
  EXPECT_THAT(m.ImuNames(), ElementsAre("imu_outer"));
  ASSERT_EQ(m.trials.size(), 1u);
  EXPECT_EQ(m.trials[0].id, "trial_001");
  EXPECT_EQ(m.trials[0].duration_s, 2.5);
  EXPECT_EQ(m.trials[0].dir, fs::absolute(ds.dir()) / "trials" / "trial_001");
  EXPECT_TRUE(m.trials[0].dir.is_absolute());
  EXPECT_EQ(m.json, MinimalManifest());
}

TEST(ReadManifest, KeepsOrderOfImusAndTrials) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["imus"] = json::array({{{"name", "imu_outer"}}, {{"name", "imu_inner"}}});
  j["trials"].push_back({{"id", "trial_000"}, {"duration_s", 1}});
  for (const char* t : {"trial_001", "trial_000"}) {
    fs::create_directories(ds.dir() / "trials" / t);
    for (const char* imu : {"imu_outer", "imu_inner"})
      WriteFile(ds.dir() / "trials" / t / (std::string(imu) + ".csv"), kImuCsv);
  }
  ds.WriteManifest(j);
  const dataset::Manifest m = dataset::ReadManifest(ds.dir());
  EXPECT_THAT(m.ImuNames(), ElementsAre("imu_outer", "imu_inner"));
  ASSERT_EQ(m.trials.size(), 2u);
  EXPECT_EQ(m.trials[0].id, "trial_001");
  EXPECT_EQ(m.trials[1].id, "trial_000");
  EXPECT_EQ(m.trials[1].duration_s, 1.0);
}

TEST(ReadManifest, ReadTrialOfMinimalDataset) {
  DatasetDir ds;
  ds.WriteManifest(MinimalManifest());
  dataset::WritePhases(ds.dir() / "trials" / "trial_001" / "phases.csv", {{"still", 0.0, 0.005}});
  const dataset::Manifest m = dataset::ReadManifest(ds.dir());
  const dataset::TrialData d = dataset::ReadTrial(m, m.trials[0]);
  ASSERT_EQ(d.imu.count("imu_outer"), 1u);
  EXPECT_EQ(d.imu.at("imu_outer").imu.size(), 2u);
  EXPECT_EQ(d.imu.at("imu_outer").imu.acc[1].z(), 9.81);
  EXPECT_TRUE(d.truth.empty());
  ASSERT_EQ(d.phases.size(), 1u);
  EXPECT_EQ(d.phases[0].label, "still");
}

// The signals alone (estimate's pass over the joint axes): the IMU recordings and phases as in
// the whole trial, nothing of the truth, angles or encoders read (here not even present and valid:
// a broken angles.csv is not touched).
TEST(ReadManifest, ReadTrialSignalsReadsTheImusAndPhasesAlone) {
  DatasetDir ds;
  ds.WriteManifest(MinimalManifest());
  const fs::path t = ds.dir() / "trials" / "trial_001";
  dataset::WritePhases(t / "phases.csv", {{"still", 0.0, 0.005}});
  WriteFile(t / "angles.csv", "not,a\ntable");
  WriteFile(t / "truth_imu_outer.csv", "not a truth file\n");
  const dataset::Manifest m = dataset::ReadManifest(ds.dir());
  const dataset::TrialData d = dataset::ReadTrial(m, m.trials[0], dataset::TrialParts::kSignals);
  ASSERT_EQ(d.imu.count("imu_outer"), 1u);
  EXPECT_EQ(d.imu.at("imu_outer").imu.acc[1].z(), 9.81);
  EXPECT_TRUE(d.truth.empty());
  EXPECT_EQ(d.angles.rows(), 0u);
  ASSERT_EQ(d.phases.size(), 1u);
  EXPECT_THROW(dataset::ReadTrial(m, m.trials[0]), dataset::FormatError);  // the whole trial
}

TEST(ReadManifestError, FormatVersion2) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["format_version"] = 2;
  const std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'format_version'"));
  EXPECT_THAT(msg, HasSubstr("value 2"));
}

TEST(ReadManifestError, FormatVersionNotAnInteger) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["format_version"] = "1";
  std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'format_version'"));
  EXPECT_THAT(msg, HasSubstr("\"1\""));
  j["format_version"] = 1.5;
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'format_version'"));
  EXPECT_THAT(msg, HasSubstr("1.5"));
}

// 2^32 + 1 is not version 1 (it must not be truncated to int before the comparison).
TEST(ReadManifestError, FormatVersionThatWrapsAroundToOne) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["format_version"] = 4294967297LL;
  ds.WriteManifest(j);
  const std::string msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadManifest(ds.dir()); });
  EXPECT_THAT(msg, HasSubstr("'format_version'"));
  EXPECT_THAT(msg, HasSubstr("4294967297"));
}

TEST(ReadManifestError, WrongFormatName) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["format"] = "broad";
  const std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'format'"));
  EXPECT_THAT(msg, HasSubstr("\"broad\""));
}

TEST(ReadManifestError, NotComplete) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["complete"] = false;
  const std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'complete'"));
  EXPECT_THAT(msg, HasSubstr("false"));
}

TEST(ReadManifestError, CompleteMissing) {
  DatasetDir ds;
  json j = MinimalManifest();
  j.erase("complete");
  const std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'complete'"));
  EXPECT_THAT(msg, HasSubstr("missing"));
}

TEST(ReadManifestError, UnitChanged) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["units"]["magnetic_field"] = "T";
  const std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'units.magnetic_field'"));
  EXPECT_THAT(msg, HasSubstr("\"T\""));
  EXPECT_THAT(msg, HasSubstr("\"uT\""));
}

TEST(ReadManifestError, EveryUnitIsChecked) {
  const json units = dataset::UnitsJson();
  for (const auto& item : units.items()) {
    const std::string key = item.key();
    SCOPED_TRACE(key);
    DatasetDir ds;
    json j = MinimalManifest();
    j["units"][key] = "furlong";
    std::string msg = ds.ManifestError(j);
    EXPECT_THAT(msg, HasSubstr("'units." + key + "'"));
    EXPECT_THAT(msg, HasSubstr("\"furlong\""));
    j["units"].erase(key);
    msg = ds.ManifestError(j);
    EXPECT_THAT(msg, HasSubstr("'units." + key + "'"));
    EXPECT_THAT(msg, HasSubstr("missing"));
  }
}

TEST(ReadManifestError, MissingTrials) {
  DatasetDir ds;
  json j = MinimalManifest();
  j.erase("trials");
  std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials'"));
  EXPECT_THAT(msg, HasSubstr("missing"));
  j["trials"] = json::array();
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials'"));
}

TEST(ReadManifestError, BadTrialEntries) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["trials"][0].erase("duration_s");
  std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials[0].duration_s'"));
  j["trials"][0]["duration_s"] = -1;
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials[0].duration_s'"));
  j = MinimalManifest();
  j["trials"][0]["id"] = 7;
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials[0].id'"));
  j = MinimalManifest();
  j["trials"].push_back({{"id", "trial_404"}, {"duration_s", 1.0}});
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'trials[1].id'"));
  EXPECT_THAT(msg, HasSubstr("trial_404"));
}

TEST(ReadManifestError, MissingModelOrImus) {
  DatasetDir ds;
  json j = MinimalManifest();
  j["model"].erase("name");
  std::string msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'model.name'"));
  j = MinimalManifest();
  j["imus"] = json::array();
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'imus'"));
  j["imus"] = json::array({{{"label", "x"}}});
  msg = ds.ManifestError(j);
  EXPECT_THAT(msg, HasSubstr("'imus[0].name'"));
}

TEST(ReadManifestError, MissingImuFile) {
  DatasetDir ds;
  ds.WriteManifest(MinimalManifest());
  const fs::path imu = ds.dir() / "trials" / "trial_001" / "imu_outer.csv";
  fs::remove(imu);
  const std::string msg = ds.Error();
  EXPECT_THAT(msg, HasSubstr("'trials[0]'"));
  EXPECT_THAT(
      msg, HasSubstr((fs::absolute(ds.dir()) / "trials" / "trial_001" / "imu_outer.csv").string()));
  EXPECT_THAT(msg, HasSubstr("missing"));
}

TEST(ReadManifestError, MalformedJson) {
  DatasetDir ds;
  WriteFile(ds.manifest(), "{\"format\": \"rfulab-dataset\", \"format_version\": 1,, }\n");
  const std::string msg = ds.Error();
  EXPECT_THAT(msg, HasSubstr("malformed JSON"));
  WriteFile(ds.manifest(), "");
  EXPECT_THAT(ds.Error(), HasSubstr("malformed JSON"));
  WriteFile(ds.manifest(), "[1, 2, 3]\n");  // valid JSON, but not an object
  EXPECT_THAT(ds.Error(), HasSubstr("'format'"));
}

TEST(ReadManifestError, NoManifest) {
  DatasetDir ds;
  const std::string msg = ds.Error();
  EXPECT_THAT(msg, HasSubstr("no manifest"));
}

TEST(ReadManifestError, NotADirectory) {
  rfutest::TempDir tmp;
  const std::string msg =
      ErrorOf<dataset::FormatError>([&] { dataset::ReadManifest(tmp / "nowhere"); });
  EXPECT_THAT(msg, HasSubstr((tmp / "nowhere").string()));
}

TEST(UnitsJson, Values) {
  const json u = dataset::UnitsJson();
  EXPECT_EQ(u.at("time"), "s");
  EXPECT_EQ(u.at("angular_rate"), "rad/s");
  EXPECT_EQ(u.at("specific_force"), "m/s^2");
  EXPECT_EQ(u.at("magnetic_field"), "uT");
}

// ---------------------------------------------------------------------------------------------------
// Phases

TEST(Phases, RoundTrip) {
  rfutest::TempDir tmp;
  const std::vector<dataset::Phase> phases = {{"still", 0.0, 1.5},
                                              {"rotate_z", 1.5, 10.0 / 3.0},
                                              {"instant", 4.0, 4.0},
                                              {"tap", 0.1, 0.30000000000000004}};
  dataset::WritePhases(tmp / "phases.csv", phases);
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"phases.csv"});
  const std::vector<dataset::Phase> back = dataset::ReadPhases(tmp / "phases.csv");
  ASSERT_EQ(back.size(), phases.size());
  for (std::size_t i = 0; i < phases.size(); ++i) {
    EXPECT_EQ(back[i].label, phases[i].label);
    EXPECT_EQ(back[i].t_start_s, phases[i].t_start_s) << phases[i].label;
    EXPECT_EQ(back[i].t_end_s, phases[i].t_end_s) << phases[i].label;
  }
  EXPECT_EQ(ReadFile(tmp / "phases.csv").substr(0, 39),
            "phase,t_start_s,t_end_s\nstill,0,1.5\nrot");
}

TEST(Phases, EmptyListRoundTrips) {
  rfutest::TempDir tmp;
  dataset::WritePhases(tmp / "phases.csv", {});
  EXPECT_EQ(ReadFile(tmp / "phases.csv"), "phase,t_start_s,t_end_s\n");
  EXPECT_TRUE(dataset::ReadPhases(tmp / "phases.csv").empty());
}

TEST(Phases, CrlfAccepted) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "p.csv", "phase,t_start_s,t_end_s\r\nstill,0,1\r\nmove,1,2.5\r\n");
  const auto p = dataset::ReadPhases(tmp / "p.csv");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].label, "move");
  EXPECT_EQ(p[1].t_end_s, 2.5);
}

TEST(PhasesError, EndsBeforeItStarts) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "phases.csv";
  WriteFile(p, "phase,t_start_s,t_end_s\nstill,0,1\nwalk,2.5,1.25\n");
  const std::string msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadPhases(p); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("'walk'"));
  EXPECT_THAT(msg, HasSubstr("2.5"));
  EXPECT_THAT(msg, HasSubstr("1.25"));
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(PhasesError, BadHeaderAndCells) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "phases.csv";
  WriteFile(p, "label,start,end\nstill,0,1\n");
  std::string msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadPhases(p); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("'label,start,end'"));
  WriteFile(p, "phase,t_start_s,t_end_s\nstill,0\n");
  msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadPhases(p); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ":2:"));
  WriteFile(p, "phase,t_start_s,t_end_s\nstill,0,soon\n");
  msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadPhases(p); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'soon'"));
  msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadPhases(tmp / "absent.csv"); });
  EXPECT_THAT(msg, HasSubstr((tmp / "absent.csv").string()));
}

// What WritePhases writes, ReadPhases reads back: a label the format cannot hold must be refused
// when writing, not produce a file the reader rejects (or misreads).
TEST(Phases, LabelWithCommaOrLineBreakIsRefused) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "phases.csv";
  for (const char* label : {"walk, fast", "walk\nfast", ""}) {
    EXPECT_THROW(dataset::WritePhases(p, {{label, 0.0, 1.0}}), std::invalid_argument) << label;
    EXPECT_FALSE(fs::exists(p));
  }
}

// ---------------------------------------------------------------------------------------------------
// StagedDir

TEST(StagedDir, CommitMovesIntoPlace) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  {
    dataset::StagedDir s(final_dir, false);
    EXPECT_EQ(s.final_path(), final_dir);
    EXPECT_EQ(s.path(), tmp / "out.partial");
    EXPECT_TRUE(fs::is_directory(s.path()));
    EXPECT_FALSE(fs::exists(final_dir));
    WriteFile(s.path() / "manifest.json", "{}\n");
    fs::create_directories(s.path() / "trials" / "t1");
    WriteFile(s.path() / "trials" / "t1" / "imu.csv", "t_s\n0\n");
    s.Commit();
    EXPECT_TRUE(fs::is_directory(final_dir));
    EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  }
  // Still there after the StagedDir is gone.
  EXPECT_EQ(ReadFile(final_dir / "manifest.json"), "{}\n");
  EXPECT_EQ(ReadFile(final_dir / "trials" / "t1" / "imu.csv"), "t_s\n0\n");
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"out"});
}

TEST(StagedDir, NestedFinalDirParentsAreCreated) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "a" / "b" / "ds";
  dataset::StagedDir s(final_dir, false);
  WriteFile(s.path() / "x", "1");
  s.Commit();
  EXPECT_EQ(ReadFile(final_dir / "x"), "1");
}

TEST(StagedDir, TrailingSlash) {
  rfutest::TempDir tmp;
  dataset::StagedDir s(tmp.path() / "out" / "", false);
  EXPECT_EQ(s.final_path(), tmp / "out");
  EXPECT_EQ(s.path(), tmp / "out.partial");
  s.Commit();
  EXPECT_TRUE(fs::is_directory(tmp / "out"));
}

TEST(StagedDir, WithoutCommitLeavesNothing) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  {
    dataset::StagedDir s(final_dir, false);
    WriteFile(s.path() / "manifest.json", "{}\n");
  }
  EXPECT_FALSE(fs::exists(final_dir));
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

TEST(StagedDir, ExceptionBeforeCommitLeavesNothing) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  try {
    dataset::StagedDir s(final_dir, false);
    WriteFile(s.path() / "half.csv", "t_s\n");
    throw std::runtime_error("simulation failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

TEST(StagedDir, ExistingFinalWithoutOverwriteThrows) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  fs::create_directories(final_dir);
  WriteFile(final_dir / "keep.txt", "old");
  const std::string msg =
      ErrorOf<dataset::IoError>([&] { dataset::StagedDir s(final_dir, false); });
  EXPECT_THAT(msg, HasSubstr(final_dir.string()));
  EXPECT_THAT(msg, HasSubstr("--overwrite"));
  EXPECT_EQ(ReadFile(final_dir / "keep.txt"), "old");
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
}

TEST(StagedDir, OverwriteReplacesOnlyOnCommit) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  fs::create_directories(final_dir / "trials" / "t0");
  WriteFile(final_dir / "old.txt", "old");
  WriteFile(final_dir / "trials" / "t0" / "imu.csv", "t_s\n0\n");
  {
    dataset::StagedDir s(final_dir, true);
    WriteFile(s.path() / "new.txt", "new");
    // Before Commit the old dataset is untouched.
    EXPECT_EQ(ReadFile(final_dir / "old.txt"), "old");
    EXPECT_EQ(ReadFile(final_dir / "trials" / "t0" / "imu.csv"), "t_s\n0\n");
    EXPECT_FALSE(fs::exists(final_dir / "new.txt"));
    s.Commit();
  }
  EXPECT_EQ(ReadFile(final_dir / "new.txt"), "new");
  EXPECT_FALSE(fs::exists(final_dir / "old.txt"));
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  EXPECT_EQ(Listing(final_dir), std::vector<std::string>{"new.txt"});
}

TEST(StagedDir, OverwriteWithoutCommitKeepsOld) {
  rfutest::TempDir tmp;
  const fs::path final_dir = tmp / "out";
  fs::create_directories(final_dir);
  WriteFile(final_dir / "old.txt", "old");
  {
    dataset::StagedDir s(final_dir, true);
    WriteFile(s.path() / "new.txt", "new");
  }
  EXPECT_EQ(Listing(final_dir), std::vector<std::string>{"old.txt"});
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
}

TEST(StagedDir, LeftoverPartialIsCleared) {
  rfutest::TempDir tmp;
  fs::create_directories(tmp / "out.partial");
  WriteFile(tmp / "out.partial" / "stale.csv", "t_s\n");
  dataset::StagedDir s(tmp / "out", false);
  EXPECT_TRUE(fs::is_directory(s.path()));
  EXPECT_TRUE(Listing(s.path()).empty());
  s.Commit();
  EXPECT_TRUE(Listing(tmp / "out").empty());
}

// One writer per output (dataset/output_lock.h). flock(2) locks belong to open files, so a second
// lock in this same process conflicts exactly as another process's would.
TEST(OutputLock, SecondWriterIsRefusedNamingTheOutputTheLockAndTheHolder) {
  rfutest::TempDir tmp;
  const fs::path out = tmp / "out";
  {
    const dataset::OutputLock first(out);
    EXPECT_EQ(first.path(), tmp / "out.lock");
    EXPECT_EQ(ReadFile(tmp / "out.lock"), fmt::format("{}\n", static_cast<long>(::getpid())));
    const std::string msg =
        ErrorOf<dataset::IoError>([&] { dataset::OutputLock second(out / ""); });
    EXPECT_THAT(
        msg, ::testing::HasSubstr(out.string() + ": another rfulab process (pid " +
                                  std::to_string(::getpid()) + ") is writing this output (lock " +
                                  (tmp / "out.lock").string() + ")"));
    // A StagedDir for the same output is refused before it touches the holder's staging directory.
    fs::create_directories(tmp / "out.partial");
    WriteFile(tmp / "out.partial" / "work.csv", "t_s\n0\n");
    EXPECT_THROW(dataset::StagedDir(out, true), dataset::IoError);
    EXPECT_EQ(ReadFile(tmp / "out.partial" / "work.csv"), "t_s\n0\n");
    fs::remove_all(tmp / "out.partial");
  }
  // Released and removed: the next writer gets it, and leaves nothing behind either.
  EXPECT_TRUE(Listing(tmp.path()).empty());
  { const dataset::OutputLock again(out); }
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

TEST(OutputLock, ALockFileLeftByAKilledWriterDoesNotBlock) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "out.lock", "12345\n");  // its writer died: the kernel dropped its flock
  dataset::StagedDir s(tmp / "out", false);
  WriteFile(s.path() / "x", "1");
  s.Commit();
  EXPECT_EQ(ReadFile(tmp / "out" / "x"), "1");
}

// ---------------------------------------------------------------------------------------------------
// Atomic writers

TEST(WriteTextFile, WritesAndLeavesNoTemporary) {
  rfutest::TempDir tmp;
  dataset::WriteTextFile(tmp / "a.txt", "hello\nworld\n");
  EXPECT_EQ(ReadFile(tmp / "a.txt"), "hello\nworld\n");
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"a.txt"});
  dataset::WriteTextFile(tmp / "a.txt", "replaced");
  EXPECT_EQ(ReadFile(tmp / "a.txt"), "replaced");
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"a.txt"});
}

TEST(WriteTextFile, CannotCreateIsIoError) {
  rfutest::TempDir tmp;
  EXPECT_THROW(dataset::WriteTextFile(tmp / "no_dir" / "a.txt", "x"), dataset::IoError);
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

// When the final rename fails (here: the target is a non-empty directory) the temporary is removed
// too.
TEST(WriteTextFile, FailedRenameLeavesNoTemporary) {
  rfutest::TempDir tmp;
  fs::create_directories(tmp / "target" / "inside");
  EXPECT_THROW(dataset::WriteTextFile(tmp / "target", "x"), dataset::IoError);
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"target"});
}

TEST(WriteJsonFile, TwoSpaceIndentAndNewline) {
  rfutest::TempDir tmp;
  const json j = MinimalManifest();
  dataset::WriteJsonFile(tmp / "manifest.json", j);
  const std::string text = ReadFile(tmp / "manifest.json");
  EXPECT_EQ(text, j.dump(2) + "\n");
  EXPECT_EQ(json::parse(text), j);
  EXPECT_EQ(Listing(tmp.path()), std::vector<std::string>{"manifest.json"});
}

// ---------------------------------------------------------------------------------------------------
// Robustness (docs/robustness.md): what the bad-input catalogue and the fuzzers found

TEST(ReadManifestError, NumberBeyondTheRangeOfADouble) {
  // nlohmann::json reports it as out_of_range, not parse_error: it used to escape as an internal
  // error.
  DatasetDir d;
  WriteFile(d.manifest(),
            MinimalManifest().dump().replace(MinimalManifest().dump().find("2.5"), 3, "1e400"));
  const std::string msg = d.Error();
  EXPECT_THAT(msg, HasSubstr("malformed JSON"));
  EXPECT_THAT(msg, HasSubstr("1e400"));
}

TEST(ReadManifestError, DeepNestingIsRefusedBeforeItIsBuilt) {
  // Printing or copying 100000 levels recursed until the stack overflowed.
  DatasetDir d;
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  WriteFile(d.manifest(), R"({"format": )" + deep + "}");
  EXPECT_THAT(d.Error(), HasSubstr("nested deeper than 64 levels"));
  json j = MinimalManifest();
  json nest = 1;
  for (int i = 0; i < 64; ++i) nest = json::array({nest});
  j["seeds"] = nest;  // 65 levels below the top: refused (a block the reader does not type)
  EXPECT_THAT(d.ManifestError(j), HasSubstr("nested deeper than 64 levels"));
  j["seeds"] = nest[0];  // 64: accepted
  d.WriteManifest(j);
  EXPECT_NO_THROW(dataset::ReadManifest(d.dir()));
}

TEST(ReadManifestError, ArraysAndObjectsAreNotPrintedInMessages) {
  DatasetDir d;
  json j = MinimalManifest();
  j["format"] = json::array({1, 2, 3});
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'format': value [...] (an array of 3)"));
  j = MinimalManifest();
  j["format_version"] = {{"major", 1}};
  EXPECT_THAT(d.ManifestError(j),
              HasSubstr("field 'format_version': value {...} (an object of 1 fields)"));
  j = MinimalManifest();
  j["format"] = std::string(1000, 'f');
  EXPECT_LT(d.ManifestError(j).size(), 400u);
  j = MinimalManifest();
  j["units"] = "SI";
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'units': value \"SI\" is not an object"));
}

TEST(ReadManifestError, ImuNamesArePlainUniqueFileNames) {
  DatasetDir d;
  json j = MinimalManifest();
  for (const char* bad : {"", ".", "..", "../x", "a/b", "a\\b", "a\nb"}) {
    j["imus"][0]["name"] = bad;
    const std::string msg = d.ManifestError(j);
    EXPECT_THAT(msg, HasSubstr("field 'imus[0].name'")) << bad;
    EXPECT_THAT(msg, HasSubstr("is not a plain file name")) << bad;
  }
  j = MinimalManifest();
  j["imus"].push_back({{"name", "imu_outer"}});
  EXPECT_THAT(d.ManifestError(j),
              HasSubstr("field 'imus[1].name': value \"imu_outer\" appears twice"));
  j = MinimalManifest();
  j["imus"][0] = "imu_outer";
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'imus[0].name': missing"));
}

TEST(ReadManifestError, TrialIdsWithControlCharacters) {
  DatasetDir d;
  json j = MinimalManifest();
  j["trials"][0]["id"] = std::string("trial\0_001", 10);
  const std::string msg = d.ManifestError(j);
  EXPECT_THAT(
      msg, HasSubstr("field 'trials[0].id': value \"trial\\x00_001\" is not a plain folder name"));
  j["trials"][0] = "trial_001";
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'trials[0].id'"));
}

TEST(ReadManifestError, SampleCountAndPeriodMustBePositive) {
  DatasetDir d;
  json j = MinimalManifest();
  for (const json& bad : {json(0), json(-3), json(2.5), json("2")}) {
    j["trials"][0]["imu_samples"] = bad;
    EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'trials[0].imu_samples': value " + bad.dump()))
        << bad;
  }
  j = MinimalManifest();
  for (const json& bad : {json(0), json(-0.01), json("0.005"), json(nullptr)}) {
    j["trials"][0]["imu_sample_period_s"] = bad;
    EXPECT_THAT(d.ManifestError(j),
                HasSubstr("field 'trials[0].imu_sample_period_s': value " + bad.dump()))
        << bad;
  }
  j = MinimalManifest();
  j["trials"][0]["imu_samples"] = 2;
  j["trials"][0]["imu_sample_period_s"] = 0.005;
  d.WriteManifest(j);
  const auto m = dataset::ReadManifest(d.dir());
  EXPECT_EQ(m.trials[0].imu_samples, std::optional<std::size_t>(2));
  EXPECT_EQ(m.trials[0].imu_sample_period_s, 0.005);
  EXPECT_EQ(m.trials[0].index, 0u);
}

TEST(ReadManifestError, AStagingDirectoryIsNeverADataset) {
  rfutest::TempDir tmp;
  const fs::path staging = tmp / "ds.partial";
  fs::create_directories(staging / "trials" / "trial_001");
  WriteFile(staging / "trials" / "trial_001" / "imu_outer.csv", kImuCsv);
  WriteFile(staging / "manifest.json",
            MinimalManifest().dump());  // complete, but never moved into place
  for (const fs::path& p : {staging, staging / ""}) {
    const std::string msg = ErrorOf<dataset::FormatError>([&] { dataset::ReadManifest(p); });
    EXPECT_THAT(msg, HasSubstr("staging directory")) << p;
  }
  fs::rename(staging, tmp / "ds");
  EXPECT_NO_THROW(dataset::ReadManifest(tmp / "ds"));
}

// A trial whose manifest says 4 samples every 0.005 s, with `imu_csv` as its IMU file.
std::string TrialError(const std::string& imu_csv) {
  DatasetDir d;
  json j = MinimalManifest();
  j["trials"][0]["imu_samples"] = 4;
  j["trials"][0]["imu_sample_period_s"] = 0.005;
  d.WriteManifest(j);
  WriteFile(d.dir() / "trials" / "trial_001" / "imu_outer.csv", imu_csv);
  const auto m = dataset::ReadManifest(d.dir());
  const std::string msg =
      ErrorOf<dataset::FormatError>([&] { dataset::ReadTrial(m, m.trials[0]); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_THAT(msg, HasSubstr("imu_outer.csv"));
  return msg;
}

constexpr const char* kImuHeader =
    "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_uT,"
    "mag_z_uT\n";
constexpr const char* kImuCells = ",0.1,0.2,0.3,0,0,9.81,20,0,-40\n";

std::string ImuRows(const std::vector<double>& t) {
  std::string out = kImuHeader;
  for (const double v : t) out += dataset::FormatNumber(v) + kImuCells;
  return out;
}

TEST(ReadTrialError, ImuFileShorterOrLongerThanTheManifestSays) {
  // Cut at a row boundary, every row still valid: only the manifest's count shows it.
  std::string msg = TrialError(ImuRows({0, 0.005, 0.01}));
  EXPECT_THAT(msg, HasSubstr("imu_outer.csv: 3 data rows"));
  EXPECT_THAT(msg, HasSubstr("field 'trials[0].imu_samples' has value 4"));
  msg = TrialError(ImuRows({0, 0.005, 0.01, 0.015, 0.02}));
  EXPECT_THAT(msg, HasSubstr("imu_outer.csv: 5 data rows"));
}

TEST(ReadTrialError, GapInTime) {
  const std::string msg = TrialError(ImuRows({0, 0.005, 0.02, 0.025}));
  EXPECT_THAT(msg, HasSubstr("imu_outer.csv:4: column 't_s': value '0.02': a gap of 0.01"));
  EXPECT_THAT(msg, HasSubstr("trials[0].imu_sample_period_s"));
}

TEST(ReadTrial, StepsUpToOneAndAHalfPeriodsAreNoGap) {
  DatasetDir d;
  json j = MinimalManifest();
  j["trials"][0]["imu_samples"] = 4;
  j["trials"][0]["imu_sample_period_s"] = 0.005;
  d.WriteManifest(j);
  WriteFile(d.dir() / "trials" / "trial_001" / "imu_outer.csv", ImuRows({0, 0.005, 0.012, 0.017}));
  const auto m = dataset::ReadManifest(d.dir());
  EXPECT_EQ(dataset::ReadTrial(m, m.trials[0]).imu.at("imu_outer").imu.size(), 4u);
}

TEST(ReadManifestError, OptionalBlocksThatReadersRelyOn) {
  // rfulab estimate read these unchecked: a quaternion given as a string or a pair naming an IMU
  // that is not listed ended as a json type_error or std::map::at (exit status 1).
  DatasetDir d;
  const json gimbal = {{"joint", "j2"},
                       {"proximal_imu", "imu_outer"},
                       {"distal_imu", "imu_outer"},
                       {"q_S3S2_null", {0.5, -0.5, -0.5, -0.5}},
                       {"j2_S3", {0, 1, 0}}};
  json j = MinimalManifest();
  j["gimbal"] = gimbal;
  d.WriteManifest(j);
  EXPECT_NO_THROW(dataset::ReadManifest(d.dir()));
  j["gimbal"]["q_S3S2_null"] = "x";
  EXPECT_THAT(d.ManifestError(j),
              HasSubstr("field 'gimbal.q_S3S2_null': value \"x\" is not a list of 4 numbers"));
  j["gimbal"] = gimbal;
  j["gimbal"]["j2_S3"] = {0, nullptr, 0};
  EXPECT_THAT(d.ManifestError(j),
              HasSubstr("field 'gimbal.j2_S3[1]': value null is not a finite number"));
  j["gimbal"] = gimbal;
  j["gimbal"]["distal_imu"] = "imu3";
  EXPECT_THAT(
      d.ManifestError(j),
      HasSubstr("field 'gimbal.distal_imu': value \"imu3\" is not one of the manifest's imus"));
  j["gimbal"] = gimbal;
  j["gimbal"].erase("joint");
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'gimbal.joint': missing"));
  j = MinimalManifest();
  j["pairs"] = json::array({{{"joint", "knee"}, {"proximal", "imu_outer"}, {"distal", "shank"}}});
  EXPECT_THAT(
      d.ManifestError(j),
      HasSubstr("field 'pairs[0].distal': value \"shank\" is not one of the manifest's imus"));
  j["pairs"] = json::array();
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'pairs': must be a non-empty array"));
  j = MinimalManifest();
  j["imus"][0]["lateral_hint_S"] = {1, 2};
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'imus[0].lateral_hint_S'"));
  j = MinimalManifest();
  j["subjects"] =
      json::array({{{"id", "s01"}, {"mountings", {{"imu_outer", {{"q_SB", {1, 0, 0}}}}}}}});
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'subjects[0].mountings.imu_outer.q_SB'"));
  j = MinimalManifest();
  j["trials"][0]["subject"] = 1;
  EXPECT_THAT(d.ManifestError(j), HasSubstr("field 'trials[0].subject': value 1 is not a string"));
}

// A rig-like manifest with every typed block: two IMUs, one pair, a subject, score_phases,
// static_pose and a scenario.
json TypedManifest() {
  json j = MinimalManifest();
  j["model"] = {{"name", "arm"}, {"file", "arm.xml"}, {"kind", "rig"}};
  j["imus"] = json::array({{{"name", "imu_outer"}, {"site", "s_outer"}, {"body", "upper"}},
                           {{"name", "imu_inner"}, {"lateral_hint_S", {0, 0, -1}}}});
  j["pairs"] = json::array({{{"joint", "elbow"},
                             {"proximal", "imu_outer"},
                             {"distal", "imu_inner"},
                             {"sequence", "ZYX"},
                             {"axis_names", {"flexion", "pronation", "deviation"}},
                             {"signs", {-1, 1, 1}},
                             {"hinge", false},
                             {"hinge_from", "model"},
                             {"chain", "proximal_is_ancestor"}}});
  j["subjects"] = json::array(
      {{{"id", "rig"},
        {"mountings",
         {{"imu_outer", {{"segment", "upper"}, {"q_SB", {0, 1, 0, 0}}, {"p_BS_B_m", {0.1, 0, 0}}}},
          {"imu_inner", {{"q_SB", {1, 0, 0, 0}}}}}}}});
  j["trials"][0]["subject"] = "rig";
  j["score_phases"] = {"activities"};
  j["static_pose"] = {{"phase", "static_pre"},
                      {"t_s", 1.5},
                      {"q_WB", {{"imu_outer", {1, 0, 0, 0}}, {"imu_inner", {0, 0, 0, 1}}}},
                      {"base_imu", "imu_outer"},
                      {"heading_axis_B", {1, 0, 0}},
                      {"heading_axis_S", {0, 0, 1}}};
  j["scenario"] = {{"name", "arm"},
                   {"seed", 7},
                   {"duration_s", 9.0},
                   {"imu", {{"sample_period_ms", 10.0}, {"preset", "ideal"}}}};
  return j;
}

TEST(ReadManifest, ParsesEveryBlockIntoTypedFieldsOnce) {
  DatasetDir d;
  WriteFile(d.dir() / "trials" / "trial_001" / "imu_inner.csv", kImuCsv);
  d.WriteManifest(TypedManifest());
  const dataset::Manifest m = dataset::ReadManifest(d.dir());
  EXPECT_EQ(m.model.name, "arm");
  EXPECT_EQ(m.model.file, "arm.xml");
  EXPECT_EQ(m.model.kind, dataset::ModelKind::kRig);
  ASSERT_EQ(m.imus.size(), 2u);
  EXPECT_EQ(m.imus[0].site, "s_outer");
  EXPECT_EQ(m.imus[0].body, "upper");
  EXPECT_FALSE(m.imus[0].lateral_hint_S);
  ASSERT_TRUE(m.imus[1].lateral_hint_S);
  EXPECT_EQ(*m.imus[1].lateral_hint_S, rfu::Vec3(0, 0, -1));
  ASSERT_EQ(m.pairs.size(), 1u);
  const dataset::JointPair& p = m.pairs[0];
  EXPECT_EQ(p.joint, "elbow");
  EXPECT_EQ(p.proximal, "imu_outer");
  EXPECT_EQ(p.distal, "imu_inner");
  ASSERT_TRUE(p.sequence);
  EXPECT_EQ(p.sequence->Name(), "ZYX");
  EXPECT_THAT(p.axis_names, ElementsAre("flexion", "pronation", "deviation"));
  EXPECT_THAT(p.signs, ElementsAre(-1.0, 1.0, 1.0));
  EXPECT_FALSE(p.hinge);
  EXPECT_EQ(p.hinge_from, "model");
  EXPECT_EQ(p.chain, "proximal_is_ancestor");
  ASSERT_EQ(m.subjects.size(), 1u);
  const dataset::Subject* s = m.SubjectOf(m.trials[0]);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->id, "rig");
  // A half turn about x: q_SB [0, 1, 0, 0] maps y to -y.
  EXPECT_NEAR((s->mountings.at("imu_outer").q_SB * rfu::Vec3::UnitY() + rfu::Vec3::UnitY()).norm(),
              0.0, 1e-15);
  EXPECT_EQ(s->mountings.at("imu_outer").segment, "upper");
  EXPECT_EQ(*s->mountings.at("imu_outer").p_BS_B_m, rfu::Vec3(0.1, 0, 0));
  EXPECT_FALSE(s->mountings.at("imu_inner").p_BS_B_m);
  EXPECT_THAT(m.score_phases, ElementsAre("activities"));
  ASSERT_TRUE(m.static_pose);
  EXPECT_EQ(m.static_pose->phase, dataset::kPhaseStaticPre);
  EXPECT_EQ(m.static_pose->t_s, 1.5);
  EXPECT_EQ(m.static_pose->base_imu, "imu_outer");
  EXPECT_EQ(m.static_pose->q_WB.at("imu_inner").z(), 1.0);
  EXPECT_EQ(m.static_pose->heading_axis_S, rfu::Vec3::UnitZ());
  ASSERT_TRUE(m.scenario);
  EXPECT_EQ(m.scenario->name, "arm");
  EXPECT_EQ(m.scenario->seed, 7u);
  EXPECT_EQ(m.scenario->imu_sample_period_ms, 10.0);
  EXPECT_EQ(m.scenario->imu_preset, "ideal");
  EXPECT_FALSE(m.gimbal);
}

TEST(ReadManifest, ModelKindFromTheManifestOrItsBlocks) {
  DatasetDir d;
  json j = MinimalManifest();
  d.WriteManifest(j);
  EXPECT_EQ(dataset::ReadManifest(d.dir()).model.kind, dataset::ModelKind::kOther);
  j["pairs"] =
      json::array({{{"joint", "knee"}, {"proximal", "imu_outer"}, {"distal", "imu_outer"}}});
  d.WriteManifest(j);
  const dataset::Manifest walking = dataset::ReadManifest(d.dir());
  EXPECT_EQ(walking.model.kind, dataset::ModelKind::kWalking);
  // A walking pair has no sequence: the ISB angles, default axis names, signs and hinge.
  EXPECT_FALSE(walking.pairs[0].sequence);
  EXPECT_THAT(walking.pairs[0].axis_names, ElementsAre("flexion", "adduction", "rotation"));
  EXPECT_TRUE(walking.pairs[0].hinge);
  j["model"]["kind"] = "gimbal";
  d.WriteManifest(j);
  EXPECT_EQ(dataset::ReadManifest(d.dir()).model.kind, dataset::ModelKind::kGimbal);
  EXPECT_STREQ(dataset::ToString(dataset::ModelKind::kRig), "rig");
}

TEST(ReadManifestError, TypedFieldsNameTheFieldAndValue) {
  DatasetDir d;
  WriteFile(d.dir() / "trials" / "trial_001" / "imu_inner.csv", kImuCsv);
  d.WriteManifest(TypedManifest());
  ASSERT_NO_THROW(dataset::ReadManifest(d.dir()));
  struct Case {
    std::function<void(json&)> edit;
    std::string want;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["model"]["kind"] = "robot"; },
       "field 'model.kind': value \"robot\" is not \"gimbal\", \"walking\" or \"rig\""},
      {[](json& j) { j["model"]["file"] = 3; }, "field 'model.file': value 3 is not a string"},
      {[](json& j) { j["imus"][0]["body"] = true; },
       "field 'imus[0].body': value true is not a string"},
      {[](json& j) { j["pairs"][0]["sequence"] = "ZZX"; },
       "field 'pairs[0].sequence': value \"ZZX\": must be one of"},
      {[](json& j) {
         j["pairs"][0]["axis_names"] = {"a", "b"};
       },
       "field 'pairs[0].axis_names': value [...] (an array of 2) is not a list of 3 names"},
      {[](json& j) { j["pairs"][0]["axis_names"][2] = 5; },
       "field 'pairs[0].axis_names[2]': value 5 is not a name"},
      {[](json& j) { j["pairs"][0]["signs"][1] = 2; },
       "field 'pairs[0].signs[1]': value 2 is not 1 or -1"},
      {[](json& j) { j["pairs"][0]["hinge"] = "yes"; },
       "field 'pairs[0].hinge': value \"yes\" is not true or false"},
      {[](json& j) { j["pairs"][0].erase("proximal"); }, "field 'pairs[0].proximal': missing"},
      {[](json& j) { j["subjects"][0]["mountings"]["imu_outer"]["p_BS_B_m"] = "x"; },
       "field 'subjects[0].mountings.imu_outer.p_BS_B_m': value \"x\" is not a list of 3 numbers"},
      {[](json& j) { j["subjects"].push_back(j["subjects"][0]); },
       "field 'subjects[1].id': value \"rig\" appears twice"},
      {[](json& j) { j["score_phases"] = "activities"; },
       "field 'score_phases': value \"activities\" is not a list of phase labels"},
      {[](json& j) {
         j["score_phases"] = {"activities", 4};
       },
       "field 'score_phases[1]': value 4: not a phase label"},
      {[](json& j) { j["static_pose"].erase("phase"); },
       "field 'static_pose.phase': missing or not a string"},
      {[](json& j) {
         j["static_pose"]["q_WB"]["imu_inner"] = {1, 0};
       },
       "field 'static_pose.q_WB.imu_inner': value [...] (an array of 2) is not a list of 4 "
       "numbers"},
      {[](json& j) { j["static_pose"]["base_imu"] = "pelvis"; },
       "field 'static_pose.base_imu': value \"pelvis\" is not one of the manifest's imus"},
      {[](json& j) { j["static_pose"].erase("heading_axis_S"); },
       "field 'static_pose.heading_axis_S': missing"},
      {[](json& j) { j["scenario"]["seed"] = -1; },
       "field 'scenario.seed': value -1 is not a non-negative integer"},
      {[](json& j) { j["scenario"]["imu"]["sample_period_ms"] = "10"; },
       "field 'scenario.imu.sample_period_ms': value \"10\" is not a finite number"},
  };
  for (const Case& c : cases) {
    json j = TypedManifest();
    c.edit(j);
    EXPECT_THAT(d.ManifestError(j), HasSubstr(c.want));
  }
}

}  // namespace

namespace {

// A manifest whose trial was calibrated per block: a calibration recording before and one after.
json PerBlockManifest() {
  json j = MinimalManifest();
  j["calibrations"] =
      json::array({{{"id", "cal_pre"}, {"duration_s", 1.0}, {"block_start_s", 0}},
                   {{"id", "cal_post"}, {"duration_s", 1.0}, {"block_start_s", 9}}});
  j["trials"][0]["calibration"] = {{"pre", "cal_pre"}, {"post", "cal_post"}};
  j["trials"][0]["block_start_s"] = 4.5;
  return j;
}

}  // namespace

TEST(ReadManifest, CalibrationRecordingsOfABlock) {
  DatasetDir d;
  for (const char* id : {"cal_pre", "cal_post", "trial_001"}) {
    fs::create_directories(d.dir() / "calibrations" / id);
    WriteFile(d.dir() / "calibrations" / id / "imu_outer.csv", kImuCsv);
  }
  d.WriteManifest(PerBlockManifest());
  const dataset::Manifest m = dataset::ReadManifest(d.dir());
  ASSERT_EQ(m.calibrations.size(), 2u);
  EXPECT_EQ(m.calibrations[1].id, "cal_post");
  EXPECT_EQ(m.calibrations[1].group, "calibrations");
  EXPECT_EQ(m.calibrations[1].dir, m.dir / "calibrations" / "cal_post");
  EXPECT_EQ(dataset::TrialTable(m.calibrations[1], "imu_outer"), "calibrations/cal_post/imu_outer");
  EXPECT_EQ(*m.calibrations[1].block_start_s, 9.0);
  EXPECT_EQ(m.trials[0].calibration_pre, "cal_pre");
  EXPECT_EQ(m.trials[0].calibration_post, "cal_post");
  EXPECT_EQ(*m.trials[0].block_start_s, 4.5);
  EXPECT_EQ(m.CalibrationOf("cal_pre"), &m.calibrations[0]);
  EXPECT_EQ(m.CalibrationOf("trial_001"), nullptr);
  // A calibration recording is read as a trial is.
  const dataset::TrialData cal = dataset::ReadTrial(m, m.calibrations[0]);
  EXPECT_EQ(cal.imu.at("imu_outer").imu.size(), 2u);
  // Without calibrations every trial holds its own.
  d.WriteManifest(MinimalManifest());
  EXPECT_TRUE(dataset::ReadManifest(d.dir()).trials[0].calibration_pre.empty());

  const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
      {[](json& j) { j["trials"][0]["calibration"]["pre"] = "cal_mid"; },
       "field 'trials[0].calibration.pre': value \"cal_mid\" is not listed in calibrations"},
      {[](json& j) { j["trials"][0]["calibration"].erase("post"); },
       "field 'trials[0].calibration.post': missing or not a string"},
      {[](json& j) { j["trials"][0]["calibration"] = "cal_pre"; },
       "field 'trials[0].calibration': value \"cal_pre\" is not an object"},
      {[](json& j) { j["calibrations"][1]["block_start_s"] = -1; },
       "field 'calibrations[1].block_start_s': value -1 is not a number >= 0"},
      {[](json& j) { j["calibrations"][0]["id"] = "trial_001"; },
       "field 'trials[0].id': value \"trial_001\" appears twice"},
      {[](json& j) {
         j["calibrations"] = {{"id", "x"}};
       },
       "field 'calibrations': value {...}"},
      {[](json& j) { j["calibrations"][0]["id"] = "cal_gone"; },
       "field 'calibrations[0].id': calibration folder"},
  };
  for (const auto& [edit, want] : cases) {
    json j = PerBlockManifest();
    edit(j);
    EXPECT_THAT(d.ManifestError(j), HasSubstr(want));
  }
}
