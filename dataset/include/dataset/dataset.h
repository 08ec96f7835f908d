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

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "dataset/imu_csv.h"
#include "dataset/output_lock.h"
#include "dataset/storage.h"
#include "rfu/euler.h"
#include "rfu/quat.h"

namespace dataset {

inline constexpr const char* kFormatName = "rfulab-dataset";
inline constexpr int kFormatVersion = 1;

// The units block every v1 manifest carries (and the reader checks).
nlohmann::json UnitsJson();
// The conventions block (by name; docs/conventions.md).
nlohmann::json ConventionsJson();

struct TrialInfo {
  std::string id;
  // "trials", or "calibrations" for a block's calibration recording (the manifest's
  // `calibrations`): its tables are under <dataset>/<group>/<id>/ (HDF5: the group /<group>/<id>).
  std::string group = "trials";
  std::filesystem::path dir;  // absolute
  double duration_s = 0.0;
  std::size_t index = 0;  // position in the manifest's list: trials[index]
  std::optional<std::size_t>
      imu_samples;  // rows of every IMU file, where the manifest says (imu_samples)
  double imu_sample_period_s = 0.0;    // nominal IMU sample period where the manifest says, else 0
  std::optional<std::string> subject;  // the subject's id, where the manifest says (walking, rig)
  // Per-block calibration (docs/dataset_format.md, "Calibration recordings"): the ids of the
  // calibration recordings made before and after this trial's block (trials[].calibration.pre /
  // .post, each listed in `calibrations`); both empty where the trial holds its own calibrations.
  std::string calibration_pre, calibration_post;
  // Where this recording started on its block's clock (trials[].block_start_s,
  // calibrations[].block_start_s), where given [s]: places the recordings of a block in time.
  std::optional<double> block_start_s;
};

// A step of t_s longer than this many nominal sample periods is a gap (missing samples) in an IMU
// file.
inline constexpr double kMaxStepInPeriods = 1.5;

// Protocol phase labels of phases.csv (docs/dataset_format.md, "phases.csv") that readers act on.
// Gimbal:
inline constexpr const char* kPhaseRest = "rest";  // the still start, where filters initialise
inline constexpr const char* kPhaseManualMotion = "manual_motion";
// Walking (docs/walking.md); a rig may use the same labels (its static_pre gives the static_pose
// block):
inline constexpr const char* kPhaseStaticPre = "static_pre";
inline constexpr const char* kPhaseFunctionalPre = "functional_pre";
inline constexpr const char* kPhaseHipAbductionPre = "hip_abduction_pre";
inline constexpr const char* kPhaseWalking = "walking";
// A user's motion file (walking.motion_file): the limb moves from standing to the file's first
// frame in to_motion and back to standing from its last in from_motion; `walking` is the file
// itself, exactly (docs/walking.md, "Your own motion file"). Never scored.
inline constexpr const char* kPhaseToMotion = "to_motion";
inline constexpr const char* kPhaseFromMotion = "from_motion";
inline constexpr const char* kPhaseStaticPost = "static_post";
inline constexpr const char* kPhaseFunctionalPost = "functional_post";
inline constexpr const char* kPhaseHipAbductionPost = "hip_abduction_post";
// A rig's calibration protocol (calibration.protocol: standard, docs/scenarios.md): static_pre,
// functional_pre, together_pre, to_motion, `motion` (the rig's motion itself), from_motion, then
// the _post phases. In `together` the pairs' joints are locked while the rig moves them as one.
inline constexpr const char* kPhaseTogetherPre = "together_pre";
inline constexpr const char* kPhaseTogetherPost = "together_post";
inline constexpr const char* kPhaseMotion = "motion";
// A calibration movement in which the segments of a pair rotate together, for the corrections from
// calibration movements (rfu::PairData::together): hip_abduction_pre/_post (the walking kind) or
// together_pre/_post (a rig's protocol): a label that starts with "hip_abduction", or one of those
// two.
bool IsTogetherPhase(const std::string& label);

// What a dataset holds, from the manifest's blocks.
enum class ModelKind {
  kGimbal,   // the gimbal: a `gimbal` block (model.kind "gimbal", or no kind)
  kWalking,  // the lower limb: hip/knee/ankle `pairs` with ISB angles (model.kind "walking", or no
             // kind and `pairs`)
  kRig,      // model.kind "rig": pairs with their own sequence, axis names and signs
  kOther,    // no kind, no gimbal block and no pairs (e.g. a recording of IMUs alone)
};
// "gimbal", "walking", "rig", "other".
const char* ToString(ModelKind kind);

struct ModelInfo {
  std::string name;  // model.name, e.g. "gimbal", "lower_limb", "arm"
  std::string file;  // model.file where given, else empty
  ModelKind kind = ModelKind::kOther;
};

struct ImuInfo {
  std::string name;                         // plain file name: <trial>/<name>.csv
  std::string site;                         // the model's site where given, else empty
  std::string body;                         // the body (segment) it sits on where given, else empty
  std::optional<rfu::Vec3> lateral_hint_S;  // walking: the segment's lateral axis in S (nominal)
};

// The angle columns of a walking joint (its ISB angles, rfu::JointAnglesFromEstimates), the default
// of every pair's axis_names: the one place they are written.
inline const std::array<std::string, 3> kIsbAxisNames = {"flexion", "adduction", "rotation"};

// A joint between two IMUs' segments (the manifest's `pairs`): the one description of a joint pair
// that the estimation (estimate/estimate.h), the estimates (eval/estimates.h, EstimatesPair) and
// the scoring share.
struct JointPair {
  std::string joint;             // its name: hip, knee, ankle (walking) or a rig's joint name
  std::string proximal, distal;  // IMU names (checked against the manifest's imus)
  // What the joint is anatomically, for the ISB angles of a walking joint
  // (rfu::JointAnglesFromEstimates): the manifest's `role` ("hip", "knee", "ankle"). Absent for a
  // pair with its own `sequence` (a rig). A manifest from before December 2026 has no role: a pair
  // named hip, knee or ankle then has that role, any other such pair is refused (never guessed).
  std::optional<rfu::Joint> role;
  // A rig's joint: q_BpBd is decomposed in this sequence, each angle times `signs`. Absent: the ISB
  // angles of its role.
  std::optional<rfu::CardanSequence> sequence;
  std::array<std::string, 3> axis_names = kIsbAxisNames;  // angle columns
  std::array<double, 3> signs = {1.0, 1.0, 1.0};          // each +1 or -1
  // Exactly one hinge between the segments (default true where the manifest does not say): false
  // rules out the methods that rest on a hinge constraint.
  bool hinge = true;
  std::string hinge_from;  // "scenario" or "model" where given, else empty
  std::string chain;       // "proximal_is_ancestor" or "not_a_chain" where given, else empty
};

// "hip", "knee", "ankle"; JointRoleFromName: the role of such a name, or none.
const char* ToString(rfu::Joint role);
std::optional<rfu::Joint> JointRoleFromName(const std::string& name);

// The gimbal's geometry read off the model (the manifest's `gimbal` block;
// eval/gimbal_deviation.h).
struct GimbalInfo {
  std::string joint;  // the encoder joint between the two IMUs, e.g. "j2"
  std::string proximal_imu, distal_imu;
  rfu::Quat q_S3S2_null = rfu::Quat::Identity();  // the proximal IMU's frame in the distal one's
                                                  // at the null position, as given
  rfu::Vec3 j2_S3 = rfu::Vec3::UnitY();           // the joint axis in the distal IMU, as given
};

// An IMU's true placement on its segment (simulation; subjects[].mountings.<imu>).
struct Mounting {
  rfu::Quat q_SB = rfu::Quat::Identity();
  std::string segment;                // where given, else empty
  std::optional<rfu::Vec3> p_BS_B_m;  // the site's position in its body [m] (rig)
};

struct Subject {
  std::string id;
  std::map<std::string, Mounting> mountings;  // by IMU name (empty where the manifest has none)
};

// A static phase in which each IMU's segment pose is known (the manifest's `static_pose` block;
// estimate/estimate.h, Alignment::kStaticPose).
struct StaticPose {
  std::string phase;                              // its phase label, e.g. kPhaseStaticPre
  std::optional<double> t_s;                      // the instant the pose was taken at, where given
  std::map<std::string, rfu::Quat> q_WB;          // per IMU: its segment's orientation in W
  std::string base_imu;                           // the IMU whose heading fixes the common heading
  rfu::Vec3 heading_axis_B = rfu::Vec3::UnitX();  // the base segment's heading axis
  rfu::Vec3 heading_axis_S = rfu::Vec3::UnitX();  // the base IMU's sensor axis nearest to it
};

// A sensor triad's error parameters as the scenario resolved them, in the triad's unit U (rad/s,
// m/s^2 or uT; scenario.imu.gyr / acc / mag), each where given.
struct ScenarioTriad {
  std::optional<rfu::Vec3> bias_sigma;            // bias_sigma_<U>
  std::optional<double> bias_instability;         // bias_instability_<U>
  std::optional<double> bias_correlation_time_s;  // bias_correlation_time_s
  std::optional<double> noise_density;            // noise_density_<U>_rthz [U/sqrt(Hz)]
  std::optional<double> noise_rms;                // noise_rms_<U>
};

// What readers show of the scenario a simulated dataset was generated from (the manifest's
// `scenario` block, simgen's Scenario::ToJson; `Manifest::json` keeps it whole for copying
// through).
struct ScenarioInfo {
  std::string name;  // where given, else empty
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::optional<double> imu_sample_period_ms;  // scenario.imu.sample_period_ms
  std::string imu_preset;                      // scenario.imu.preset where given, else empty
  ScenarioTriad gyr, acc, mag;                 // scenario.imu.gyr [rad/s], acc [m/s^2], mag [uT]
  std::string field_preset;                    // scenario.field.preset where given, else empty
};

struct Manifest {
  std::filesystem::path dir;  // dataset directory
  // Everything, as read: for copying through (the scenario into a report, `export`), never for
  // reading fields (use the typed members below).
  nlohmann::json json;
  ModelInfo model;
  std::vector<ImuInfo> imus;  // in file order
  std::vector<TrialInfo> trials;
  // Calibration recordings shared by the trials of a block (group "calibrations"; empty where
  // every trial holds its own calibration phases).
  std::vector<TrialInfo> calibrations;
  std::vector<JointPair> pairs;           // empty where the manifest has none (gimbal, recording)
  std::optional<GimbalInfo> gimbal;       // gimbal datasets
  std::vector<Subject> subjects;          // empty where the manifest has none
  std::vector<std::string> score_phases;  // a rig's scored phases (empty: the whole trial)
  std::optional<StaticPose> static_pose;
  std::optional<ScenarioInfo> scenario;  // simulated datasets
  StorageInfo storage;                   // where the tables are (CSV files or one HDF5 file)

