// The paper's tables in Markdown (eval/score.h): Table 1, Table 2, the ANOVA and the OMC's own
// error, beside the paper's figures (eval/paper_figures.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "eval/paper_figures.h"
#include "eval/score.h"

namespace eval {

namespace {
int PaperIndex(const std::string& method) {
  for (std::size_t i = 0; i < paper::kMethods.size(); ++i) {
    if (paper::kMethods[i] == method) return static_cast<int>(i);
  }
  return -1;
}
const paper::Table1Row* PaperRow(const std::string& joint, const std::string& axis) {
  for (const auto& row : paper::kTable1) {
    if (row.joint == joint && row.axis == axis) return &row;
  }
  return nullptr;
}
std::string AxisLabel(const std::string& axis) {
  return axis == "flexion"     ? "flex/ext"
         : axis == "adduction" ? "ab/add"
         : axis == "rotation"  ? "int/ext"
                               : axis;
}
}  // namespace

namespace {
std::string CellText(const Table1Cell& c) {
  return c.sd_defined() ? fmt::format(" {:.1f} ± {:.1f}", c.mean_deg, c.sd_deg)
                        : fmt::format(" {:.1f} ± n/a", c.mean_deg);
}
// The joints in the paper's row order (ankle, knee, hip), then the others in dataset order.
std::vector<std::string> PaperJointOrder(const ScoreResult& r) {
  std::vector<std::string> order;
  for (const char* j : {"ankle", "knee", "hip"}) {
    if (std::find(r.joints.begin(), r.joints.end(), j) != r.joints.end()) order.push_back(j);
  }
  for (const auto& j : r.joints) {
    if (std::find(order.begin(), order.end(), j) == order.end()) order.push_back(j);
  }
  return order;
}
}  // namespace

std::string OmcErrorMarkdown(const ScoreResult& r) {
  if (!r.has_omc) return "";
  std::string s = fmt::format(
      "The optical reference (omc_angles.csv, docs/omc.md) against the exact angles: mean ± SD "
      "over {} subjects of the per-subject mean RMSE over trials (omc_error.csv).\n\n"
      "| joint / axis | RMSE [deg] |\n|---|---|\n",
      r.subjects);
  for (const auto& joint : PaperJointOrder(r)) {
    for (const auto& c : r.omc_error_table) {
      if (c.joint == joint)
        s += fmt::format("| {} {} |{} |\n", joint, AxisLabel(c.axis), CellText(c));
    }
  }
  return s;
}

std::string Table1Markdown(const ScoreResult& r, bool with_paper, const std::string& reference) {
  const std::vector<Table1Cell>& cells = reference == kReferenceOmc ? r.table1_omc : r.table1;
  std::string s = fmt::format(
      "Mean ± SD over {} subjects of the per-subject mean over trials ({} trials in all).",
      r.subjects, r.trials);
  if (reference == kReferenceOmc) s += " Against the optical reference (omc_angles.csv).";
  if (with_paper) s += " Each cell: simulated (paper).";
  s += "\n\n| joint / axis |";
  for (const auto& m : r.methods) s += " " + m + " |";
  s += "\n|---|";
  for (std::size_t i = 0; i < r.methods.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& joint : PaperJointOrder(r)) {
    const auto ji = static_cast<std::size_t>(std::find(r.joints.begin(), r.joints.end(), joint) -
                                             r.joints.begin());
    for (const auto& axis : r.joint_axes[ji]) {
      s += fmt::format("| {} {} |", joint, AxisLabel(axis));
      const paper::Table1Row* pr = PaperRow(joint, axis);
      for (const auto& method : r.methods) {
        const bool has = std::any_of(cells.begin(), cells.end(), [&](const Table1Cell& c) {
          return c.joint == joint && c.axis == axis && c.method == method;
        });
        if (!has) s += " not run |";
        for (const auto& c : cells) {
          if (c.joint != joint || c.axis != axis || c.method != method) continue;
          s += CellText(c);
          const int k = PaperIndex(method);
          if (with_paper && pr && k >= 0) {
            s += fmt::format(" ({:.1f} ± {:.1f})", pr->mean_deg[static_cast<std::size_t>(k)],
                             pr->sd_deg[static_cast<std::size_t>(k)]);
          }
          s += " |";
        }
      }
      s += "\n";
    }
  }
  return s;
}

std::string Table2Markdown(const ScoreResult& r, bool with_paper) {
  std::string s = "| method | dispersion [deg] |";
  if (with_paper) s += " paper [deg] |";
  for (const auto& j : r.joints) s += " " + j + " [deg] |";
  s += "\n|---|---|";
  if (with_paper) s += "---|";
  for (std::size_t i = 0; i < r.joints.size(); ++i) s += "---|";
  s += "\n";
  auto cell = [](const Dispersion& d) {
    return d.defined() ? fmt::format(" {:.2f} |", d.deg) : std::string(" n/a |");
  };
  std::vector<std::string> methods = r.methods;
  methods.push_back("ideal");
  for (const auto& m : methods) {
    s += "| " + m + " |";
    for (const auto& d : r.dispersion) {
      if (d.method == m && d.pair == "all") s += cell(d.dispersion);
    }
    if (with_paper) {
      const int k = PaperIndex(m);
      s += k >= 0 ? fmt::format(" {:.2f} |", paper::kTable2Deg[static_cast<std::size_t>(k)])
                  : std::string(" — |");
    }
    for (const auto& j : r.joints) {
      for (const auto& d : r.dispersion) {
        if (d.method == m && d.pair == j) s += cell(d.dispersion);
      }
    }
    s += "\n";
  }
  for (const auto& note : r.left_out) s += "\nLeft out: " + note + ".\n";
  // The methods not run, by why (the hinge methods' note as before December 2026).
  for (const auto& [status, why] :
       {std::pair<std::string, const char*>{kNotHingeStatus, "the method needs a hinge joint"},
        {kNoCalibrationMovementsStatus,
         "no recording of the dataset holds the calibration movements the method takes its "
         "correction from"},
        {kAxisNotIdentifiedStatus,
         "the movement of at least one trial does not determine the joint axis the method rests "
         "on; summary.json's joint_axis gives each trial's status and identifiability"}}) {
    std::string list;
    for (const auto& k : r.skipped) {
      if (k.status == status) list += fmt::format(" {} on {};", k.method, k.joint);
    }
    if (list.empty()) continue;
    list.back() = '.';
    s += fmt::format("\nNot run ({}):{}\n", why, list);
  }
  if (r.per_block) {
    s +=
        "\nCalibrations per block: static and linear take their corrections from the calibration "
        "recordings before and after each subject's trials, so static's correction is the same in "
        "every trial of a subject and its dispersion is zero by construction; linear's varies only "
        "with where the trial lies between the two recordings.\n";
  }
  s += "\n`ideal` is the true correction q_E1E2 (simulation only): its dispersion is how much the "
       "frames' real "
       "misalignment differs between a subject's trials, so a method can only reach it by being "
       "right.\n";
  return s;
}

std::string AnovaMarkdown(const ScoreResult& r, const std::string& reference) {
  const std::vector<AnovaRow>& rows = reference == kReferenceOmc ? r.anova_omc : r.anova;
  std::string s = "One-way ANOVA across methods of the per-subject mean RMSE";
  if (r.has_omc)
    s += reference == kReferenceOmc ? " against the optical reference" : " against the truth";
  s += "; post-hoc: " + std::string(kPostHocName) +
       " (posthoc.csv).\n\n| joint / axis | F | df | p | significantly different pairs "
       "(p < 0.05) |\n"
       "|---|---|---|---|---|\n";
  for (const auto& a : rows) {
    if (!a.anova.defined()) {
      s += fmt::format("| {} {} | n/a | | | |\n", a.joint, AxisLabel(a.axis));
      continue;
    }
    int sig = 0;
    for (const auto& p : a.posthoc) sig += p.p_adjusted < 0.05;
    s += fmt::format(
        "| {} {} | {:.2f} | {}, {} | {} | {} of {} |\n", a.joint, AxisLabel(a.axis), a.anova.f,
        a.anova.df_between, a.anova.df_within,
        a.anova.p < 1e-4 ? fmt::format("{:.1e}", a.anova.p) : fmt::format("{:.4f}", a.anova.p), sig,
        a.posthoc.size());
  }
  return s;
}

}  // namespace eval
