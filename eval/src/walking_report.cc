#include "eval/walking_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "dataset/dataset.h"
#include "dataset/table_store.h"
#include "eval/paper_figures.h"
#include "eval/plotting.h"
#include "eval/tidy_csv.h"
#include "rfu/rfu_methods.h"
#include "rfu/units.h"
#include "rfulab/version.h"

namespace eval {
namespace fs = std::filesystem;
using nlohmann::json;
using rfu::Quat;

namespace {

constexpr double kCurveWindowS = 8.0;
constexpr double kDeviationRateHz = 10.0;

const dataset::TrialInfo& FindTrial(const dataset::Manifest& m, const std::string& id) {
  for (const auto& t : m.trials) {
    if (t.id == id) return t;
  }
  throw dataset::FormatError(
      fmt::format("{}: field 'trials': no trial '{}'", (m.dir / "manifest.json").string(), id));
}

std::vector<Quat> ReadQuats(const dataset::TableStore& store, const std::string& table,
                            const std::string& stem) {
  dataset::TableRules rules;
  rules.required = {"t_s", stem + "_qw", stem + "_qx", stem + "_qy", stem + "_qz"};
  return QuatSeries(store.Read(table, rules), stem);
}

std::string Mean1(const std::vector<double>& v) {
  return v.empty() ? "n/a" : fmt::format("{:.1f}", Mean(v));
}

}  // namespace

void WriteExampleCurves(const fs::path& dataset_dir, const fs::path& estimates_dir,
                        const std::string& trial_id, const fs::path& out_dir) {
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  const json em = ReadEstimatesManifest(estimates_dir);
  const dataset::TrialData td = dataset::ReadTrial(m, FindTrial(m, trial_id));
  const auto& t = td.angles.Col("t_s");
  double walk_start = t.front(), walk_end = t.back();
  for (const auto& ph : td.phases) {
    if (ph.label == dataset::kPhaseWalking) walk_start = ph.t_start_s, walk_end = ph.t_end_s;
  }
  // Skip the start of walking (the ramp), stay inside the phase.
  const double t0 = std::max(walk_start, std::min(walk_start + 30.0, walk_end - kCurveWindowS));
  const double t1 = std::min(walk_end, t0 + kCurveWindowS);
  std::vector<std::string> methods;
  for (const auto& mth : em.at("methods")) methods.push_back(mth.get<std::string>());
  TidyCsv curves({"t_s", "joint", "method", "flexion_deg", "adduction_deg", "rotation_deg"});
  TidyCsv dev({"t_s", "joint", "method", "correction_error_deg"});
  const fs::path edir = estimates_dir / trial_id;
  const dataset::TableStore store = EstimatesTables(estimates_dir, em);
  const double period =
      t.size() > 1 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 1.0;
  const std::size_t stride = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(1.0 / (kDeviationRateHz * period))));
  for (const dataset::JointPair& p : m.pairs) {
    const std::string& joint = p.joint;
    const std::string &prox = p.proximal, &dist = p.distal;
    std::array<std::string, 3> cols;
    for (std::size_t a = 0; a < 3; ++a) cols[a] = fmt::format("{}_{}_deg", joint, kAxes[a]);
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] < t0 || t[i] > t1) continue;
      curves.Row({Num(t[i]), joint, "truth", Num(td.angles.Col(cols[0])[i]),
                  Num(td.angles.Col(cols[1])[i]), Num(td.angles.Col(cols[2])[i])});
    }
    const auto q_E1S1 = ReadQuats(store, trial_id + "/orientation_" + prox, "q_ES");
    const auto q_E2S2 = ReadQuats(store, trial_id + "/orientation_" + dist, "q_ES");
    const auto q_WS1 = QuatSeries(td.truth.at(prox), "q_WS");
    const auto q_WS2 = QuatSeries(td.truth.at(dist), "q_WS");
    if (q_E1S1.size() != t.size() || q_E2S2.size() != t.size()) {
      throw dataset::FormatError(fmt::format(
          "{}: orientation files do not match the dataset's {} samples", edir.string(), t.size()));
    }
    std::vector<Quat> ideal(t.size());
    for (std::size_t i = 0; i < t.size(); ++i)
      ideal[i] = rfu::IdealCorrection(q_E1S1[i], q_WS1[i], q_WS2[i], q_E2S2[i]);
    for (std::size_t i = 0; i < t.size(); i += stride) {
      dev.Row({Num(t[i]), joint, "ideal", Num(rfu::RadToDeg(rfu::RotationAngle(ideal[i])))});
    }
    for (const auto& method : methods) {
      dataset::TableRules rules;
      rules.required = {"t_s", cols[0], cols[1], cols[2]};
      const dataset::Table e = store.Read(trial_id + "/" + joint + "_" + method, rules);
      if (e.rows() != t.size()) {
        throw dataset::FormatError(
            fmt::format("{}: {} rows, the dataset has {}", e.path.string(), e.rows(), t.size()));
      }
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t[i] < t0 || t[i] > t1) continue;
        curves.Row({Num(t[i]), joint, method, Num(e.Col(cols[0])[i]), Num(e.Col(cols[1])[i]),
                    Num(e.Col(cols[2])[i])});
      }
      const auto q = QuatSeries(e, "q_E1E2");
      for (std::size_t i = 0; i < t.size(); i += stride) {
        dev.Row({Num(t[i]), joint, method, Num(rfu::RadToDeg(rfu::AngleBetween(q[i], ideal[i])))});
      }
    }
  }
  curves.Write(out_dir / "curves.csv");
  dev.Write(out_dir / "deviation_curves.csv");
  TidyCsv phases({"phase", "t_start_s", "t_end_s"});
  for (const auto& ph : td.phases) phases.Row({ph.label, Num(ph.t_start_s), Num(ph.t_end_s)});
  phases.Write(out_dir / "curves_phases.csv");
}

