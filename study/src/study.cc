#include "study/study.h"

#include <fmt/format.h>

#include "dataset/dataset.h"
#include "eval/estimate.h"
#include "eval/gimbal_study.h"
#include "eval/score.h"
#include "eval/walking_report.h"
#include "simgen/generate.h"
#include "simgen/gimbal.h"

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

eval::FilterConfig FilterFor(const simgen::Scenario& sc, const StudyOptions& o) {
  eval::FilterConfig f;
  f.name = o.filter.empty() ? sc.analysis.filter : o.filter;
  f.complementary = sc.analysis.complementary;
  return f;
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

// generate -> estimate -> score into <dir>/dataset, <dir>/estimates and the score files in <dir>.
eval::ScoreResult GenerateEstimateScore(const simgen::Scenario& sc, const StudyOptions& o,
                                        eval::Alignment alignment, const fs::path& dir,
                                        eval::EstimateOptions* eo) {
  const fs::path data = dir / "dataset", est = dir / "estimates";
  simgen::GenerateDataset(sc, data, GenerateOptionsFor(o));
  eo->filter = FilterFor(sc, o);
  eo->alignment = alignment;
  eo->jobs = o.jobs;
  eo->storage = o.storage;
  if (o.progress) eo->progress = [p = o.progress](int d, int t) { p("estimate", d, t); };
  eval::RunEstimate(data, est, *eo);
  eval::ScoreOptions so;
  so.jobs = o.jobs;
  if (o.progress) so.progress = [p = o.progress](int d, int t) { p("score", d, t); };
  const eval::ScoreResult r = eval::ScoreEstimates(data, est, so);
  eval::WriteScore(r, dir);
  return r;
}

std::string Walking(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  const fs::path data = staged.path() / "dataset", est = staged.path() / "estimates";
  eval::EstimateOptions eo;
  const eval::ScoreResult r =
      GenerateEstimateScore(sc, o, eval::Alignment::kAuto, staged.path(), &eo);
  const std::string example = dataset::ReadManifest(data).trials.front().id;
  eval::WriteExampleCurves(data, est, example, staged.path());
  eval::WriteAlignmentSummary(data, est, staged.path());
  eval::WalkingReportInfo info;
  info.scenario_name = sc.name;
  info.filter = eo.filter.name;
  info.seed = sc.seed;
  info.example_trial = example;
  info.figures = o.figures;
  info.reproduce = fmt::format(
      "rfulab study {} --seed {} --filter {} --out R            # this study\n"
      "rfulab generate {} --seed {} --out D                     # or step by step:\n"
      "rfulab estimate D --filter {} --out E\nrfulab score D E --out S\n",
      sc.file.string(), sc.seed, eo.filter.name, sc.file.string(), sc.seed, eo.filter.name);
  eval::WriteWalkingReport(r, info, staged.path());
  if (!o.keep_data) {
    fs::remove_all(data);
    fs::remove_all(est);
  }
  staged.Commit();
  return eval::WalkingSummaryText(r);
}

// A rig: generate, estimate with the true mountings (a rig has no calibration protocol), score over
// its score_phases, report Table 1 over its pairs, Table 2 and the ANOVA.
std::string Rig(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  const fs::path data = staged.path() / "dataset", est = staged.path() / "estimates";
  eval::EstimateOptions eo;
  const eval::ScoreResult r =
      GenerateEstimateScore(sc, o, eval::Alignment::kTruth, staged.path(), &eo);
  const std::string tables = fmt::format(
      "## Joint angle RMSE over {} [deg]\n\n{}\n## Dispersion of the correction "
      "quaternions [deg]\n\n{}\n## ANOVA\n\n{}",
      r.scored, eval::Table1Markdown(r, false), eval::Table2Markdown(r, false),
      eval::AnovaMarkdown(r));
  const std::string report = fmt::format(
      "# Study: {} (rig)\n\nFilter `{}`, alignment `truth` (the model's true mountings), seed {}, "
      "{} trials.\n\n{}\n"
      "## Reproduce\n\n```\nrfulab study {} --seed {} --filter {} --out R\nrfulab generate {} "
      "--seed {} --out D\n"
      "rfulab estimate D --filter {} --alignment truth --out E\nrfulab score D E --out S\n```\n",
      sc.name, eo.filter.name, sc.seed, r.trials, tables, sc.file.string(), sc.seed, eo.filter.name,
      sc.file.string(), sc.seed, eo.filter.name);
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
