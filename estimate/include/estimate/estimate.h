#pragma once
// The estimation pipeline (`rfulab estimate`; CMake target `estimate`): over a whole dataset
// (simulated or recorded), per trial: orientation filter on every IMU; per joint pair the joint
// axis (Seel 2014), every RFU method's correction q_E1E2(t) and, for walking, the joint angles
// through functional-calibration alignments (Palermo 2014).
//
// The estimates are typed values in memory (eval/estimates.h): EstimateTrial gives one trial's,
// EstimateDataset every trial's, and score takes them as they are (eval/score.h). Files are one
// sink of them: WriteEstimates, and RunEstimate (estimate and write, one trial in memory per job).
//
// Output (docs/cli.md, "estimate"):
//   <out>/manifest.json                     format "rfulab-estimates", version 1, dataset, filter,
//                                           alignment, methods, pairs, trials
//   <out>/<trial>/orientation_<imu>.csv     t_s, q_ES_qw, q_ES_qx, q_ES_qy, q_ES_qz
//   <out>/<trial>/<pair>_<method>.csv       t_s, q_E1E2_qw..qz [, <joint>_<axis>_deg x 3: flexion,
//                                           adduction, rotation, or a rig pair's axis_names]
//                                           [, fusion_weight]; none for a hinge method on a rig
//                                           joint that is not a hinge (summary status "not_hinge")
//   <out>/<trial>/summary.json              joint axes, alignments (and their errors against the
//                                           truth when the dataset has it), each method's status

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dataset/storage.h"
#include "eval/estimates.h"
#include "eval/orientation.h"
#include "rfu/joint_axis.h"
#include "rfu/rfu_methods.h"

namespace dataset {
struct Manifest;
struct TrialInfo;
class Hdf5Writer;
}  // namespace dataset

namespace eval {

// How each IMU's mounting q_SB on its segment is found (docs/cli.md, "estimate").
enum class Alignment {
  kAuto,   // rig datasets: truth; others: functional where the dataset has the walking protocol
  kTruth,  // the manifest's true mountings (simulation): isolates the filter and RFU errors
  kFunctional,  // Palermo et al. 2014 from the static_pre and functional_pre phases (walking
                // protocol)
  // OpenSense-style: each IMU's mean orientation over a static phase in which the segments' pose is
  // known (the manifest's static_pose block), one common heading from the base IMU's heading axis
  // (docs/cli.md)
  kStaticPose,
};
const char* ToString(Alignment alignment);  // "auto", "truth", "functional", "static_pose"
// Throws std::invalid_argument "--alignment: value '...'" for anything else.
Alignment AlignmentFromName(const std::string& name);

// Where each pair's joint axis comes from.
enum class AxisSource {
  kAuto,  // kKnown where the dataset declares its design's axes (the gimbal), else kIdentified
  kIdentified,  // fitted on the trial (rfu::IdentifyJointAxis with EstimateOptions::joint_axis)
  // The dataset's design axes (the gimbal's manifest block `gimbal`: j2_S3 and q_S3S2_null, read
  // off the model: the paper's IMUs were aligned with the gimbal's known axes, Yi et al. 2021
  // Section 3.1); refused on a dataset that declares none.
  kKnown,
};

struct EstimateOptions {
  FilterConfig filter;
  Alignment alignment = Alignment::kAuto;
  std::vector<std::string> methods = rfu::RfuMethodNames();
  rfu::RfuParams rfu;
  // The joint axis fit of every pair (default: gyroscope and accelerometer residuals on the joint
  // centre's accelerations; residual kGyr: Seel 2014's gyroscope residual alone, as before
  // December 2026).
  rfu::JointAxisParams joint_axis;
  // kAuto: the gimbal's axes are its design's. Identifying them there does not work: the proximal
  // IMU turns about j1 alone, so Seel's residual cannot tell the axis apart from any other
  // perpendicular to j1 (identifiability below 0.01 on the paper gimbal; the fits were 44-86 deg
  // off in 3 of its 5 trials before December 2026, and no samples at all in a fourth).
  AxisSource axis_source = AxisSource::kAuto;
  bool overwrite = false;  // RunEstimate, WriteEstimates: replace an existing output
  int jobs = 0;            // trials in parallel; the output is byte-identical for any value
  // RunEstimate: CSV files (default) or one HDF5 file, estimates.h5 (docs/dataset_format.md).
  dataset::StorageOptions storage;
  std::function<void(int, int)> progress;  // (trials done, total) after each trial; may be empty
};

// Every function below first checks `options` against the dataset (std::invalid_argument naming
// the option: an unknown method, an alignment the dataset cannot give; dataset::FormatError naming
// the manifest field: no pairs) and resolves them: kAuto is truth for a rig, else functional; after
// a 6D filter the RFU methods do not read the field either (rfu.use_magnetometer false).

// One trial's estimates (reads the trial's files). Throws dataset::FormatError for a trial whose
// files do not allow them (two IMUs of a pair at different times, no true mounting for
// Alignment::kTruth, no samples in the static_pose phase).
TrialEstimates EstimateTrial(const dataset::Manifest& manifest, const dataset::TrialInfo& trial,
                             const EstimateOptions& options);
// The same with the dataset-level part given (EstimatesHeader of the same manifest and options):
// what a caller estimating trial after trial passes, so that it is worked out once.
TrialEstimates EstimateTrial(const dataset::Manifest& manifest, const dataset::TrialInfo& trial,
                             const EstimateOptions& options, const DatasetEstimates& header);

// The dataset-level part of the estimates (filter, alignment, methods, pairs; `trials` empty), with
// `options` checked and resolved as above: what EstimateDataset returns besides the trials. Where a
// method rests on the joint axis it reads every trial once to fit each pair's axis (kept in
// axis_fits for EstimateTrial): a hinge pair whose axis some trial's movement does not determine
// has those methods skipped (kAxisNotIdentifiedStatus). EstimateTrial without a header gives the
// same status for its own trial alone.
DatasetEstimates EstimatesHeader(const dataset::Manifest& manifest, const EstimateOptions& options);

// Every trial's estimates, in memory (options.jobs trials in parallel, options.progress after
// each). A dataset's estimates take about 60 bytes per sample, pair and method: for large datasets
// RunEstimate, which holds one trial per job.
DatasetEstimates EstimateDataset(const dataset::Manifest& manifest, const EstimateOptions& options);

// The sink: writes `estimates` in the layout above into `out_dir`, staged (dataset::StagedDir;
// refused if it exists, unless `overwrite`).
void WriteEstimates(const DatasetEstimates& estimates, const std::filesystem::path& out_dir,
                    bool overwrite, const dataset::StorageOptions& storage = {});
// One trial's files (orientations, pair/method CSVs, summary.json) into `dir` (created); with
// `hdf5`, the tables go to the datasets <group>/<name> of that file instead (summary.json stays in
// `dir`).
void WriteTrialEstimates(const TrialEstimates& trial, const std::filesystem::path& dir,
                         dataset::Hdf5Writer* hdf5 = nullptr, const std::string& group = "");

// `rfulab estimate`: ReadManifest, then per trial EstimateTrial and WriteTrialEstimates into a
// staged `out_dir`; the same files as EstimateDataset + WriteEstimates.
void RunEstimate(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_dir,
                 const EstimateOptions& options);

}  // namespace eval
