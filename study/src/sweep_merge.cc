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

void Merge(const SweepSpec& spec, const fs::path& out, bool figures) {
  const std::vector<std::string> header = ResultHeader(spec);
  TidyCsv all(header);
  for (const auto& job : spec.jobs) {
    const TidyCsv t = eval::ReadTidyCsv(out / "jobs" / (job.id + ".csv"));
    if (t.columns() != header) {
      throw dataset::FormatError(fmt::format("{}: line 1: columns '{}', expected '{}'",
                                             (out / "jobs" / (job.id + ".csv")).string(),
                                             Join(t.columns(), ","), Join(header, ",")));
    }
    for (const auto& r : t.cells()) all.Row(r);
  }
  all.Write(out / "results.csv");
  // summary.csv: mean, SD and count over replicates, subjects and trials, per grid point, joint,
  // axis, method and metric (in first-appearance order).
  const std::size_t na = spec.axes.size();
  std::vector<std::vector<std::string>> keys;
  std::map<std::vector<std::string>, std::vector<double>> groups;
  for (const auto& r : all.cells()) {
    std::vector<std::string> k(r.begin() + 1, r.begin() + 1 + static_cast<std::ptrdiff_t>(na));
    for (const std::size_t c : {na + 5, na + 6, na + 7, na + 8})
      k.push_back(r[c]);  // joint, axis, method, metric
    auto it = groups.find(k);
    if (it == groups.end()) {
      keys.push_back(k);
      it = groups.emplace(k, std::vector<double>{}).first;
    }
    it->second.push_back(std::stod(r[na + 9]));
  }
  std::vector<std::string> sh;
  for (const auto& a : spec.axes) sh.push_back(a.name);
  for (const char* c : {"joint", "axis", "method", "metric", "mean", "sd", "n"}) sh.push_back(c);
  TidyCsv summary(sh);
  for (const auto& k : keys) {
    const auto& v = groups.at(k);
    std::vector<std::string> row = k;
    row.insert(row.end(), {Num(eval::Mean(v)), Num(eval::SampleSd(v)), std::to_string(v.size())});
    summary.Row(std::move(row));
  }
  summary.Write(out / "summary.csv");
  WriteReport(spec, out, all, keys, figures);
}

}  // namespace study::sweep_internal
