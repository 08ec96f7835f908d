#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "eval/plotting.h"
#include "eval/stats.h"
#include "rfulab/version.h"
#include "sweep_internal.h"

namespace study::sweep_internal {
namespace fs = std::filesystem;

void WriteReport(const SweepSpec& spec, const fs::path& out, const std::vector<ResultRow>& rows,
                 bool figures) {
  const std::size_t na = spec.axes.size();
  // report.md: per axis, the mean over everything else of the joint-angle RMSE (all joints and
  // axes) and of the correction error, per method (in first-appearance order).
  std::vector<std::string> methods;
  for (const ResultRow& r : rows) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
  }
  std::string md = fmt::format(
      "# Sweep `{}`\n\nBase scenario `{}`, {} jobs ({} replicate(s) per grid point, seed mode "
      "`{}`), filter `{}`; rfulab {}. Fingerprint `{}`.\n\n",
      spec.name, spec.base.filename().string(), spec.jobs.size(), spec.seeds, spec.seed_mode,
      spec.filter.empty() ? "(the scenario's)" : spec.filter, rfulab::kVersion, spec.fingerprint);
  md +=
      "Each cell: the mean over replicates, subjects, trials (and the other axes' values) — joint "
      "angle RMSE over "
      "all joints and axes [deg] / RMS angle between the correction and the ideal correction "
      "[deg].\n";
  for (std::size_t a = 0; a < na; ++a) {
    md += fmt::format("\n## {} (`{}`)\n\n| {} |", spec.axes[a].name, spec.axes[a].key,
                      spec.axes[a].name);
    for (const auto& m : methods) md += " " + m + " |";
    md += "\n|---|";
    for (std::size_t i = 0; i < methods.size(); ++i) md += "---|";
    md += "\n";
    for (const auto& label : spec.axes[a].labels) {
      md += "| " + label + " |";
      for (const auto& m : methods) {
        std::vector<double> rmse, corr;
        for (const ResultRow& r : rows) {
          if (r.axis_labels[a] != label || r.method != m) continue;
          // (an optical reference's "rmse_omc_deg" rows are in results.csv only)
          if (r.metric == "rmse_deg") rmse.push_back(r.value);
          if (r.metric == "correction_error_deg") corr.push_back(r.value);
        }
        md += fmt::format(" {:.2f} / {:.2f} |", eval::Mean(rmse), eval::Mean(corr));
      }
      md += "\n";
    }
    if (figures) md += fmt::format("\n![{0}](sweep_{0}.png)\n", spec.axes[a].name);
  }
  md +=
      "\nFiles: `results.csv` (every job, tidy: one row per subject, trial, joint, axis, method "
      "and metric), "
      "`summary.csv` (mean, SD, n per grid point), `sweep.json` (the expanded jobs and their "
      "seeds), "
      "`jobs/<id>.csv` (each job's rows).\n";
  std::string note;
  if (figures) {
    dataset::WriteJsonFile(out / "sweep.json", SpecJson(spec, false));
    note = eval::RunPlotScript("sweep.py", {out.string()}, out / "plot.log");
    if (!note.empty()) md += "\n" + note + "\n";
  }
  dataset::WriteTextFile(out / "report.md", md);
  dataset::WriteJsonFile(out / "sweep.json", SpecJson(spec, true));
}

}  // namespace study::sweep_internal