  std::vector<std::string> ImuNames() const;
  // The subject of `trial` (its `subject` listed in `subjects`), or nullptr.
  const Subject* SubjectOf(const TrialInfo& trial) const;
  // The calibration recording `id` (listed in `calibrations`), or nullptr.
  const TrialInfo* CalibrationOf(const std::string& id) const;
  // The manifest file, for messages.
  std::filesystem::path file() const { return dir / "manifest.json"; }
};

// Reads and validates <dir>/manifest.json once, into the typed members: format name, version,
// completeness, units, the model, the IMU and trial lists (plain, unique names; imu_samples and
// imu_sample_period_s where given) and that every listed file exists; the optional blocks (gimbal,
// pairs, subjects, score_phases, static_pose) where present. A staging directory (<name>.partial)
// is refused whatever it holds: it belongs to an unfinished run. So is a copy in other tools'
// conventions (a manifest with an `export` block, dataset/export.h) unless `accept_export` (only
// `rfulab export` reads those). Throws FormatError naming the file, field and value.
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
  Table omc_angles;  // omc_angles.csv: the virtual optical reference's angles (empty if absent)
  Table encoders;    // encoders.csv (empty if absent)
  std::vector<Phase> phases;
};
// Reads and validates a trial's files. Where the manifest gives them, every IMU file must have
// imu_samples rows and no step of t_s longer than kMaxStepInPeriods sample periods (a gap);
// FormatError otherwise.
TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial);
// What of a trial to read: everything, or the IMU recordings and phases alone (a pass over the
// signals, e.g. estimate's joint-axis fits before estimating: no truth, angles or encoders).
enum class TrialParts { kAll, kSignals };
TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial, TrialParts parts);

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
