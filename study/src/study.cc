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
  const eval::DeviationStudy result = eval::RunGimbalStudy(staged.path() / "dataset", staged.path(), so);
  staged.Commit();
  return eval::GimbalSummaryText(result, so.filter.name);
}

std::string Walking(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  dataset::StagedDir staged(out, o.overwrite);
  const fs::path data = staged.path() / "dataset", est = staged.path() / "estimates";
  simgen::GenerateDataset(sc, data, GenerateOptionsFor(o));
  eval::EstimateOptions eo;
  eo.filter = FilterFor(sc, o);
  eo.jobs = o.jobs;
  if (o.progress) eo.progress = [p = o.progress](int d, int t) { p("estimate", d, t); };
  eval::RunEstimate(data, est, eo);
  eval::ScoreOptions so;
  so.jobs = o.jobs;
  if (o.progress) so.progress = [p = o.progress](int d, int t) { p("score", d, t); };
  const eval::ScoreResult r = eval::ScoreEstimates(data, est, so);
  eval::WriteScore(r, staged.path());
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

}  // namespace

std::string RunStudy(const simgen::Scenario& sc, const fs::path& out, const StudyOptions& o) {
  if (sc.kind == "gimbal") return Gimbal(sc, out, o);
  if (sc.kind == "walking") return Walking(sc, out, o);
  throw simgen::ScenarioError(fmt::format("{}: field 'kind': value '{}': study runs gimbal and walking scenarios",
                                          sc.file.string(), sc.kind));
}

}  // namespace study
