#include "eval/walking_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include "dataset/dataset.h"
#include "dataset/table_store.h"
#include "eval/estimates_files.h"
#include "eval/paper_figures.h"
#include "eval/plotting.h"
#include "eval/tidy_csv.h"
#include "rfu/filter.h"
#include "rfu/magnetometer_free_filter.h"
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

std::string Mean1(const std::vector<double>& v) {
  return v.empty() ? "n/a" : fmt::format("{:.1f}", Mean(v));
}

}  // namespace

namespace {

// One method's series on a pair, as the curves read them: the joint angles about the three axes
// and the correction.
struct CurveSeries {
  std::array<std::vector<double>, 3> angles_deg;
  std::vector<Quat> q_E1E2;
};

// Where the example trial's estimates come from: an estimates directory, or memory (the study's).
// Both give the numbers the files hold (quaternions canonical, normalised on reading).
struct CurveSource {
  std::vector<std::string> methods;
  std::function<std::vector<Quat>(const std::string& imu)> orientation;
  // Nothing where the method was not run on the pair (not_hinge, axis_not_identified, ...): the
  // curves leave it out.
  std::function<std::optional<CurveSeries>(const dataset::JointPair& pair,
                                           const std::string& method)>
      series;
  std::string where;  // for messages: the trial's estimates folder, or "estimates in memory"
};

void WriteCurves(const dataset::Manifest& m, const std::string& trial_id, const CurveSource& src,
                 const fs::path& out_dir) {
  const dataset::TrialData td = dataset::ReadTrial(m, FindTrial(m, trial_id));
  const auto& t = td.angles.Col("t_s");
  double walk_start = t.front(), walk_end = t.back();
  for (const auto& ph : td.phases) {
    if (ph.label == dataset::kPhaseWalking) walk_start = ph.t_start_s, walk_end = ph.t_end_s;
  }
  // Skip the start of walking (the ramp), stay inside the phase.
  const double t0 = std::max(walk_start, std::min(walk_start + 30.0, walk_end - kCurveWindowS));
  const double t1 = std::min(walk_end, t0 + kCurveWindowS);
  std::vector<std::string> curve_cols = {"t_s", "joint", "method"};
  for (const std::string& a : dataset::kIsbAxisNames) curve_cols.push_back(a + "_deg");
  TidyCsv curves(curve_cols);  // the walking joints' ISB angles
  TidyCsv dev({"t_s", "joint", "method", "correction_error_deg"});
  const double period =
      t.size() > 1 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 1.0;
  const std::size_t stride = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(1.0 / (kDeviationRateHz * period))));
  for (const dataset::JointPair& p : m.pairs) {
    const std::string& joint = p.joint;
    const std::string &prox = p.proximal, &dist = p.distal;
    std::array<std::string, 3> cols;
    for (std::size_t a = 0; a < 3; ++a) cols[a] = AngleColumn(joint, p.axis_names[a]);
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] < t0 || t[i] > t1) continue;
      curves.Row({Num(t[i]), joint, "truth", Num(td.angles.Col(cols[0])[i]),
                  Num(td.angles.Col(cols[1])[i]), Num(td.angles.Col(cols[2])[i])});
    }
    const auto q_E1S1 = src.orientation(prox);
    const auto q_E2S2 = src.orientation(dist);
    const auto q_WS1 = QuatSeries(td.truth.at(prox), "q_WS");
    const auto q_WS2 = QuatSeries(td.truth.at(dist), "q_WS");
    if (q_E1S1.size() != t.size() || q_E2S2.size() != t.size()) {
      throw dataset::FormatError(fmt::format(
          "{}: orientation files do not match the dataset's {} samples", src.where, t.size()));
    }
    std::vector<Quat> ideal(t.size());
    for (std::size_t i = 0; i < t.size(); ++i)
      ideal[i] = rfu::IdealCorrection(q_E1S1[i], q_WS1[i], q_WS2[i], q_E2S2[i]);
    for (std::size_t i = 0; i < t.size(); i += stride) {
      dev.Row({Num(t[i]), joint, "ideal", Num(rfu::RadToDeg(rfu::RotationAngle(ideal[i])))});
    }
    for (const auto& method : src.methods) {
      const std::optional<CurveSeries> run = src.series(p, method);
      if (!run) continue;
      const CurveSeries& e = *run;
      for (const auto* series : {&e.angles_deg[0], &e.angles_deg[1], &e.angles_deg[2]}) {
        if (series->size() != t.size()) {
          throw dataset::FormatError(
              fmt::format("{}: pair '{}' method '{}': {} samples, the dataset has {}", src.where,
                          joint, method, series->size(), t.size()));
        }
      }
      if (e.q_E1E2.size() != t.size()) {
        throw dataset::FormatError(
            fmt::format("{}: pair '{}' method '{}': {} corrections, the dataset has {}", src.where,
                        joint, method, e.q_E1E2.size(), t.size()));
      }
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t[i] < t0 || t[i] > t1) continue;
        curves.Row({Num(t[i]), joint, method, Num(e.angles_deg[0][i]), Num(e.angles_deg[1][i]),
                    Num(e.angles_deg[2][i])});
      }
      for (std::size_t i = 0; i < t.size(); i += stride) {
        dev.Row({Num(t[i]), joint, method,
                 Num(rfu::RadToDeg(rfu::AngleBetween(e.q_E1E2[i], ideal[i])))});
      }
    }
  }
  curves.Write(out_dir / "curves.csv");
  dev.Write(out_dir / "deviation_curves.csv");
  TidyCsv phases({"phase", "t_start_s", "t_end_s"});
  for (const auto& ph : td.phases) phases.Row({ph.label, Num(ph.t_start_s), Num(ph.t_end_s)});
  phases.Write(out_dir / "curves_phases.csv");
}

