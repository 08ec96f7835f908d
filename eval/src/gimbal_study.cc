#include "eval/gimbal_study.h"

#include <fmt/format.h>

#include <cstdlib>
#include <sstream>

#include "dataset/dataset.h"
#include "eval/estimates_files.h"
#include "eval/orientation.h"
#include "eval/plotting.h"
#include "rfu/units.h"
#include "rfulab/version.h"

namespace eval {
namespace fs = std::filesystem;
using rfu::RadToDeg;

namespace {

// The paper's gimbal figures (Yi et al. 2021, Section 3.3.3), for the comparison in the report
// only.
constexpr std::array<double, 3> kPaperRangeDeg = {2.071, 6.836, 7.082};

std::string Fixed(double v, int digits = 3) { return fmt::format("{:.{}f}", v, digits); }

std::string PValue(double p) {
  return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p);
}

void WriteEstimates(const fs::path& path, const std::vector<double>& t,
                    const std::vector<rfu::Quat>& q) {
  std::vector<std::string> cols = {"t_s"};
  for (const auto& c : QuatColumns(kOrientationStem)) cols.push_back(c);
  dataset::CsvWriter w(path, cols);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto c = rfu::QuatToWxyz(rfu::Canonical(q[i]));
    w.Row({t[i], c[0], c[1], c[2], c[3]});
  }
  w.Close();
}

std::string FilterText(const FilterConfig& f) {
  return f.name == kTruthFilter ? f.name : rfu::DescribeFilter(f.name, f.params);
}

// A scenario's text field for the report: "?" where the manifest does not give it.
std::string Or(const std::string& s) { return s.empty() ? "?" : s; }
// The first axis of a triad's bias sigma (0 where not given).
double First(const std::optional<rfu::Vec3>& v) { return v ? v->x() : 0.0; }

}  // namespace

