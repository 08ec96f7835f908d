#pragma once
// The walking study's report (docs/cli.md, "study"): example curves from one trial, the summary of
// every trial's estimation (alignment and joint-axis errors), report.md with Table 1 and Table 2
// beside the paper's, the ANOVA, and matplotlib figures drawn from the tidy CSVs
// (eval/plots/walking_study.py).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "eval/estimates.h"
#include "eval/score.h"

namespace eval {

// Writes into `out_dir`:
//   curves.csv            t_s,joint,method,flexion_deg,adduction_deg,rotation_deg    an 8-s stretch
//   of walking of
//                         trial `trial_id`, every method and "truth"
//   deviation_curves.csv  t_s,joint,method,correction_error_deg                      the whole
//   trial at <= 10 Hz:
//                         each method's angle to the ideal correction, and "ideal" = the ideal
//                         correction's angle (how far apart the two filters' frames really are)
void WriteExampleCurves(const std::filesystem::path& dataset_dir,
                        const std::filesystem::path& estimates_dir, const std::string& trial_id,
                        const std::filesystem::path& out_dir);

// The same from one trial's estimates in memory (`rfulab study`, which writes no estimates files);
// `methods` are the methods to draw. The same files as from the estimates WriteEstimates writes.
void WriteExampleCurves(const dataset::Manifest& dataset, const TrialEstimates& trial,
                        const std::vector<std::string>& methods,
                        const std::filesystem::path& out_dir);

// alignment.csv: subject,trial,segment,method,error_deg from every trial's summary.json
// (simulation: the alignment's angle to the true mounting).
void WriteAlignmentSummary(const std::filesystem::path& dataset_dir,
                           const std::filesystem::path& estimates_dir,
                           const std::filesystem::path& out_dir);
// The same from the alignments in memory, by trial id (every trial of `dataset`).
void WriteAlignmentSummary(const dataset::Manifest& dataset,
                           const std::map<std::string, std::vector<AlignmentEstimate>>& alignments,
                           const std::filesystem::path& out_dir);

struct WalkingReportInfo {
  std::string scenario_name, filter;
  std::string filter_description;  // the filter with its parameters (rfu::DescribeFilter)
  unsigned long long seed = 0;
  std::string example_trial;
  std::string reproduce;  // the command lines that regenerate the data (shown in the report)
  bool figures = true;
  // The user's motion file that drove the walking phase (its name; walking.motion_file), empty for
  // the parametric gait: the report then names it, and shows no paper figures (the paper's are for
  // its level-walking protocol).
  std::string motion_file;
  // The identity test (issue #30), where run: the same methods on exact orientations (filter
  // `truth`: every IMU's frame is the world's, so the right correction is the identity and any
  // correction is the method's own error), scored as `r` is, on the trials named in
  // identity_trials. The report shows its correction errors beside the realistic ones.
  const ScoreResult* identity = nullptr;
  std::string identity_trials;  // in words, e.g. "the first trial of each of the 10 subjects"
};

// identity_test.csv of an identity test's score: method, joint, trials, the mean over them of each
// trial's RMS correction angle [deg].
void WriteIdentityTest(const ScoreResult& identity, const std::filesystem::path& file);

// paper_table1.csv (the paper's Table 1 and 2 as tidy rows, for the figures), the figures, and
// report.md. Returns a note on the figures (empty when they were drawn).
std::string WriteWalkingReport(const ScoreResult& r, const WalkingReportInfo& info,
                               const std::filesystem::path& out_dir);

// The orientation filter's own error against the simulated orientations (BROAD's metric, no heading
// alignment: orientation_error.csv), per IMU: mean and SD over the trials of the total,
// inclination and heading RMSE; a 6D filter's (heading_scored false) inclination alone, as
// orientation_error.csv. Empty where the estimates hold no orientations.
std::string OrientationErrorMarkdown(const ScoreResult& r, bool heading_scored = true);

// The text `rfulab study` and ./scripts/demo print: Table 1 and Table 2, beside the paper's where
// `paper` (the paper's protocol: not for a user's motion file).
std::string WalkingSummaryText(const ScoreResult& r, bool paper = true);

}  // namespace eval
