#include "study/study.h"

#include <fmt/format.h>

#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

#include "dataset/dataset.h"
#include "estimate/estimate.h"
#include "eval/gimbal_study.h"
#include "eval/score.h"
#include "eval/walking_report.h"
#include "rfu/filter_registry.h"
#include "simgen/generate.h"
#include "simgen/kinds/gimbal.h"

namespace study {
namespace fs = std::filesystem;

namespace {

simgen::GenerateOptions GenerateOptionsFor(const StudyOptions& o) {
  simgen::GenerateOptions g;
  g.jobs = o.jobs;
  g.storage = o.storage;
  if (o.progress) g.progress = [p = o.progress](int d, int t) { p("generate", d, t); };
  return g;
}

// The walking and rig studies store data only to keep it: without keep_data a storage other than
// the default would be silently ignored (it used to choose the scratch's format, and --float32
// changed the results).
void RequireKeptForStorage(const StudyOptions& o) {
  const dataset::StorageOptions plain;
  if (o.keep_data || (o.storage.format == plain.format && o.storage.float32 == plain.float32 &&
                      o.storage.compression_level == plain.compression_level)) {
    return;
  }
  throw std::invalid_argument(fmt::format(
      "--format {}{}{}: a walking or rig study stores its data only with --keep-data (without "
      "it the dataset is scratch HDF5 and no estimates are written)",
      dataset::ToString(o.storage.format), o.storage.float32 ? " --float32" : "",
      o.storage.compression_level ? fmt::format(" --compression {}", o.storage.compression_level)
                                  : ""));
}

eval::FilterConfig FilterFor(const simgen::Scenario& sc, const StudyOptions& o) {
  eval::FilterConfig f;
  f.name = o.filter.empty() ? sc.analysis.filter : o.filter;
  f.params = sc.analysis.filter_params;
  return f;
}

// " --filter-param a.b=c ..." for the parameters the scenario sets away from their defaults, so
// that `rfulab estimate` reproduces the study's orientations.
std::string FilterParamFlags(const eval::FilterConfig& f) {
  std::string flags;
  for (const auto& p : rfu::NonDefaultFilterParams(f.name, f.params))
    flags += " --filter-param " + p;
  return flags;
}

std::string Gimbal(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  simgen::GenerateGimbalDataset(sc, staged.path() / "dataset", GenerateOptionsFor(o));
  eval::GimbalStudyOptions so;
  so.filter = FilterFor(sc, o);
  so.subset_s = sc.analysis.subset_s;
  so.make_figures = o.figures;
  const eval::DeviationStudy result =
      eval::RunGimbalStudy(staged.path() / "dataset", staged.path(), so);
  staged.Commit();
  return eval::GimbalSummaryText(result, so.filter.name);
}

// generate -> estimate -> score into <dir>/dataset (and <dir>/estimates where kept) and the score
// files in <dir>. Kept (keep_data): the dataset and the estimates are written in the storage asked
// for and scored from the files. Not kept: the dataset is scratch in HDF5 (float64: the same
// numbers as CSV, written and read faster), and each trial is estimated when its score needs it
// and dropped once scored, so no estimates are written (the paper study's were 2 GB); `seen` gets
// each trial's estimates first (from several threads at once). Either way the same results.
eval::ScoreResult GenerateEstimateScore(
    const simgen::Scenario& sc, const StudyOptions& o, eval::Alignment alignment,
    const fs::path& dir, eval::EstimateOptions* eo,
    const std::function<void(const dataset::Manifest&, const eval::TrialEstimates&)>& seen = {}) {
  const fs::path data = dir / "dataset", est = dir / "estimates";
  simgen::GenerateOptions g = GenerateOptionsFor(o);
  if (!o.keep_data) g.storage = dataset::StorageOptions{dataset::StorageFormat::kHdf5};
  simgen::GenerateDataset(sc, data, g);
  eo->filter = FilterFor(sc, o);
  eo->alignment = alignment;
  eo->jobs = o.jobs;
  eo->storage = o.storage;
  eval::ScoreOptions so;
  so.jobs = o.jobs;
  eval::ScoreResult r;
  if (o.keep_data) {
    if (o.progress) eo->progress = [p = o.progress](int d, int t) { p("estimate", d, t); };
    eval::RunEstimate(data, est, *eo);
    if (o.progress) so.progress = [p = o.progress](int d, int t) { p("score", d, t); };
    r = eval::ScoreEstimates(data, est, so);
  } else {
    if (o.progress) so.progress = [p = o.progress](int d, int t) { p("estimate, score", d, t); };
    const dataset::Manifest m = dataset::ReadManifest(data);
    const eval::DatasetEstimates header = eval::EstimatesHeader(m, *eo);
    r = eval::ScoreEstimates(
        m, header,
        [&](const dataset::TrialInfo& info) {
          eval::TrialEstimates t = eval::EstimateTrial(m, info, *eo, header);
          if (seen) seen(m, t);
          return t;
        },
        so);
  }
  eval::WriteScore(r, dir);
  return r;
}

std::string Walking(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  const fs::path data = staged.path() / "dataset", est = staged.path() / "estimates";
  eval::EstimateOptions eo;
  // Not kept: what the report needs of the estimates, taken as they pass: the example trial's (the
  // first) and every trial's alignments.
  std::mutex seen_mutex;
  std::optional<eval::TrialEstimates> example_estimates;
  std::map<std::string, std::vector<eval::AlignmentEstimate>> alignments;
  const auto seen = [&](const dataset::Manifest& m, const eval::TrialEstimates& t) {
    const std::lock_guard<std::mutex> lock(seen_mutex);
    alignments[t.trial] = t.alignments;
    if (t.trial == m.trials.front().id) example_estimates = t;
  };
  const eval::ScoreResult r =
      GenerateEstimateScore(sc, o, eval::Alignment::kAuto, staged.path(), &eo, seen);
  const dataset::Manifest m = dataset::ReadManifest(data);
  const std::string example = m.trials.front().id;
  if (o.keep_data) {
    eval::WriteExampleCurves(data, est, example, staged.path());
    eval::WriteAlignmentSummary(data, est, staged.path());
  } else {
    if (!example_estimates) throw std::logic_error("study: the example trial was not estimated");
    eval::WriteExampleCurves(m, *example_estimates, r.methods, staged.path());
    eval::WriteAlignmentSummary(m, alignments, staged.path());
  }
  // The identity test (issue #30) on the first trial of each subject: the methods on exact
  // orientations, scored as above.
  dataset::Manifest firsts = m;
  firsts.trials.clear();
  std::set<std::string> subjects;
  for (const dataset::TrialInfo& t : m.trials) {
    if (subjects.insert(t.subject.value_or(t.id)).second) firsts.trials.push_back(t);
  }
  eval::EstimateOptions exact = eo;
  exact.filter = eval::FilterConfig{"truth", {}};
  exact.progress = nullptr;
  eval::DatasetEstimates exact_header = eval::EstimatesHeader(firsts, exact);
  // What the study did not run (an axis some later trial does not determine) is not run here
  // either: the identity test covers the methods as the study scored them.
  for (eval::EstimatesPair& e : exact_header.pairs) {
    for (const eval::SkippedMethod& k : r.skipped) {
      if (k.joint == e.pair.joint && !e.SkipStatus(k.method))
        e.skipped.push_back({k.method, k.status});
    }
  }
  eval::ScoreOptions exact_score;
  exact_score.jobs = o.jobs;
  if (o.progress)
    exact_score.progress = [p = o.progress](int d, int t) { p("identity test", d, t); };
  const eval::ScoreResult identity = eval::ScoreEstimates(
      firsts, exact_header,
      [&](const dataset::TrialInfo& t) {
        return eval::EstimateTrial(firsts, t, exact, exact_header);
      },
      exact_score);
  eval::WriteIdentityTest(identity, staged.path() / "identity_test.csv");
  eval::WalkingReportInfo info;
  info.identity = &identity;
  info.identity_trials =
      fmt::format("the first trial of each of the {} subjects", firsts.trials.size());
  info.scenario_name = sc.name;
  info.filter = eo.filter.name;
  info.filter_description = rfu::DescribeFilter(eo.filter.name, eo.filter.params);
  info.seed = sc.seed;
  info.example_trial = example;
  info.figures = o.figures;
  if (const auto* w = std::get_if<simgen::WalkingSpec>(&sc.spec))
    info.motion_file = w->walking.motion_file.filename().string();
  info.reproduce = fmt::format(
      "rfulab study {} --seed {} --filter {} --out R            # this study\n"
      "rfulab generate {} --seed {} --out D                     # or step by step:\n"
      "rfulab estimate D --filter {}{} --out E\nrfulab score D E --out S\n",
      sc.file.string(), sc.seed, eo.filter.name, sc.file.string(), sc.seed, eo.filter.name,
      FilterParamFlags(eo.filter));
  eval::WriteWalkingReport(r, info, staged.path());
  if (!o.keep_data) {
    fs::remove_all(data);
    fs::remove_all(est);
  }
  staged.Commit();
  return eval::WalkingSummaryText(r, info.motion_file.empty());
}

// A rig: generate, estimate with the true mountings (a rig has no calibration protocol), score over
// its score_phases, report Table 1 over its pairs, Table 2 and the ANOVA.
std::string Rig(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  const fs::path data = staged.path() / "dataset", est = staged.path() / "estimates";
  eval::EstimateOptions eo;
  const eval::ScoreResult r =
      GenerateEstimateScore(sc, o, eval::Alignment::kTruth, staged.path(), &eo);
  const std::string omc =
      r.has_omc
          ? fmt::format(
                "\n## Against the optical reference (omc_angles.csv) [deg]\n\n{}\n## "
                "The optical reference's own RMSE against the truth [deg]\n\n{}",
                eval::Table1Markdown(r, false, eval::kReferenceOmc), eval::OmcErrorMarkdown(r))
          : std::string();
  const std::string tables = fmt::format(
      "## Joint angle RMSE over {} [deg]\n\n{}{}\n## Dispersion of the correction "
      "quaternions [deg]\n\n{}\n## ANOVA\n\n{}",
      r.scored, eval::Table1Markdown(r, false), omc, eval::Table2Markdown(r, false),
      eval::AnovaMarkdown(r));
  const std::string report = fmt::format(
      "# Study: {} (rig)\n\nFilter `{}`, alignment `truth` (the model's true mountings), seed {}, "
      "{} trials.\n\n{}\n"
      "## Reproduce\n\n```\nrfulab study {} --seed {} --filter {} --out R\nrfulab generate {} "
      "--seed {} --out D\n"
      "rfulab estimate D --filter {}{} --alignment truth --out E\nrfulab score D E --out S\n```\n",
      sc.name, rfu::DescribeFilter(eo.filter.name, eo.filter.params), sc.seed, r.trials, tables,
      sc.file.string(), sc.seed, eo.filter.name, sc.file.string(), sc.seed, eo.filter.name,
      FilterParamFlags(eo.filter));
  dataset::WriteTextFile(staged.path() / "report.md", report);
  if (!o.keep_data) {
    fs::remove_all(data);
    fs::remove_all(est);
  }
  staged.Commit();
  return tables;
}

}  // namespace

std::string RunStudy(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  // Before anything is staged: a refused run touches no output.
  if (!sc.Is<simgen::GimbalSpec>()) RequireKeptForStorage(o);
  struct Run {
    const simgen::Scenario& sc;
    const fs::path& out;
    const StudyOptions& o;
    std::string operator()(const simgen::GimbalSpec&) const { return Gimbal(sc, out, o); }
    std::string operator()(const simgen::WalkingSpec&) const { return Walking(sc, out, o); }
    std::string operator()(const simgen::RigSpec&) const { return Rig(sc, out, o); }
  };
  return std::visit(Run{sc, out, o}, sc.spec);
}

}  // namespace study