DeviationStudy RunGimbalStudy(const fs::path& dataset_dir, const fs::path& results_dir,
                              const GimbalStudyOptions& options) {
  const dataset::Manifest manifest = dataset::ReadManifest(dataset_dir);
  const GimbalGeometry geo = GimbalGeometry::FromManifest(manifest);

  fs::create_directories(results_dir / "estimates");
  dataset::CsvWriter series(results_dir / "deviation_series.csv",
                            {"trial", "t_s", "alpha_deg", "beta_deg", "gamma_deg", "angle_deg"});
  std::vector<TrialDeviation> trials;
  for (std::size_t k = 0; k < manifest.trials.size(); ++k) {
    const auto& info = manifest.trials[k];
    const dataset::TrialData trial = dataset::ReadTrial(manifest, info);
    const auto q_E2S2 = EstimateOrientation(trial, geo.proximal_imu, options.filter);
    const auto q_E3S3 = EstimateOrientation(trial, geo.distal_imu, options.filter);
    const auto& t = trial.imu.at(geo.proximal_imu).imu.t_s;
    if (trial.imu.at(geo.distal_imu).imu.t_s != t) {
      throw dataset::FormatError(fmt::format("{}: {} and {} are not sampled at the same times",
                                             info.dir.string(), geo.proximal_imu, geo.distal_imu));
    }
    if (trial.encoders.rows() == 0) {
      throw dataset::FormatError(
          fmt::format("{}: encoders.csv is missing: the analysis needs the {} encoder",
                      info.dir.string(), geo.joint));
    }
    std::vector<double> theta_deg =
        InterpolateLinear(trial.encoders.Col("t_s"), trial.encoders.Col(geo.joint + "_deg"), t);
    std::vector<double> theta_rad;
    theta_rad.reserve(theta_deg.size());
    for (const double d : theta_deg) theta_rad.push_back(rfu::DegToRad(d));
    const DeviationSeries s = GimbalDeviation(t, q_E2S2, q_E3S3, theta_rad, geo);
    for (std::size_t i = 0; i < t.size(); ++i) {
      series.Row({static_cast<double>(k + 1), t[i], RadToDeg(s.delta_rad[0][i]),
                  RadToDeg(s.delta_rad[1][i]), RadToDeg(s.delta_rad[2][i]),
                  RadToDeg(s.angle_rad[i])});
    }
    WriteEstimates(results_dir / "estimates" / (info.id + "_" + geo.proximal_imu + "_q_ES.csv"), t,
                   q_E2S2);
    WriteEstimates(results_dir / "estimates" / (info.id + "_" + geo.distal_imu + "_q_ES.csv"), t,
                   q_E3S3);
    trials.push_back(SummariseDeviation(info.id, s, options.subset_s, info.duration_s));
  }
  series.Close();
  DeviationStudy study = AnalyseSubsets(std::move(trials));

  // Tidy result files. Trials are written by id in the text files (the series uses the 1-based
  // index so it stays numeric).
  {
    std::ostringstream dev, range, angle;
    dev << "trial,subset,axis,rmse_deg\n";
    range << "trial,axis,range_deg\n";
    angle << "trial,subset,rmse_deg,max_deg\n";
    for (const auto& t : study.trials) {
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t k = 0; k < t.subset_rmse_rad[a].size(); ++k) {
          dev << t.trial << ',' << k + 1 << ',' << kDeviationAxes[a] << ','
              << dataset::FormatNumber(RadToDeg(t.subset_rmse_rad[a][k])) << '\n';
        }
        range << t.trial << ',' << kDeviationAxes[a] << ','
              << dataset::FormatNumber(RadToDeg(t.range_rad[a])) << '\n';
      }
      for (std::size_t k = 0; k < t.subset_angle_rmse_rad.size(); ++k) {
        angle << t.trial << ',' << k + 1 << ','
              << dataset::FormatNumber(RadToDeg(t.subset_angle_rmse_rad[k])) << ','
              << dataset::FormatNumber(RadToDeg(t.angle_max_rad)) << '\n';
      }
    }
    dataset::WriteTextFile(results_dir / "deviation.csv", dev.str());
    dataset::WriteTextFile(results_dir / "deviation_range.csv", range.str());
    dataset::WriteTextFile(results_dir / "deviation_angle.csv", angle.str());
  }
  {
    std::ostringstream an, ph;
    an << "axis,f,df_between,df_within,p,status\n";
    ph << "axis,subset_a,subset_b,mean_diff_deg,t,p_raw,p_bonferroni\n";
    for (std::size_t a = 0; a < 3; ++a) {
      const auto& r = study.anova[a];
      an << kDeviationAxes[a] << ',' << (r.defined() ? dataset::FormatNumber(r.f) : "") << ','
         << r.df_between << ',' << r.df_within << ','
         << (r.defined() ? dataset::FormatNumber(r.p) : "") << ',' << ToString(r.status) << '\n';
      for (const auto& p : study.posthoc[a]) {
        ph << kDeviationAxes[a] << ',' << p.a + 1 << ',' << p.b + 1 << ','
           << dataset::FormatNumber(p.mean_diff) << ',' << dataset::FormatNumber(p.t) << ','
           << dataset::FormatNumber(p.p_raw) << ',' << dataset::FormatNumber(p.p_adjusted) << '\n';
      }
    }
    dataset::WriteTextFile(results_dir / "anova.csv", an.str());
    dataset::WriteTextFile(results_dir / "posthoc.csv", ph.str());
  }

  // Figures (matplotlib, from the CSVs just written).
  std::string figure_note;
  if (options.make_figures) {
    figure_note =
        RunPlotScript("gimbal_deviation.py", {results_dir.string()}, results_dir / "plot.log");
  }

  // report.md
  std::ostringstream md;
  const dataset::ScenarioInfo sc = manifest.scenario.value_or(dataset::ScenarioInfo{});
  md << "# Gimbal deviation analysis\n\n";
  md << fmt::format(
      "Scenario `{}` (seed {}), {} trials of {} s, IMU period {} ms, preset `{}`; filter `{}`; "
      "rfulab {}.\n\n",
      Or(sc.name), sc.seed.value_or(0), manifest.trials.size(), sc.duration_s.value_or(0.0),
      sc.imu_sample_period_ms.value_or(0.0), Or(sc.imu_preset), FilterText(options.filter),
      rfulab::kVersion);
  md << "IMU2's estimate is expressed in IMU3's sensor frame through the mounting of the paper's "
        "Eq. 3 and the "
        "j2 encoder angle (Eq. 4), composed on the sensor side: `q_E2S3' = q_E2S2 * "
        "q_S2S3(theta)`. Both are "
        "decomposed intrinsic X-Y'-Z'' (alpha, beta, gamma) and differenced (IMU2 via j2 minus "
        "IMU3). With "
        "perfect estimates every difference is zero.\n\n";
  md << "## Ranges of the Euler-angle differences over each trial\n\n";
  md << "| axis | mean ± SD over trials (deg) | max (deg) | paper (deg) | simulated / paper | "
        "within 1.5× |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < 3; ++a) {
    std::vector<double> r;
    for (const auto& t : study.trials) r.push_back(RadToDeg(t.range_rad[a]));
    const double mx = *std::max_element(r.begin(), r.end());
    const double ratio = Mean(r) / kPaperRangeDeg[a];
    md << fmt::format("| Δ{} | {} ± {} | {} | {} | {} | {} |\n", kDeviationAxes[a], Fixed(Mean(r)),
                      Fixed(SampleSd(r)), Fixed(mx), Fixed(kPaperRangeDeg[a]), Fixed(ratio, 2),
                      ratio <= 1.5 && ratio >= 1.0 / 1.5 ? "yes" : "no");
  }
  {
    md << fmt::format(
        "\nThe simulated IMU errors (resolved from preset `{}` and the scenario): gyro constant "
        "bias σ {} °/s, "
        "bias instability {} °/s (Gauss–Markov, {} s), white noise {} °/s/√Hz; accelerometer bias "
        "σ {} mg, "
        "white noise {} µg/√Hz; magnetometer hard iron σ {} µT, noise {} µT; field preset `{}`. "
        "How these "
        "choices bring the deviations to the paper's size, and how much they vary with the device "
        "draw (the "
        "seed): docs/calibration.md.\n",
        Or(sc.imu_preset), Fixed(rfu::RadToDeg(First(sc.gyr.bias_sigma)), 3),
        Fixed(rfu::RadToDeg(sc.gyr.bias_instability.value_or(0.0)), 3),
        sc.gyr.bias_correlation_time_s.value_or(0.0),
        Fixed(rfu::RadToDeg(sc.gyr.noise_density.value_or(0.0)), 4),
        Fixed(First(sc.acc.bias_sigma) / 9.80665e-3, 1),
        Fixed(sc.acc.noise_density.value_or(0.0) / 9.80665e-6, 0),
        Fixed(First(sc.mag.bias_sigma), 2), Fixed(sc.mag.noise_rms.value_or(0.0), 2),
        Or(sc.field_preset));
  }
  md << "\n## RMSE of the differences per " << Fixed(options.subset_s, 0)
     << "-s subset (mean ± SD over trials, deg)\n\n";
  md << "| axis |";
  for (int k = 0; k < study.subsets; ++k) md << " subset " << k + 1 << " |";
  md << " ANOVA F | p | significant pairs (Bonferroni p < 0.05) |\n|---|";
  for (int k = 0; k < study.subsets; ++k) md << "---|";
  md << "---|---|---|\n";
  for (std::size_t a = 0; a < 3; ++a) {
    md << "| Δ" << kDeviationAxes[a] << " |";
    for (int k = 0; k < study.subsets; ++k) {
      std::vector<double> v;
      for (const auto& t : study.trials)
        v.push_back(RadToDeg(t.subset_rmse_rad[a][static_cast<std::size_t>(k)]));
      md << ' ' << Fixed(Mean(v)) << " ± " << Fixed(SampleSd(v)) << " |";
    }
    const auto& r = study.anova[a];
    std::string pairs;
    for (const auto& p : study.posthoc[a]) {
      if (p.p_adjusted < 0.05)
        pairs += fmt::format("{}{}–{} (p = {})", pairs.empty() ? "" : ", ", p.a + 1, p.b + 1,
                             PValue(p.p_adjusted));
    }
    md << fmt::format(" {} | {} | {} |\n", r.defined() ? Fixed(r.f, 2) : "n/a",
                      r.defined() ? PValue(r.p) : "n/a", pairs.empty() ? "none" : pairs);
  }
  md << fmt::format(
      "\nOne-way ANOVA per axis, groups = subsets, observations = trials (df = {}, {}). Post-hoc: "
      "{}.\n",
      study.anova[0].df_between, study.anova[0].df_within, kPostHocName);
  md << "The paper (Section 3.3.3) found significant differences between subsets 1–2 (Δalpha), 1–2 "
        "and 2–3 "
        "(Δbeta) and 2–3 (Δgamma).\n\n";
  md << "## Rotation-angle difference (no Euler decomposition)\n\n| subset | RMSE mean ± SD (deg) "
        "|\n|---|---|\n";
  for (int k = 0; k < study.subsets; ++k) {
    std::vector<double> v;
    for (const auto& t : study.trials)
      v.push_back(RadToDeg(t.subset_angle_rmse_rad[static_cast<std::size_t>(k)]));
    md << fmt::format("| {} | {} ± {} |\n", k + 1, Fixed(Mean(v)), Fixed(SampleSd(v)));
  }
  md << "\n## Figures\n\n";
  if (figure_note.empty() && options.make_figures) {
    md << "![Euler-angle differences of one trial (cf. the paper's Fig. 6)](deviation.png)\n\n"
          "![Subset RMSEs (cf. the paper's Fig. 7)](subset_rmse.png)\n";
  } else {
    md << (figure_note.empty() ? "Figures were not requested." : figure_note) << "\n";
  }
  md << "\n## Files\n\n`deviation.csv`, `deviation_range.csv`, `deviation_angle.csv`, "
        "`deviation_series.csv`, "
        "`anova.csv`, `posthoc.csv`, `estimates/` (docs/cli.md describes the columns).\n";
  dataset::WriteTextFile(results_dir / "report.md", md.str());
  dataset::WriteTextFile(results_dir / "summary.txt",
                         GimbalSummaryText(study, options.filter.name));
  return study;
}