void WriteAlignmentSummary(const fs::path& dataset_dir, const fs::path& estimates_dir,
                           const fs::path& out_dir) {
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  TidyCsv out({"subject", "trial", "segment", "method", "error_deg"});
  for (const auto& info : m.trials) {
    const std::string& id = info.id;
    const fs::path file = estimates_dir / id / "summary.json";
    std::ifstream in(file);
    if (!in) throw dataset::FormatError(fmt::format("{}: cannot open", file.string()));
    const json s = dataset::ParseJson(in, file);
    const auto bad = [&](const std::string& field, const json& v, const char* expected) {
      throw dataset::FormatError(fmt::format("{}: field '{}': value {}: expected {}", file.string(),
                                             field, dataset::JsonValueText(v), expected));
    };
    if (!s.is_object()) bad("(top level)", s, "an object");
    if (!s.contains("alignments")) continue;
    if (!s.at("alignments").is_object()) bad("alignments", s.at("alignments"), "an object of IMUs");
    for (const auto& [imu, a] : s.at("alignments").items()) {
      const std::string where = "alignments." + imu;
      if (!a.is_object()) bad(where, a, "an object");
      if (!a.contains("error_deg")) continue;
      if (!a.at("error_deg").is_number()) bad(where + ".error_deg", a.at("error_deg"), "a number");
      std::string how = "?";
      if (a.contains("method")) {
        if (!a.at("method").is_string()) bad(where + ".method", a.at("method"), "a string");
        how = a.at("method").get<std::string>();
      }
      std::replace(how.begin(), how.end(), ',', ';');
      out.Row({info.subject.value_or("s"), id, imu, how, Num(a.at("error_deg").get<double>())});
    }
  }
  out.Write(out_dir / "alignment.csv");
}

std::string WalkingSummaryText(const ScoreResult& r) {
  return "Table 1: joint angle RMSE over the walking phases [deg], simulated (paper)\n\n" +
         Table1Markdown(r, true) + "\nTable 2: dispersion of the correction quaternions [deg]\n\n" +
         Table2Markdown(r, true);
}