// One alignment row of alignment.csv.
struct AlignmentRow {
  std::string imu, method;
  double error_deg = 0.0;
};

void WriteAlignmentRows(
    const dataset::Manifest& m,
    const std::function<std::vector<AlignmentRow>(const dataset::TrialInfo&)>& rows,
    const fs::path& out_dir) {
  TidyCsv out({"subject", "trial", "segment", "method", "error_deg"});
  for (const auto& info : m.trials) {
    for (AlignmentRow a : rows(info)) {
      std::replace(a.method.begin(), a.method.end(), ',', ';');
      out.Row({info.subject.value_or("s"), info.id, a.imu, a.method, Num(a.error_deg)});
    }
  }
  out.Write(out_dir / "alignment.csv");
}

}  // namespace

void WriteExampleCurves(const fs::path& dataset_dir, const fs::path& estimates_dir,
                        const std::string& trial_id, const fs::path& out_dir) {
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  const EstimatesDir e = OpenEstimates(estimates_dir);
  CurveSource src;
  src.methods = e.header.methods;
  src.where = (estimates_dir / trial_id).string();
  const EstimatesDir::Trial* trial = e.FindTrial(trial_id);
  if (!trial) {
    throw dataset::FormatError(fmt::format("{}: field 'trials': no trial '{}'",
                                           (e.dir / "manifest.json").string(), trial_id));
  }
  src.orientation = [&](const std::string& imu) { return ReadOrientation(e, *trial, imu).q_ES; };
  src.series = [&](const dataset::JointPair& pair,
                   const std::string& method) -> std::optional<CurveSeries> {
    for (const EstimatesPair& h : e.header.pairs) {
      if (h.pair.joint == pair.joint && h.SkipStatus(method)) return std::nullopt;
    }
    const MethodEstimate me = ReadMethod(e, *trial, {pair, false, {}}, method, nullptr);
    if (me.q_E1E2.empty()) {
      throw dataset::FormatError(
          fmt::format("{}: no q_E1E2 columns (the curves need the correction)",
                      e.tables.Describe(trial->dir + "/" + MethodTableName(pair.joint, method))));
    }
    CurveSeries out;
    for (std::size_t a = 0; a < 3; ++a) {
      for (const auto& row : me.angles_deg) out.angles_deg[a].push_back(row[a]);
    }
    out.q_E1E2 = me.q_E1E2;
    return out;
  };
  WriteCurves(m, trial_id, src, out_dir);
}