std::string GimbalSummaryText(const DeviationStudy& study, const std::string& filter) {
  std::ostringstream out;
  out << fmt::format("Gimbal deviation analysis ({} trials, filter {})\n", study.trials.size(),
                     filter);
  out << fmt::format("{:<8} {:>12} {:>10}", "axis", "range (deg)", "paper");
  for (int k = 0; k < study.subsets; ++k)
    out << fmt::format(" {:>10}", fmt::format("RMSE s{}", k + 1));
  out << fmt::format(" {:>10}\n", "ANOVA p");
  for (std::size_t a = 0; a < 3; ++a) {
    std::vector<double> r;
    for (const auto& t : study.trials) r.push_back(RadToDeg(t.range_rad[a]));
    out << fmt::format("{:<8} {:>12.3f} {:>10.3f}", std::string("d") + kDeviationAxes[a], Mean(r),
                       kPaperRangeDeg[a]);
    for (int k = 0; k < study.subsets; ++k) {
      std::vector<double> v;
      for (const auto& t : study.trials)
        v.push_back(RadToDeg(t.subset_rmse_rad[a][static_cast<std::size_t>(k)]));
      out << fmt::format(" {:>10.3f}", Mean(v));
    }
    out << fmt::format(" {:>10}\n", study.anova[a].defined() ? PValue(study.anova[a].p) : "n/a");
  }
  out << "(range: mean over trials of max-min; RMSE: mean over trials per subset; paper: Yi et al. "
         "2021, 3.3.3)\n";
  return out.str();
}

}  // namespace eval