std::string WriteWalkingReport(const ScoreResult& r, const WalkingReportInfo& info,
                               const fs::path& out) {
  {
    TidyCsv paper({"joint", "axis", "method", "mean_deg", "sd_deg"});
    for (const auto& row : paper::kTable1) {
      for (std::size_t k = 0; k < paper::kMethods.size(); ++k) {
        paper.Row({std::string(row.joint), std::string(row.axis), std::string(paper::kMethods[k]),
                   Num(row.mean_deg[k]), Num(row.sd_deg[k])});
      }
    }
    paper.Write(out / "paper_table1.csv");
  }
  std::string figure_note;
  if (info.figures)
    figure_note = RunPlotScript("walking_study.py", {out.string()}, out / "plot.log");

  std::string md = "# Walking study: reference frame unification on exact ground truth\n\n";
  md += fmt::format(
      "Scenario `{}` (seed {}): {} subjects, {} trials; orientation filter `{}`; rfulab {}.\n\n",
      info.scenario_name, info.seed, r.subjects, r.trials, info.filter, rfulab::kVersion);
  md +=
      "Errors are against the simulated joint angles (ISB, docs/conventions.md) over the walking "
      "phase of each "
      "trial. The paper's figures (Yi et al. 2021, Tables 1–2, ten real subjects) are in "
      "parentheses; the paper "
      "has no `none`, `fixed_fusion` or `heading` column.\n\n";
  md += "## Table 1: joint angle RMSE [deg]\n\n" + Table1Markdown(r, true);
  md += "\n## Table 2: dispersion of the correction quaternions [deg]\n\n";
  md +=
      "Per trial one correction (the Markley mean of q_E1E2 over the walking phase); per subject "
      "the mean of its "
      "trials; Δ = the angle between them; χ = sqrt(ΣΔ² / (n − 1)), pooled over the three joints "
      "(per joint in "
      "dispersion_pair.csv).\n\n" +
      Table2Markdown(r, true);
  md += "\n## ANOVA across methods\n\n" + AnovaMarkdown(r);
  md +=
      "\n## Error of the correction itself (simulation only)\n\nMean over trials of the RMS angle "
      "between each "
      "method's q_E1E2(t) and the ideal correction, over the walking phase [deg] "
      "(correction_error.csv).\n\n";
  md += "| method |";
  for (const auto& j : r.joints) md += " " + j + " |";
  md += "\n|---|";
  for (std::size_t i = 0; i < r.joints.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& mth : r.methods) {
    md += "| " + mth + " |";
    for (const auto& j : r.joints) {
      std::vector<double> v;
      for (const auto& c : r.correction_error) {
        if (c.method == mth && c.pair == j) v.push_back(c.rmse_deg);
      }
      md += " " + Mean1(v) + " |";
    }
    md += "\n";
  }
  if (fs::exists(out / "alignment.csv")) {
    const TidyCsv al = ReadTidyCsv(out / "alignment.csv");
    std::map<std::string, std::vector<double>> by_segment;
    for (const auto& row : al.cells()) by_segment[row[2]].push_back(std::stod(row[4]));
    md +=
        "\n## Sensor-to-segment alignment (functional calibration) against the true mounting\n\n"
        "| segment | mean error [deg] | max [deg] |\n|---|---|---|\n";
    for (const auto& [seg, v] : by_segment) {
      md += fmt::format("| {} | {:.1f} | {:.1f} |\n", seg, Mean(v),
                        *std::max_element(v.begin(), v.end()));
    }
  }
  md += "\n## Figures\n\n";
  if (!info.figures) {
    md += "Figures were not requested.\n";
  } else if (!figure_note.empty()) {
    md += figure_note + "\n";
  } else {
    md += fmt::format("Trial `{}`:\n\n", info.example_trial);
    md +=
        "![deviation](deviation.png)\n\n*Each method's angle to the ideal correction over the "
        "whole trial, and the "
        "angle of the ideal correction itself (cf. the paper's Fig. 6).*\n\n";
    md +=
        "![joint angles](joint_angles.png)\n\n*Joint angles of every method against the truth over "
        "8 s of "
        "walking (cf. Fig. 10).*\n\n";
    md +=
        "![rmse](rmse_bars.png)\n\n*RMSE, mean ± SD over subjects, with the paper's values (cf. "
        "Fig. 11).*\n";
  }
  md +=
      "\n## Files\n\n`rmse.csv`, `table1.csv`, `anova.csv`, `posthoc.csv`, `dispersion.csv`, "
      "`dispersion_pair.csv`, "
      "`correction_error.csv`, `alignment.csv`, `curves.csv`, `deviation_curves.csv` (docs/cli.md, "
      "\"score\" and "
      "\"study\").\n";
  if (!info.reproduce.empty()) md += "\n## Reproduce\n\n```sh\n" + info.reproduce + "```\n";
  dataset::WriteTextFile(out / "report.md", md);
  return figure_note;
}

}  // namespace eval
