#pragma once
// Scoring of `rfulab estimate` output against a simulated walking or rig dataset's exact truth
// (docs/evaluation.md, docs/cli.md "score"):
//   rmse.csv              subject,trial,joint,axis,method,reference,rmse_deg   over the walking
//                         phases (a rig: its score_phases, or the whole trial); reference "truth"
//                         (angles.csv) or "omc" (omc_angles.csv, where the dataset has it)
//   table1.csv            joint,axis,method,reference,mean_deg,sd_deg,subjects,status  per-subject
//                         means over trials, then mean/SD over subjects
//   omc_error.csv         subject,trial,joint,axis,rmse_deg   the OMC against the truth (only
//                         for a dataset with omc_angles.csv)
//   table1.md             the paper's Table 1 form (mean +- SD over subjects), against the truth
//                         and (with an OMC) against the OMC beside the paper's figures, and the
//                         OMC's own error
//   anova.csv             joint,axis,reference,f,df_between,df_within,p,status,posthoc   one-way
//                         ANOVA across methods, against the truth and (with an OMC) the OMC
//   posthoc.csv           joint,axis,reference,method_a,method_b,mean_diff_deg,t,p_raw,
//                         p_bonferroni
//   dispersion.csv        method,dispersion_deg,corrections,status   Eq. 10-11 as restated,
//                         pooled over joints
//   dispersion_pair.csv   pair,method,dispersion_deg,corrections,status   the same per joint pair
//   correction_error.csv  subject,trial,pair,method,mean_deg,rmse_deg   angle to the ideal
//                         correction (simulation)
//   orientation_error.csv subject,trial,imu,total_rmse_deg,heading_rmse_deg,inclination_rmse_deg
//                         each IMU's orientation estimate against the simulated q_WS (BROAD's
//                         metric; 6D: inclination only)
// Dispersion also lists the ideal correction itself (method "ideal"): how much the true q_E1E2
// varies between a subject's trials, the floor below which a method's dispersion says nothing about
// its accuracy. No cell is NaN: where a figure is undefined (an ANOVA without within-group freedom,
// a dispersion of fewer than two corrections) the number cells are empty and the row's `status`
// says why (docs/evaluation.md).

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "dataset/table_store.h"
#include "eval/estimates.h"
#include "eval/estimates_files.h"
#include "eval/filter_eval.h"
#include "eval/stats.h"
#include "rfu/quat.h"

namespace dataset {
struct Manifest;
}  // namespace dataset

