// The score's files (eval/score.h, WriteScore).
#include <fmt/format.h>

#include "dataset/dataset.h"
#include "eval/score.h"
#include "eval/tidy_csv.h"

namespace eval {
namespace fs = std::filesystem;

void WriteScore(const ScoreResult& r, const fs::path& out) {
  TidyCsv rmse({"subject", "trial", "joint", "axis", "method", "reference", "rmse_deg"});
  for (const auto& x : r.rmse)
    rmse.Row({x.subject, x.trial, x.joint, x.axis, x.method, x.reference, Num(x.rmse_deg)});
  rmse.Write(out / "rmse.csv");
  TidyCsv t1({"joint", "axis", "method", "reference", "mean_deg", "sd_deg", "subjects", "status"});
  for (const auto* cells : {&r.table1, &r.table1_omc}) {
    for (const auto& x : *cells) {
      t1.Row({x.joint, x.axis, x.method, cells == &r.table1 ? kReferenceTruth : kReferenceOmc,
              Num(x.mean_deg), x.sd_defined() ? Num(x.sd_deg) : "", std::to_string(x.subjects),
              x.sd_defined() ? "ok" : "one_subject"});
    }
  }
  t1.Write(out / "table1.csv");
  if (r.has_omc) {
    TidyCsv oe({"subject", "trial", "joint", "axis", "rmse_deg"});
    for (const auto& x : r.omc_error)
      oe.Row({x.subject, x.trial, x.joint, x.axis, Num(x.rmse_deg)});
    oe.Write(out / "omc_error.csv");
  }
  TidyCsv an(
      {"joint", "axis", "reference", "f", "df_between", "df_within", "p", "status", "posthoc"});
  TidyCsv ph({"joint", "axis", "reference", "method_a", "method_b", "mean_diff_deg", "t", "p_raw",
              "p_bonferroni"});
  for (const auto* rows : {&r.anova, &r.anova_omc}) {
    for (const auto& a : *rows) {
      an.Row({a.joint, a.axis, a.reference, a.anova.defined() ? Num(a.anova.f) : "",
              std::to_string(a.anova.df_between), std::to_string(a.anova.df_within),
              a.anova.defined() ? Num(a.anova.p) : "", ToString(a.anova.status),
              "pairwise t-tests on the pooled ANOVA variance; Bonferroni-corrected"});
      for (const auto& p : a.posthoc) {
        ph.Row({a.joint, a.axis, a.reference, a.methods[static_cast<std::size_t>(p.a)],
                a.methods[static_cast<std::size_t>(p.b)], Num(p.mean_diff), Num(p.t), Num(p.p_raw),
                Num(p.p_adjusted)});
      }
    }
  }
  an.Write(out / "anova.csv");
  ph.Write(out / "posthoc.csv");
  TidyCsv disp({"method", "dispersion_deg", "corrections", "status"});
  TidyCsv disp_pair({"pair", "method", "dispersion_deg", "corrections", "status"});
  for (const auto& d : r.dispersion) {
    const Dispersion& x = d.dispersion;
    const std::vector<std::string> cells = {x.defined() ? Num(x.deg) : "",
                                            std::to_string(x.corrections), ToString(x.status)};
    std::vector<std::string> row = d.pair == "all" ? std::vector<std::string>{d.method}
                                                   : std::vector<std::string>{d.pair, d.method};
    row.insert(row.end(), cells.begin(), cells.end());
    (d.pair == "all" ? disp : disp_pair).Row(row);
  }
  disp.Write(out / "dispersion.csv");
  disp_pair.Write(out / "dispersion_pair.csv");
  // A 6D estimate has no heading to score (docs/filters.md): its total and heading cells are empty.
  TidyCsv oe(
      {"subject", "trial", "imu", "total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg"});
  for (const auto& x : r.orientation) {
    oe.Row({x.subject, x.trial, x.imu, r.heading_scored ? Num(x.error.total_rmse_deg) : "",
            r.heading_scored ? Num(x.error.heading_rmse_deg) : "",
            Num(x.error.inclination_rmse_deg)});
  }
  oe.Write(out / "orientation_error.csv");
  TidyCsv ce({"subject", "trial", "pair", "method", "mean_deg", "rmse_deg"});
  for (const auto& x : r.correction_error)
    ce.Row({x.subject, x.trial, x.pair, x.method, Num(x.mean_deg), Num(x.rmse_deg)});
  ce.Write(out / "correction_error.csv");
  std::string md = "# Joint angle RMSE over " + r.scored + " [deg]\n\n" + Table1Markdown(r, false);
  if (r.has_omc) {
    md += "\n# Joint angle RMSE against the optical reference (omc_angles.csv) over " + r.scored +
          " [deg]\n\n" + Table1Markdown(r, true, kReferenceOmc) +
          "\n# The optical reference's own RMSE against the truth [deg]\n\n" + OmcErrorMarkdown(r);
  }
  md += "\n# Dispersion of the correction quaternions [deg]\n\n" + Table2Markdown(r, false);
  dataset::WriteTextFile(out / "table1.md", md);
}

}  // namespace eval