void WriteExampleCurves(const dataset::Manifest& dataset, const TrialEstimates& trial,
                        const std::vector<std::string>& methods, const fs::path& out_dir) {
  CurveSource src;
  src.methods = methods;
  src.where = fmt::format("estimates in memory of trial '{}'", trial.trial);
  src.orientation = [&](const std::string& imu) {
    const OrientationEstimate* o = trial.Orientation(imu);
    if (!o)
      throw dataset::FormatError(fmt::format("{}: no orientation of IMU '{}'", src.where, imu));
    std::vector<Quat> q(o->q_ES.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = AsWritten(o->q_ES[i]);
    return q;
  };
  src.series = [&](const dataset::JointPair& pair,
                   const std::string& method) -> std::optional<CurveSeries> {
    const std::string& joint = pair.joint;
    const auto pe = std::find_if(trial.pairs.begin(), trial.pairs.end(),
                                 [&](const PairEstimates& x) { return x.joint == joint; });
    const MethodEstimate* me = nullptr;
    if (pe != trial.pairs.end()) {
      for (const MethodEstimate& x : pe->methods) {
        if (x.method == method && !x.run()) return std::nullopt;  // its status says why
        if (x.method == method && x.run()) me = &x;
      }
    }
    if (!me || !pe->angles) {
      throw dataset::FormatError(
          fmt::format("{}: pair '{}': no joint angles of method '{}'", src.where, joint, method));
    }
    CurveSeries out;
    for (std::size_t a = 0; a < 3; ++a) {
      out.angles_deg[a].resize(me->angles_deg.size());
      for (std::size_t i = 0; i < me->angles_deg.size(); ++i)
        out.angles_deg[a][i] = me->angles_deg[i][a];
    }
    out.q_E1E2.resize(me->q_E1E2.size());
    for (std::size_t i = 0; i < out.q_E1E2.size(); ++i) out.q_E1E2[i] = AsWritten(me->q_E1E2[i]);
    return out;
  };
  WriteCurves(dataset, trial.trial, src, out_dir);
}

void WriteAlignmentSummary(const fs::path& dataset_dir, const fs::path& estimates_dir,
                           const fs::path& out_dir) {
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  WriteAlignmentRows(
      m,
      [&](const dataset::TrialInfo& info) {
        std::vector<AlignmentRow> rows;
        const fs::path file = estimates_dir / info.id / "summary.json";
        std::ifstream in(file);
        if (!in) throw dataset::FormatError(fmt::format("{}: cannot open", file.string()));
        const json s = dataset::ParseJson(in, file);
        const auto bad = [&](const std::string& field, const json& v, const char* expected) {
          throw dataset::FormatError(fmt::format("{}: field '{}': value {}: expected {}",
                                                 file.string(), field, dataset::JsonValueText(v),
                                                 expected));
        };
        if (!s.is_object()) bad("(top level)", s, "an object");
        if (!s.contains("alignments")) return rows;
        if (!s.at("alignments").is_object())
          bad("alignments", s.at("alignments"), "an object of IMUs");
        for (const auto& [imu, a] : s.at("alignments").items()) {
          const std::string where = "alignments." + imu;
          if (!a.is_object()) bad(where, a, "an object");
          if (!a.contains("error_deg")) continue;
          if (!a.at("error_deg").is_number())
            bad(where + ".error_deg", a.at("error_deg"), "a number");
          std::string how = "?";
          if (a.contains("method")) {
            if (!a.at("method").is_string()) bad(where + ".method", a.at("method"), "a string");
            how = a.at("method").get<std::string>();
          }
          rows.push_back({imu, how, a.at("error_deg").get<double>()});
        }
        return rows;
      },
      out_dir);
}

void WriteAlignmentSummary(const dataset::Manifest& dataset,
                           const std::map<std::string, std::vector<AlignmentEstimate>>& alignments,
                           const fs::path& out_dir) {
  WriteAlignmentRows(
      dataset,
      [&](const dataset::TrialInfo& info) {
        std::vector<AlignmentRow> rows;
        const auto it = alignments.find(info.id);
        if (it == alignments.end()) {
          throw dataset::FormatError(
              fmt::format("estimates in memory: no alignments of trial '{}'", info.id));
        }
        for (const AlignmentEstimate& a : it->second) {
          if (a.error_deg) rows.push_back({a.imu, a.method, *a.error_deg});
        }
        // In the IMUs' name order, as summary.json lists them.
        std::sort(rows.begin(), rows.end(),
                  [](const AlignmentRow& x, const AlignmentRow& y) { return x.imu < y.imu; });
        return rows;
      },
      out_dir);
}

std::string WalkingSummaryText(const ScoreResult& r, bool paper) {
  // With an optical reference the paper's figures sit beside the table against it (the paper
  // scored against Vicon + Visual3D), and the truth's table stands alone.
  const std::string beside = paper ? ", simulated (paper)" : "";
  std::string s =
      r.has_omc ? "Table 1: joint angle RMSE over the walking phases against the truth [deg]\n\n" +
                      Table1Markdown(r, false) +
                      "\nTable 1 against the optical reference (omc_angles.csv) [deg]" + beside +
                      "\n\n" + Table1Markdown(r, paper, kReferenceOmc) +
                      "\nThe optical reference's own RMSE against the truth [deg]\n\n" +
                      OmcErrorMarkdown(r)
                : "Table 1: joint angle RMSE over the walking phases [deg]" + beside + "\n\n" +
                      Table1Markdown(r, paper);
  return s + "\nTable 2: dispersion of the correction quaternions [deg]\n\n" +
         Table2Markdown(r, paper);
}

std::string OrientationErrorMarkdown(const ScoreResult& r, bool heading_scored) {
  if (r.orientation.empty()) return "";
  std::vector<std::string> imus;
  std::map<std::string, std::array<std::vector<double>, 3>> by_imu;
  for (const OrientationRow& o : r.orientation) {
    if (!by_imu.count(o.imu)) imus.push_back(o.imu);
    auto& v = by_imu[o.imu];
    v[0].push_back(o.error.total_rmse_deg);
    v[1].push_back(o.error.inclination_rmse_deg);
    v[2].push_back(o.error.heading_rmse_deg);
  }
  auto cell = [](const std::vector<double>& v) {
    double mean = 0.0, ss = 0.0;
    for (const double x : v) mean += x / static_cast<double>(v.size());
    for (const double x : v) ss += (x - mean) * (x - mean);
    const double sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    return fmt::format("{:.2f} ± {:.2f}", mean, sd);
  };
  std::string s = fmt::format(
      "Each IMU's orientation estimate q_ES against the simulated q_WS over the scored samples "
      "(BROAD's metric, no heading alignment: the filter's own frame must agree with the world's "
      "by itself); mean ± SD over {} trials (orientation_error.csv).\n\n"
      "| IMU | total [deg] | inclination [deg] | heading [deg] |\n|---|---|---|---|\n",
      by_imu.begin()->second[0].size());
  for (const auto& imu : imus) {
    const auto& v = by_imu.at(imu);
    // A 6D estimate's heading is the gyro's integral: only its inclination is compared.
    s += fmt::format("| {} | {} | {} | {} |\n", imu, heading_scored ? cell(v[0]) : "—", cell(v[1]),
                     heading_scored ? cell(v[2]) : "—");
  }
  return s;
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

  const bool paper = info.motion_file.empty();  // the paper's protocol: its figures beside ours
  std::string md =
      paper ? "# Walking study: reference frame unification on exact ground truth\n\n"
            : fmt::format(
                  "# Study of the motion file `{}`: reference frame unification on exact "
                  "ground truth\n\n",
                  info.motion_file);
  md += fmt::format(
      "Scenario `{}` (seed {}): {} subjects, {} trials; orientation filter `{}`; rfulab {}.\n\n",
      info.scenario_name, info.seed, r.subjects, r.trials, info.filter, rfulab::kVersion);
  md += paper ? "Errors are against the simulated joint angles (ISB, docs/conventions.md) over the "
                "walking phase of each trial. The paper's figures (Yi et al. 2021, Tables 1–2, "
                "ten real subjects) are in parentheses; the paper has no `none`, `fixed_fusion` or "
                "`heading` column.\n\n"
              : fmt::format(
                    "The limb moved as `{}` says, exactly (the phase labelled walking is the file; "
                    "the transitions from and to standing around it are not scored; "
                    "docs/walking.md, \"Your own motion file\"). Errors are against the simulated "
                    "joint angles (ISB, docs/conventions.md) over that phase. The paper's figures "
                    "are for its level-walking protocol and are not shown beside these.\n\n",
                    info.motion_file);
  md += "## Orientation filter\n\n" +
        fmt::format("Every IMU's orientation comes from `{}`.",
                    info.filter_description.empty() ? info.filter : info.filter_description);
  md += info.filter == rfu::kTruthFilterName
            ? " These are the simulated orientations themselves (the pipeline's self-check): "
              "every error below is the methods' own.\n\n"
            : " Its own orientation error (docs/filters.md):\n\n" +
                  OrientationErrorMarkdown(r, !rfu::IsMagnetometerFree(info.filter)) + "\n";
  if (r.per_block) {
    md +=
        "Calibrations per block (the paper's protocol): each subject's static posture, functional "
        "movements and hip abduction were recorded once before the first trial and once after the "
        "last, in recordings of their own; every trial's alignments and static and linear "
        "corrections come from them (docs/walking.md, \"Calibration per block\").\n\n";
  }
  if (r.has_omc) {
    md +=
        "The dataset has a virtual optical reference (omc_angles.csv: skin-marker clusters with "
        "soft-tissue artefact, landmark errors, Visual3D's filter; docs/omc.md), what the paper "
        "scored against: Table 1 is given against the truth and against it, the paper's figures "
        "beside the latter.\n\n";
    md += "## Table 1: joint angle RMSE against the truth [deg]\n\n" + Table1Markdown(r, false);
    md += "\n## Table 1 against the optical reference [deg]\n\n" +
          Table1Markdown(r, paper, kReferenceOmc);
    md +=
        "\n## The optical reference's own error against the truth [deg]\n\n" + OmcErrorMarkdown(r);
  } else {
    md += "## Table 1: joint angle RMSE [deg]\n\n" + Table1Markdown(r, paper);
  }
  md += "\n## Table 2: dispersion of the correction quaternions [deg]\n\n";
  md +=
      "Per trial one correction (the Markley mean of q_E1E2 over the walking phase); per subject "
      "the mean of its "
      "trials; Δ = the angle between them; χ = sqrt(ΣΔ² / (n − 1)), pooled over the three joints "
      "(per joint in "
      "dispersion_pair.csv).\n\n" +
      Table2Markdown(r, paper);
  md += "\n## ANOVA across methods\n\n" + AnovaMarkdown(r);
  if (r.has_omc) md += "\n" + AnovaMarkdown(r, kReferenceOmc);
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
  if (info.identity) {
    md += fmt::format(
        "\n## Identity test: the methods on exact orientations\n\nThe same methods fed the "
        "simulated orientations (filter `truth`: every IMU's frame is the world's, so the right "
        "correction is the identity and any correction is the method's own error), on {}: mean "
        "RMS correction angle over the scored samples [deg] (identity_test.csv). A method that "
        "moves correct frames here moves real ones by as much, on top of what it corrects.\n\n",
        info.identity_trials);
    md += "| method |";
    for (const auto& j : info.identity->joints) md += " " + j + " |";
    md += "\n|---|";
    for (std::size_t i = 0; i < info.identity->joints.size(); ++i) md += "---|";
    md += "\n";
    for (const auto& mth : info.identity->methods) {
      md += "| " + mth + " |";
      for (const auto& j : info.identity->joints) {
        std::vector<double> v;
        for (const auto& c : info.identity->correction_error) {
          if (c.method == mth && c.pair == j) v.push_back(c.rmse_deg);
        }
        std::string why;
        for (const auto& k : info.identity->skipped) {
          if (k.method == mth && k.joint == j) why = k.status;
        }
        md += " " + (v.empty() && !why.empty() ? "not run (" + why + ")" : Mean1(v)) + " |";
      }
      md += "\n";
    }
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
    md += "![rmse](rmse_bars.png)\n\n*RMSE, mean ± SD over subjects" +
          std::string(r.has_omc ? " against the optical reference" : "") +
          ", with the paper's values (cf. "
          "Fig. 11).*\n";
  }
  md +=
      "\n## Files\n\n`rmse.csv`, `table1.csv`, `anova.csv`, `posthoc.csv`, `dispersion.csv`, "
      "`dispersion_pair.csv`, "
      "`correction_error.csv`, " +
      std::string(info.identity ? "`identity_test.csv`, " : "") +
      std::string(r.has_omc ? "`omc_error.csv`, " : "") +
      "`alignment.csv`, `curves.csv`, `deviation_curves.csv` (docs/cli.md, "
      "\"score\" and "
      "\"study\").\n";
  if (!info.reproduce.empty()) md += "\n## Reproduce\n\n```sh\n" + info.reproduce + "```\n";
  dataset::WriteTextFile(out / "report.md", md);
  return figure_note;
}

void WriteIdentityTest(const ScoreResult& identity, const fs::path& file) {
  TidyCsv t({"method", "joint", "trials", "correction_error_deg", "status"});
  for (const auto& mth : identity.methods) {
    for (const auto& j : identity.joints) {
      std::vector<double> v;
      for (const auto& c : identity.correction_error) {
        if (c.method == mth && c.pair == j) v.push_back(c.rmse_deg);
      }
      std::string status = "ok";
      for (const auto& k : identity.skipped) {
        if (k.method == mth && k.joint == j) status = k.status;
      }
      t.Row({mth, j, std::to_string(v.size()), v.empty() ? "" : Num(Mean(v)), status});
    }
  }
  t.Write(file);
}

}  // namespace eval
