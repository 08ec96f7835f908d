#include "eval/score.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "dataset/table_store.h"
#include "eval/estimates_files.h"
#include "eval/filter_eval.h"
#include "eval/paper_figures.h"
#include "eval/tidy_csv.h"
#include "rfu/magnetometer_free_filter.h"
#include "rfu/parallel.h"
#include "rfu/rfu_methods.h"
#include "rfu/units.h"
#include "score_sources.h"

namespace eval {
namespace fs = std::filesystem;
using nlohmann::json;
using rfu::Quat;

using score_detail::FileSource;
using score_detail::MemorySource;
using score_detail::MethodSeries;
using score_detail::OwningMemorySource;
using score_detail::PairInfo;
using score_detail::TrialSource;
// Per joint, the methods the estimates did not run on it and why (in method-name order).
using SkippedByJoint = std::map<std::string, std::map<std::string, std::string>>;

namespace {

struct ScoredSpan {
  bool whole_trial = false;
  std::vector<std::string> phases;
  std::string Text() const {
    if (whole_trial) return "the whole trial";
    std::string s;
    for (const auto& p : phases) s += (s.empty() ? "" : ", ") + p;
    return phases.size() == 1 && phases[0] == dataset::kPhaseWalking
               ? "the walking phases"
               : "the scored phases (" + s + ")";
  }
};

struct TrialScore {
  std::string subject, trial;
  std::vector<RmseRow> rmse;
  std::vector<CorrectionErrorRow> correction_error;
  // per pair index, per method index (methods + "ideal" last): the trial's mean correction (none
  // where the method was not run on the pair)
  std::vector<std::vector<std::optional<Quat>>> mean_correction;
  std::set<std::string> left_out;  // metrics the estimates do not allow, in words
  std::vector<OrientationRow> orientation;
  bool has_omc = false;            // the trial has omc_angles.csv
  std::vector<RmseRow> omc_error;  // the OMC against the truth
};

// In [-180, 180] already, remainder returns d itself (its quotient rounds to 0, to even at +-180).
double WrapDeg(double d) { return d >= -180.0 && d <= 180.0 ? d : std::remainder(d, 360.0); }

TrialScore ScoreTrial(const dataset::Manifest& m, const dataset::TrialInfo& info,
                      const std::string& subject, const std::vector<PairInfo>& pairs,
                      const std::vector<std::string>& methods, const ScoredSpan& span,
                      const TrialSource& src) {
  const dataset::TrialData td = dataset::ReadTrial(m, info);
  const std::string angles_file = (info.dir / "angles.csv").string();
  const auto& t = td.angles.Col("t_s");
  std::vector<std::size_t> walk;  // the scored samples
  if (span.whole_trial) {
    for (std::size_t i = 0; i < t.size(); ++i) walk.push_back(i);
  }
  for (std::size_t i = 0; i < t.size() && !span.whole_trial; ++i) {
    const bool in = std::any_of(td.phases.begin(), td.phases.end(), [&](const dataset::Phase& ph) {
      return std::find(span.phases.begin(), span.phases.end(), ph.label) != span.phases.end() &&
             t[i] >= ph.t_start_s && t[i] <= ph.t_end_s;
    });
    if (in) walk.push_back(i);
  }
  if (walk.empty()) {
    throw dataset::FormatError(fmt::format("{}: no samples in the scored phases ({})",
                                           (info.dir / "phases.csv").string(), span.Text()));
  }
  TrialScore out;
  out.subject = subject;
  out.trial = info.id;
  // The optical reference at the scored samples (OMC samples at its own rate, angles.csv at the
  // IMUs'): per angle column, aligned with `walk`.
  out.has_omc = td.omc_angles.rows() > 0;
  std::map<std::string, std::vector<double>> omc;
  std::vector<RmseRow> omc_rmse;  // appended after the truth's rows
  if (out.has_omc) {
    const std::string omc_file = (info.dir / "omc_angles.csv").string();
    const auto& t_omc = td.omc_angles.Col("t_s");
    std::vector<double> t_walk;
    for (const std::size_t i : walk) t_walk.push_back(t[i]);
    for (const auto& p : pairs) {
      for (const auto& axis : p.pair.axis_names) {
        const std::string col = fmt::format("{}_{}_deg", p.pair.joint, axis);
        // Unwrapped, so that the interpolation never crosses a +-180 deg jump.
        std::vector<double> y = td.omc_angles.Col(col);
        for (std::size_t i = 1; i < y.size(); ++i) y[i] = y[i - 1] + WrapDeg(y[i] - y[i - 1]);
        std::vector<double> at = InterpolateCubic(t_omc, y, t_walk);
        for (std::size_t w = 0; w < at.size(); ++w) {
          if (std::isnan(at[w])) {
            throw dataset::FormatError(fmt::format(
                "{}: column '{}': t_s covers {} to {} s (at least two rows), but the scored sample "
                "at {} s of {} is outside it",
                omc_file, col, t_omc.empty() ? 0.0 : t_omc.front(),
                t_omc.empty() ? 0.0 : t_omc.back(), dataset::FormatNumber(t_walk[w]), angles_file));
          }
        }
        const auto& truth = td.angles.Col(col);
        double ss = 0.0;
        for (std::size_t w = 0; w < walk.size(); ++w)
          ss += std::pow(WrapDeg(at[w] - truth[walk[w]]), 2);
        out.omc_error.push_back({subject, info.id, p.pair.joint, axis, "omc",
                                 std::sqrt(ss / static_cast<double>(walk.size())),
                                 kReferenceTruth});
        omc[col] = std::move(at);
      }
    }
  }
  std::map<std::string, std::vector<Quat>> q_ES, q_WS;
  // The estimates' orientations, where they have them (another program's estimates may carry joint
  // angles alone).
  auto has_orientation = [&](const std::string& imu) { return src.HasOrientation(imu); };
  auto orientation = [&](const std::string& imu) -> const std::vector<Quat>& {
    if (!q_ES.count(imu)) {
      q_ES[imu] = src.Orientation(imu, t, angles_file);
      if (!td.truth.count(imu)) {
        throw dataset::FormatError(fmt::format("{}: missing (scoring needs the simulated truth)",
                                               (info.dir / ("truth_" + imu + ".csv")).string()));
      }
      q_WS[imu] = QuatSeries(CheckSampleTimes(td.truth.at(imu), t, angles_file), "q_WS");
    }
    return q_ES[imu];
  };
  // Each IMU's orientation estimate against the simulated q_WS (BROAD's metric) over the scored
  // samples.
  std::vector<bool> scored(t.size(), false);
  for (const std::size_t i : walk) scored[i] = true;
  for (const auto& imu : m.ImuNames()) {
    if (!has_orientation(imu)) continue;
    const auto& q = orientation(imu);
    out.orientation.push_back({subject, info.id, imu, BroadError(q, q_WS.at(imu), scored)});
  }
  for (const auto& p : pairs) {
    // The ideal correction needs both IMUs' estimated orientations.
    const bool with_ideal = has_orientation(p.pair.proximal) && has_orientation(p.pair.distal);
    std::vector<Quat> ideal;
    if (with_ideal) {
      const auto& q_E1S1 = orientation(p.pair.proximal);
      const auto& q_E2S2 = orientation(p.pair.distal);
      const auto& q_WS1 = q_WS.at(p.pair.proximal);
      const auto& q_WS2 = q_WS.at(p.pair.distal);
      ideal.resize(t.size());
      for (std::size_t i = 0; i < t.size(); ++i)
        ideal[i] = rfu::IdealCorrection(q_E1S1[i], q_WS1[i], q_WS2[i], q_E2S2[i]);
    } else {
      out.left_out.insert(
          fmt::format("{}: no orientation_{}.csv / orientation_{}.csv: no ideal correction, so no "
                      "correction error and no dispersion of the ideal",
                      p.pair.joint, p.pair.proximal, p.pair.distal));
    }
    std::vector<std::optional<Quat>> means;
    for (const auto& method : methods) {
      if (p.Skipped(method)) {
        means.push_back(std::nullopt);
        continue;
      }
      const MethodSeries e = src.Method(p, method, t, angles_file);
      for (std::size_t k = 0; k < p.pair.axis_names.size(); ++k) {
        const auto& est = e.angles_deg[k];
        const auto& truth =
            td.angles.Col(fmt::format("{}_{}_deg", p.pair.joint, p.pair.axis_names[k]));
        double ss = 0.0;
        for (const std::size_t i : walk) ss += std::pow(WrapDeg(est[i] - truth[i]), 2);
        out.rmse.push_back({subject, info.id, p.pair.joint, p.pair.axis_names[k], method,
                            std::sqrt(ss / static_cast<double>(walk.size()))});
        if (!out.has_omc) continue;
        const auto& ref = omc.at(fmt::format("{}_{}_deg", p.pair.joint, p.pair.axis_names[k]));
        double so = 0.0;
        for (std::size_t w = 0; w < walk.size(); ++w)
          so += std::pow(WrapDeg(est[walk[w]] - ref[w]), 2);
        omc_rmse.push_back({subject, info.id, p.pair.joint, p.pair.axis_names[k], method,
                            std::sqrt(so / static_cast<double>(walk.size())), kReferenceOmc});
      }
      if (e.q_E1E2.empty()) {
        out.left_out.insert(
            fmt::format("{} {}: no q_E1E2 columns: no correction error and no dispersion",
                        p.pair.joint, method));
        means.push_back(std::nullopt);
        continue;
      }
      const std::vector<Quat>& q = e.q_E1E2;
      std::vector<Quat> walking_q;
      walking_q.reserve(walk.size());
      for (const std::size_t i : walk) walking_q.push_back(q[i]);
      means.push_back(MarkleyMean(walking_q));
      if (!with_ideal) continue;
      double sum = 0.0, ss = 0.0;
      for (const std::size_t i : walk) {
        const double d = rfu::RadToDeg(rfu::AngleBetween(q[i], ideal[i]));
        sum += d;
        ss += d * d;
      }
      const double n = static_cast<double>(walk.size());
      out.correction_error.push_back(
          {subject, info.id, p.pair.joint, method, sum / n, std::sqrt(ss / n)});
    }
    if (with_ideal) {
      std::vector<Quat> walking_ideal;
      for (const std::size_t i : walk) walking_ideal.push_back(ideal[i]);
      means.push_back(MarkleyMean(walking_ideal));
    } else {
      means.push_back(std::nullopt);
    }
    out.mean_correction.push_back(std::move(means));
  }
  out.rmse.insert(out.rmse.end(), omc_rmse.begin(), omc_rmse.end());
  return out;
}

}  // namespace

namespace {

// What is scored of a dataset (its pairs and span), from its manifest: a rig's score_phases (its
// whole trial if it lists none), else the walking phase.
ScoredSpan SpanOf(const dataset::Manifest& m) {
  if (m.pairs.empty()) {
    throw dataset::FormatError(
        fmt::format("{}: field 'pairs': missing: score needs a walking or rig dataset with "
                    "joint angles (model '{}'; for the gimbal use 'rfulab study')",
                    m.file().string(), m.model.name));
  }
  ScoredSpan span;
  if (m.model.kind == dataset::ModelKind::kRig) {
    span.phases = m.score_phases;
    span.whole_trial = span.phases.empty();
  } else {
    span.phases = {dataset::kPhaseWalking};
  }
  return span;
}

// Scores every trial of `m` from `source` (per trial) and aggregates; `r` holds the methods and
// heading_scored, `skipped` the methods not run per joint.
ScoreResult ScoreAll(
    const dataset::Manifest& m, const ScoredSpan& span, ScoreResult r,
    const SkippedByJoint& skipped,
    const std::function<std::unique_ptr<TrialSource>(const dataset::TrialInfo&)>& source,
    const ScoreOptions& o) {
  r.scored = span.Text();
  std::vector<PairInfo> pairs;
  for (const dataset::JointPair& p : m.pairs) {
    PairInfo info{p, false, {}};
    if (skipped.count(p.joint)) {
      for (const auto& [method, status] : skipped.at(p.joint))
        info.skipped.push_back({method, status});
    }
    for (const auto& k : info.skipped) r.skipped.push_back({p.joint, k.method, k.status});
    pairs.push_back(info);
    r.joints.push_back(p.joint);
    r.joint_axes.push_back({p.axis_names.begin(), p.axis_names.end()});
  }
  std::vector<TrialScore> scores(m.trials.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  rfu::ParallelFor(static_cast<int>(m.trials.size()), o.jobs, [&](int k) {
    const auto& info = m.trials[static_cast<std::size_t>(k)];
    const std::unique_ptr<TrialSource> src = source(info);
    scores[static_cast<std::size_t>(k)] =
        ScoreTrial(m, info, info.subject.value_or("s"), pairs, r.methods, span, *src);
    const int d = ++done;
    if (o.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(d, static_cast<int>(m.trials.size()));
    }
  });
  // Subjects in first-appearance order.
  std::vector<std::string> subjects;
  for (const auto& s : scores) {
    if (std::find(subjects.begin(), subjects.end(), s.subject) == subjects.end())
      subjects.push_back(s.subject);
    r.rmse.insert(r.rmse.end(), s.rmse.begin(), s.rmse.end());
    r.correction_error.insert(r.correction_error.end(), s.correction_error.begin(),
                              s.correction_error.end());
    r.orientation.insert(r.orientation.end(), s.orientation.begin(), s.orientation.end());
    for (const auto& note : s.left_out) {
      if (std::find(r.left_out.begin(), r.left_out.end(), note) == r.left_out.end())
        r.left_out.push_back(note);
    }
  }
  r.subjects = static_cast<int>(subjects.size());
  r.trials = static_cast<int>(scores.size());
  // The OMC: every trial or none (a reference for some trials only would mix two Table 1s).
  const auto with_omc =
      std::count_if(scores.begin(), scores.end(), [](const TrialScore& s) { return s.has_omc; });
  if (with_omc > 0 && with_omc < static_cast<long>(scores.size())) {
    const auto lacking =
        std::find_if(scores.begin(), scores.end(), [](const TrialScore& s) { return !s.has_omc; });
    throw dataset::FormatError(fmt::format(
        "{}: trial '{}' has no omc_angles.csv, but {} of the {} trials have one (an optical "
        "reference for some trials only)",
        m.file().string(), lacking->trial, with_omc, scores.size()));
  }
  r.has_omc = with_omc > 0;
  for (const auto& s : scores)
    r.omc_error.insert(r.omc_error.end(), s.omc_error.begin(), s.omc_error.end());
  // Per subject, the mean over its trials of the rows of `rows` for one cell (none: skipped).
  auto per_subject = [&](const std::vector<RmseRow>& rows, const std::string& reference,
                         const std::string& joint, const std::string& axis,
                         const std::string& method) {
    std::vector<double> out;
    for (const auto& s : subjects) {
      std::vector<double> v;
      for (const auto& row : rows) {
        if (row.subject == s && row.joint == joint && row.axis == axis && row.method == method &&
            row.reference == reference) {
          v.push_back(row.rmse_deg);
        }
      }
      if (!v.empty()) out.push_back(Mean(v));
    }
    return out;
  };
  auto cell = [](const std::string& joint, const std::string& axis, const std::string& method,
                 const std::vector<double>& per_subject_means) {
    return Table1Cell{joint,
                      axis,
                      method,
                      Mean(per_subject_means),
                      SampleSd(per_subject_means),
                      static_cast<int>(per_subject_means.size())};
  };
  // Table 1 and ANOVA: per-subject means over trials, per joint/axis/method.
  for (std::size_t ji = 0; ji < r.joints.size(); ++ji) {
    const std::string& joint = r.joints[ji];
    std::vector<std::string> run;  // the methods scored on this joint
    for (const auto& method : r.methods) {
      if (!pairs[ji].Skipped(method)) run.push_back(method);
    }
    for (const auto& axis : r.joint_axes[ji]) {
      std::vector<std::vector<double>> groups, groups_omc;
      for (const auto& method : run) {
        const std::vector<double> v = per_subject(r.rmse, kReferenceTruth, joint, axis, method);
        r.table1.push_back(cell(joint, axis, method, v));
        groups.push_back(v);
        if (r.has_omc) {
          groups_omc.push_back(per_subject(r.rmse, kReferenceOmc, joint, axis, method));
          r.table1_omc.push_back(cell(joint, axis, method, groups_omc.back()));
        }
      }
      auto anova = [&](const std::vector<std::vector<double>>& g, const char* reference) {
        AnovaRow ar{joint, axis, reference, run, OneWayAnova(g), {}};
        if (ar.anova.defined()) ar.posthoc = BonferroniPairwise(g, ar.anova);
        return ar;
      };
      r.anova.push_back(anova(groups, kReferenceTruth));
      if (r.has_omc) r.anova_omc.push_back(anova(groups_omc, kReferenceOmc));
      if (r.has_omc) {
        r.omc_error_table.push_back(cell(
            joint, axis, "omc", per_subject(r.omc_error, kReferenceTruth, joint, axis, "omc")));
      }
    }
  }
  // Dispersion, per pair and pooled; methods then "ideal".
  std::vector<std::string> disp_methods = r.methods;
  disp_methods.push_back("ideal");
  for (std::size_t mi = 0; mi < disp_methods.size(); ++mi) {
    std::vector<std::vector<Quat>> pooled;
    for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
      std::vector<std::vector<Quat>> by_subject;
      for (const auto& s : subjects) {
        std::vector<Quat> q;
        for (const auto& ts : scores) {
          if (ts.subject == s && ts.mean_correction[pi][mi])
            q.push_back(*ts.mean_correction[pi][mi]);
        }
        by_subject.push_back(q);
        pooled.push_back(q);
      }
      r.dispersion.push_back({pairs[pi].pair.joint, disp_methods[mi], DispersionOf(by_subject)});
    }
    r.dispersion.push_back({"all", disp_methods[mi], DispersionOf(pooled)});
  }
  return r;
}

}  // namespace

namespace {

// The result's dataset-level part from the estimates' (methods, the heading's scoring) and the
// methods not run per joint.
ScoreResult HeaderResult(const DatasetEstimates& header, SkippedByJoint* skipped) {
  ScoreResult r;
  r.heading_scored = !rfu::IsMagnetometerFree(header.filter);
  r.methods = header.methods;
  for (const EstimatesPair& p : header.pairs) {
    for (const auto& k : p.skipped) (*skipped)[p.pair.joint].emplace(k.method, k.status);
  }
  return r;
}

}  // namespace

ScoreResult ScoreEstimates(const fs::path& dataset_dir, const fs::path& estimates_dir,
                           const ScoreOptions& o) {
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  const ScoredSpan span = SpanOf(m);
  const EstimatesDir e = OpenEstimates(estimates_dir);
  SkippedByJoint skipped;  // by joint, from the estimates
  ScoreResult r = HeaderResult(e.header, &skipped);
  r.per_block = std::any_of(m.trials.begin(), m.trials.end(),
                            [](const dataset::TrialInfo& t) { return !t.calibration_pre.empty(); });
  for (const auto& info : m.trials) {
    if (!e.FindTrial(info.id)) {
      throw dataset::FormatError(
          fmt::format("{}: field 'trials': trial '{}' of {} is missing (estimates of another "
                      "dataset?)",
                      (estimates_dir / "manifest.json").string(), info.id, m.file().string()));
    }
  }
  return ScoreAll(
      m, span, std::move(r), skipped,
      [&](const dataset::TrialInfo& info) {
        return std::make_unique<FileSource>(e, *e.FindTrial(info.id));
      },
      o);
}

ScoreResult ScoreEstimates(const dataset::Manifest& m, const DatasetEstimates& estimates,
                           const ScoreOptions& o) {
  const ScoredSpan span = SpanOf(m);
  SkippedByJoint skipped;
  ScoreResult r = HeaderResult(estimates, &skipped);
  std::map<std::string, const TrialEstimates*> by_id;
  for (const TrialEstimates& t : estimates.trials) by_id[t.trial] = &t;
  for (const auto& info : m.trials) {
    if (!by_id.count(info.id)) {
      throw dataset::FormatError(fmt::format(
          "estimates in memory: trial '{}' of {} is missing (estimates of another dataset?)",
          info.id, m.file().string()));
    }
  }
  return ScoreAll(
      m, span, std::move(r), skipped,
      [&](const dataset::TrialInfo& info) {
        return std::make_unique<MemorySource>(*by_id.at(info.id));
      },
      o);
}

ScoreResult ScoreEstimates(const dataset::Manifest& m, const DatasetEstimates& header,
                           const std::function<TrialEstimates(const dataset::TrialInfo&)>& estimate,
                           const ScoreOptions& o) {
  const ScoredSpan span = SpanOf(m);
  SkippedByJoint skipped;
  ScoreResult r = HeaderResult(header, &skipped);
  return ScoreAll(
      m, span, std::move(r), skipped,
      [&](const dataset::TrialInfo& info) -> std::unique_ptr<TrialSource> {
        TrialEstimates t = estimate(info);
        if (t.trial != info.id) {
          throw dataset::FormatError(
              fmt::format("estimates on demand: trial '{}' of {} was given the estimates of '{}'",
                          info.id, m.file().string(), t.trial));
        }
        return std::make_unique<OwningMemorySource>(std::move(t));
      },
      o);
}

ScoreResult RunScore(const fs::path& dataset_dir, const fs::path& estimates_dir,
                     const fs::path& out_dir, bool overwrite, const ScoreOptions& options) {
  ScoreResult r = ScoreEstimates(dataset_dir, estimates_dir, options);
  dataset::StagedDir staged(out_dir, overwrite);
  WriteScore(r, staged.path());
  staged.Commit();
  return r;
}

}  // namespace eval
