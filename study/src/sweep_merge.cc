#include <fmt/format.h>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "dataset/error.h"
#include "eval/stats.h"
#include "eval/tidy_csv.h"
#include "sweep_internal.h"

namespace study::sweep_internal {
namespace fs = std::filesystem;
using eval::Num;
using eval::TidyCsv;

namespace {

// One row of summary.csv before its statistics: a grid point (the axes' labels), joint, axis,
// method and metric, and the values of its rows.
struct SummaryGroup {
  std::vector<std::string> axis_labels;
  std::string joint, axis, method, metric;
  std::vector<double> values;
};

}  // namespace

void Merge(const SweepSpec& spec, const fs::path& out, bool figures) {
  // Everything is read and checked before anything is written: a refused merge leaves no
  // results.csv, summary.csv or report.md.
  const std::vector<std::string> header = ResultHeader(spec);
  TidyCsv all(header);  // results.csv: the job files' rows as they are (their records vouch)
  std::vector<ResultRow> rows;
  for (const auto& job : spec.jobs) {
    const fs::path file = JobFile(out, job.id);
    const JobCheck check = CheckJobFile(out, job.id);
    if (check.status == JobCheck::Status::kMissing)
      throw dataset::FormatError(fmt::format("{}: missing (the job has no result)", file.string()));
    if (check.status == JobCheck::Status::kBad) throw dataset::FormatError(check.problem);
    const TidyCsv t = eval::ReadTidyCsv(file);
    if (t.columns() != header) {
      throw dataset::FormatError(fmt::format("{}: line 1: columns '{}', expected '{}'",
                                             file.string(), Join(t.columns(), ","),
                                             Join(header, ",")));
    }
    for (ResultRow& r : ReadResultRows(t, spec, file)) rows.push_back(std::move(r));
    for (const auto& r : t.cells()) all.Row(r);
  }
  // summary.csv: mean, SD and count over replicates, subjects and trials, per grid point, joint,
  // axis, method and metric (in first-appearance order).
  std::vector<SummaryGroup> groups;
  std::map<std::vector<std::string>, std::size_t> group_of;
  for (const ResultRow& r : rows) {
    std::vector<std::string> key = r.axis_labels;
    key.insert(key.end(), {r.joint, r.axis, r.method, r.metric});
    const auto [it, added] = group_of.emplace(std::move(key), groups.size());
    if (added) groups.push_back({r.axis_labels, r.joint, r.axis, r.method, r.metric, {}});
    groups[it->second].values.push_back(r.value);
  }
  std::vector<std::string> sh;
  for (const auto& a : spec.axes) sh.push_back(a.name);
  for (const char* c : {"joint", "axis", "method", "metric", "mean", "sd", "n"}) sh.push_back(c);
  TidyCsv summary(sh);
  for (const SummaryGroup& g : groups) {
    std::vector<std::string> row = g.axis_labels;
    row.insert(row.end(), {g.joint, g.axis, g.method, g.metric, Num(eval::Mean(g.values)),
                           Num(eval::SampleSd(g.values)), std::to_string(g.values.size())});
    summary.Row(std::move(row));
  }
  all.Write(out / "results.csv");
  summary.Write(out / "summary.csv");
  WriteReport(spec, out, rows, figures);
}

}  // namespace study::sweep_internal
