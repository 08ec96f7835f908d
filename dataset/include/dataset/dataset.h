#pragma once
// Dataset format v1 (docs/dataset_format.md): a directory with manifest.json and one folder per
// trial.
//
//   <dataset>/manifest.json                 format, version, conventions, units, scenario, seeds,
//   trials <dataset>/trials/<trial>/<imu>.csv      IMU samples (dataset/imu_csv.h columns)
//   <dataset>/trials/<trial>/truth_<imu>.csv  t_s, q_WS_*, p_WS_W_*_m, true signals and biases
//   <dataset>/trials/<trial>/angles.csv     t_s and true joint/gimbal angles [deg] at the IMU
//   sample times <dataset>/trials/<trial>/encoders.csv   t_s and virtual Hall encoder readings
//   [deg] (gimbal) <dataset>/trials/<trial>/phases.csv     phase,t_start_s,t_end_s (protocol phase
//   labels)
//
// A dataset is complete when manifest.json exists with "complete": true. Writers build the dataset
// under a staging name (<dataset>.partial) and rename it into place only after the manifest is
// written.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "dataset/imu_csv.h"
#include "dataset/output_lock.h"

namespace dataset {

inline constexpr const char* kFormatName = "rfulab-dataset";
inline constexpr int kFormatVersion = 1;

// The units block every v1 manifest carries (and the reader checks).
nlohmann::json UnitsJson();
// The conventions block (by name; docs/conventions.md).
nlohmann::json ConventionsJson();

struct TrialInfo {
  std::string id;
  std::filesystem::path dir;  // absolute
  double duration_s = 0.0;
  std::size_t index = 0;  // position in the manifest's list: trials[index]
  std::optional<std::size_t>
      imu_samples;  // rows of every IMU file, where the manifest says (imu_samples)
  double imu_sample_period_s = 0.0;  // nominal IMU sample period where the manifest says, else 0
};

// A step of t_s longer than this many nominal sample periods is a gap (missing samples) in an IMU
// file.
inline constexpr double kMaxStepInPeriods = 1.5;

struct Manifest {
  std::filesystem::path dir;      // dataset directory
  nlohmann::json json;            // everything, as read
  std::string model;              // e.g. "gimbal"
  std::vector<std::string> imus;  // IMU names, in file order
  std::vector<TrialInfo> trials;
};

// Reads and validates <dir>/manifest.json: format name, version, completeness, units, the IMU and
// trial lists (plain, unique names; imu_samples and imu_sample_period_s where given) and that every
// listed file exists. A staging directory (<name>.partial) is refused whatever it holds: it belongs
// to an unfinished run. So is a copy in other tools' conventions (a manifest with an `export`
// block, dataset/export.h) unless `accept_export` (only `rfulab export` reads those). Throws
// FormatError naming the file, field and value.
Manifest ReadManifest(const std::filesystem::path& dir, bool accept_export = false);

// JSON nested deeper than this is refused (manifest.json is about 5 levels deep).
inline constexpr int kMaxJsonDepth = 64;

// Parses JSON read from `in` (the file `file`), refusing nesting deeper than kMaxJsonDepth before
// it is built; throws FormatError "<file>: malformed JSON: ..." (numbers beyond a double included).
nlohmann::json ParseJson(std::istream& in, const std::filesystem::path& file);

// A JSON value for an error message: scalars as JSON text (long strings shortened), arrays and
// objects by kind and size only.
std::string JsonValueText(const nlohmann::json& v);

struct Phase {
  std::string label;
  double t_start_s = 0.0;
  double t_end_s = 0.0;
};
void WritePhases(const std::filesystem::path& path, const std::vector<Phase>& phases);
std::vector<Phase> ReadPhases(const std::filesystem::path& path);

// Everything stored for one trial.
struct TrialData {
  TrialInfo info;
  std::map<std::string, ImuRecording> imu;  // by IMU name
  std::map<std::string, Table> truth;       // truth_<imu>.csv by IMU name (if present)
  Table angles;                             // angles.csv
  Table encoders;                           // encoders.csv (empty if absent)
  std::vector<Phase> phases;
};
// Reads and validates a trial's files. Where the manifest gives them, every IMU file must have
// imu_samples rows and no step of t_s longer than kMaxStepInPeriods sample periods (a gap);
// FormatError otherwise.
TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial);

// Column names of a truth file.
std::vector<std::string> TruthColumns();

// A directory written under a staging name and moved into place by Commit(); if Commit() is never
// reached (exception, early return) the staging directory is removed. An interrupted process leaves
// only
// `<final>.partial`, which never looks complete (ReadManifest refuses it) and is cleared by the
// next run; with InstallInterruptCleanup() (dataset/interrupt.h) SIGINT and SIGTERM remove it
// before the process ends. It holds the output's OutputLock (dataset/output_lock.h) from before the
// existence check until after the commit or the removal, so two processes never share one staging
// directory.
class StagedDir {
 public:
  // Throws IoError if another process is writing `final_dir`, or if it exists and `overwrite` is
  // false.
  StagedDir(std::filesystem::path final_dir, bool overwrite);
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  ~StagedDir();
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  void Commit();

 private:
  std::filesystem::path final_;
  OutputLock lock_;  // taken first, released last
  std::filesystem::path staging_;
  bool committed_ = false;
};

// Writes JSON with 2-space indent and a trailing newline, atomically (temporary name, then rename).
void WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& j);
// Writes text atomically.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace dataset