namespace eval {

// The angles a method is scored against: the simulation's exact angles (angles.csv) or, where
// the dataset has one, the virtual optical reference (omc_angles.csv; docs/omc.md), which is what
// the paper scored against (Vicon + Visual3D).
inline constexpr const char* kReferenceTruth = "truth";
inline constexpr const char* kReferenceOmc = "omc";

struct RmseRow {
  std::string subject, trial, joint, axis, method;
  double rmse_deg = 0.0;
  std::string reference = kReferenceTruth;  // kReferenceTruth or kReferenceOmc
};

struct CorrectionErrorRow {
  std::string subject, trial, pair, method;
  double mean_deg = 0.0, rmse_deg = 0.0;
};

struct Table1Cell {
  std::string joint, axis, method;
  double mean_deg = 0.0, sd_deg = 0.0;
  int subjects = 0;
  // The sample SD over subjects exists from two subjects on (table1.csv: empty cell, status
  // "one_subject"; table1.md: n/a).
  bool sd_defined() const { return subjects >= 2; }
};

struct AnovaRow {
  std::string joint, axis;
  std::string reference = kReferenceTruth;  // what the RMSEs were against: kReferenceOmc
  std::vector<std::string> methods;         // the groups, in order
  AnovaResult anova;
  std::vector<PairwiseResult> posthoc;
};

enum class DispersionStatus {
  kOk,
  kFewerThanTwoCorrections,  // chi's denominator S*T - 1 is zero (or there is nothing to disperse)
};
// "ok", "fewer_than_two_corrections".
const char* ToString(DispersionStatus status);

struct Dispersion {
  double deg = 0.0;     // chi; meaningful only when defined()
  int corrections = 0;  // S*T terms
  DispersionStatus status = DispersionStatus::kFewerThanTwoCorrections;
  bool defined() const { return status == DispersionStatus::kOk; }
};

struct DispersionRow {
  std::string pair;  // "all" for the pooled figure
  std::string method;
  Dispersion dispersion;
};

// An IMU's orientation estimate (the estimates' orientation_<imu>.csv) against the simulated q_WS,
// BROAD's metric (eval/filter_eval.h) over the scored samples.
struct OrientationRow {
  std::string subject, trial, imu;
  OrientationError error;
};

struct SkippedMethod {
  std::string joint, method, status;  // status: kNotHingeStatus or kNoCalibrationMovementsStatus
};

struct ScoreResult {
  std::vector<std::string> methods;                  // as in the estimates, in order
  std::vector<std::string> joints;                   // pairs with joint angles, in dataset order
  std::vector<std::vector<std::string>> joint_axes;  // per joint: its three axis names (its pair's)
  std::string scored = "the walking phases";         // the samples scored, in words
  std::vector<SkippedMethod> skipped;                // methods the estimates did not run on a joint
  // Metrics the estimates do not allow (no orientation files, no q_E1E2 columns: another program's
  // estimates), in words, in first-seen order; also under Table 2 in table1.md.
  std::vector<std::string> left_out;
  std::vector<OrientationRow> orientation;  // per trial and IMU that has an orientation file
  bool heading_scored = true;  // false for a 6D filter's estimates: total and heading mean nothing
  std::vector<RmseRow> rmse;   // against the truth, then (per trial) against the OMC
  std::vector<CorrectionErrorRow> correction_error;
  std::vector<Table1Cell> table1;  // against the truth
  // The optical reference, where every trial of the dataset has omc_angles.csv (else all empty):
  // Table 1 against it; its own RMSE against the truth per trial (method "omc", reference
  // "truth") and over subjects (Table 1's form).
  bool has_omc = false;
  std::vector<Table1Cell> table1_omc;
  std::vector<RmseRow> omc_error;
  std::vector<Table1Cell> omc_error_table;
  std::vector<AnovaRow> anova;      // against the truth
  std::vector<AnovaRow> anova_omc;  // against the OMC, where has_omc (the paper's reference)
  std::vector<DispersionRow> dispersion;
  int subjects = 0, trials = 0;
  // The trials' calibrations were recorded per block (the dataset's trials[].calibration): static
  // and linear came from the block's recordings, so static's correction is one per block.
  bool per_block = false;
};

struct ScoreOptions {
  int jobs = 0;  // trials in parallel; the result is the same for any value
  std::function<void(int, int)> progress;  // (trials done, total), may be empty
};

// Markley et al. 2007: the unit quaternion maximising sum q_i^T M q_i (the eigenvector of the
// largest eigenvalue of sum q_i q_i^T); insensitive to the sign of each q_i. Returns identity for
// an empty input.
rfu::Quat MarkleyMean(const std::vector<rfu::Quat>& q);

// Dispersion (Yi et al. 2021 Eq. 10-11 as restated in docs/evaluation.md): corrections[s][t] is
// subject s's trial t; q_S = Markley mean over the subject's trials, Delta_ST = 2 acos(|w(q_S*
// q_ST)|), chi = sqrt(sum Delta^2 / (n - 1)) with n the number of corrections, in degrees; status
// kFewerThanTwoCorrections for n < 2.
Dispersion DispersionOf(const std::vector<std::vector<rfu::Quat>>& corrections);

// Computes everything from a dataset and an estimates directory (or its estimates.h5; read through
// eval/estimates_files.h). Throws dataset::FormatError for a
// dataset without walking joint angles, estimates of another dataset, or missing/ill-formed files.
ScoreResult ScoreEstimates(const std::filesystem::path& dataset_dir,
                           const std::filesystem::path& estimates_dir,
                           const ScoreOptions& options = {});

// Scores estimates in memory (estimate/estimate.h, EstimateDataset) against their dataset, without
// files: the same result as scoring the files WriteEstimates writes of them (quaternions taken as
// those files give them back: canonical hemisphere, normalised). Throws dataset::FormatError where
// a trial of the dataset is missing, a series has other sample times, or a scored method has no
// joint angles.
ScoreResult ScoreEstimates(const dataset::Manifest& dataset, const DatasetEstimates& estimates,
                           const ScoreOptions& options = {});

// Scores estimates made on demand: `estimate(trial)` gives each trial's estimates when its score
// needs them (options.jobs trials at once, so `estimate` must be safe to call from several
// threads), and they are dropped once scored: memory holds one trial's estimates per job, and no
// estimates are written. `header` is the dataset-level part (estimate/estimate.h, EstimatesHeader).
// The same result as scoring EstimateDataset's estimates in memory.
ScoreResult ScoreEstimates(const dataset::Manifest& dataset, const DatasetEstimates& header,
                           const std::function<TrialEstimates(const dataset::TrialInfo&)>& estimate,
                           const ScoreOptions& options = {});

// Writes the files listed above into `out_dir` (which must exist).
void WriteScore(const ScoreResult& result, const std::filesystem::path& out_dir);

// `rfulab score`: ScoreEstimates + WriteScore into a staged `out_dir` (refused if it exists, unless
// overwrite).
ScoreResult RunScore(const std::filesystem::path& dataset_dir,
                     const std::filesystem::path& estimates_dir,
                     const std::filesystem::path& out_dir, bool overwrite,
                     const ScoreOptions& options = {});

// Cubic Hermite interpolation of the series (t_src, y_src) at the times t: Catmull-Rom slopes
// (centred differences, one-sided at the ends), exact for quadratics on a uniform grid and at the
// source samples themselves. t_src strictly increasing with at least two samples (else every
// value NaN); a time outside [t_src.front(), t_src.back()] by more than 1e-9 s gives NaN.
std::vector<double> InterpolateCubic(const std::vector<double>& t_src,
                                     const std::vector<double>& y_src,
                                     const std::vector<double>& t);

// Markdown tables. With `paper`, each cell is followed by the paper's figure where the paper has
// the method. `reference`: Table 1 against the truth (r.table1) or the OMC (r.table1_omc).
std::string Table1Markdown(const ScoreResult& r, bool paper,
                           const std::string& reference = kReferenceTruth);
// The OMC's own RMSE against the truth, mean ± SD over subjects per joint and axis (empty string
// without an OMC).
std::string OmcErrorMarkdown(const ScoreResult& r);
std::string Table2Markdown(const ScoreResult& r, bool paper);
// The ANOVA against the truth (r.anova) or the OMC (r.anova_omc).
std::string AnovaMarkdown(const ScoreResult& r, const std::string& reference = kReferenceTruth);

}  // namespace eval
