#pragma once
// The files of estimates (docs/cli.md, "estimate"; docs/dataset_format.md, "Estimates of other
// programs"): their names, defined once, and their reader back into the typed values of
// eval/estimates.h. `rfulab estimate` writes them (estimate/estimate.h, WriteEstimates); score, the
// walking report and the Python package read them here.
//
//   <dir>/manifest.json                 format "rfulab-estimates", format_version 1, methods,
//   trials
//                                       [, dataset, filter, alignment, pairs, complete, storage]
//   <trial dir>/orientation_<imu>       t_s, q_ES_qw..qz                     (optional per IMU)
//   <trial dir>/<joint>_<method>        t_s, <joint>_<axis>_deg x 3 [, q_E1E2_qw..qz]
//                                       [, fusion_weight]
// as CSV files or as the datasets of one estimates.h5 (the manifest's storage block).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/table_store.h"
#include "eval/estimates.h"

namespace eval {

inline constexpr const char* kEstimatesFormat = "rfulab-estimates";
inline constexpr int kEstimatesFormatVersion = 1;
inline constexpr const char* kOrientationStem = "q_ES";  // q_ES_qw, q_ES_qx, q_ES_qy, q_ES_qz
inline constexpr const char* kCorrectionStem = "q_E1E2";
inline constexpr const char* kFusionWeightColumn = "fusion_weight";

std::string OrientationTableName(const std::string& imu);  // "orientation_<imu>"
std::string MethodTableName(const std::string& joint,
                            const std::string& method);  // "<joint>_<method>"
// A joint-angle column, "<joint>_<axis>_deg" (the estimates' and the dataset's angles.csv).
std::string AngleColumn(const std::string& joint, const std::string& axis);
std::vector<std::string> QuatColumns(const std::string& stem);  // <stem>_qw, _qx, _qy, _qz

// Quaternion series from the four columns <stem>_qw.._qz of a table (e.g. "q_E1E2", "q_WS").
std::vector<rfu::Quat> QuatSeries(const dataset::Table& t, const std::string& stem);

// `t`'s t_s column is `t_ref` (within 1e-9 s), else dataset::FormatError naming `t`'s file and
// line and `ref_file`. Returns `t`.
const dataset::Table& CheckSampleTimes(const dataset::Table& t, const std::vector<double>& t_ref,
                                       const std::string& ref_file);

// An estimates directory opened: its manifest read and checked, its tables' store.
struct EstimatesDir {
  struct Trial {
    std::string id;
    std::string dir;  // its folder (generic, relative to the estimates directory)
  };
  std::filesystem::path dir;
  nlohmann::json manifest;  // as read (the Python package passes it on)
  // The dataset-level part: dataset, filter, alignment (empty where the manifest has none),
  // methods, and the pairs where the manifest lists them (another program's need not); no trials.
  DatasetEstimates header;
  std::vector<Trial> trials;  // the manifest's, in its order
  dataset::TableStore tables;
  const Trial* FindTrial(const std::string& id) const;  // nullptr if none
};

// Reads and validates <dir>/manifest.json (format "rfulab-estimates" v1, methods, trials with their
// folders inside `dir`; "complete" must be true where present). `path` is the estimates directory
// or its estimates.h5. Throws dataset::FormatError naming the file, field and value.
EstimatesDir OpenEstimates(const std::filesystem::path& path);

// The sample times a read series must have, for messages naming the file they come from (the
// dataset's angles.csv); null: not checked.
struct SampleTimes {
  const std::vector<double>* t_s = nullptr;
  std::string file;
};

// One IMU's orientation estimate of `trial`, if it has one (HasOrientation).
bool HasOrientation(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                    const std::string& imu);
OrientationEstimate ReadOrientation(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                                    const std::string& imu, const SampleTimes& check = {});
// One method's estimates on `pair` of `trial`: the joint angles about pair.axis_names (required),
// the correction where all four q_E1E2 columns are there (none: q_E1E2 empty; some: FormatError),
// the fusion weight where given. `t_s` receives the table's sample times.
MethodEstimate ReadMethod(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                          const EstimatesPair& pair, const std::string& method,
                          std::vector<double>* t_s, const SampleTimes& check = {});

// One trial's estimates: the orientation of each of `imus` that has one; per pair, every method of
// the header (pair.skipped: status not_hinge, nothing read). Every series of a pair has the pair's
// sample times (FormatError naming the file otherwise). Joint axes, centres and alignments are not
// in the tables (summary.json has them) and stay at their defaults.
TrialEstimates ReadTrialEstimates(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                                  const std::vector<std::string>& imus,
                                  const std::vector<EstimatesPair>& pairs,
                                  const SampleTimes& check = {});

// Every trial of the estimates at `path` (a directory or its estimates.h5), with the pairs its
// manifest lists and the IMUs those pairs name. FormatError where the manifest lists no pairs
// (another program's estimates: read them with their dataset, ReadTrialEstimates).
DatasetEstimates ReadEstimates(const std::filesystem::path& path);

}  // namespace eval
