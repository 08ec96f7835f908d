#pragma once
// Private to the scoring (score.cc): where one trial's estimates come from, an estimates
// directory's files (any program's, read through eval/estimates_files.h) or estimates in memory.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "eval/estimates.h"
#include "eval/estimates_files.h"

namespace eval::score_detail {
using rfu::Quat;

// A scored pair: the dataset's pair (its axis_names: the angle columns <joint>_<axis>_deg) and the
// methods the estimates did not run on it (not_hinge).
using PairInfo = EstimatesPair;

// One method's series on a pair, as scored.
struct MethodSeries {
  std::array<std::vector<double>, 3> angles_deg;  // per axis (the pair's axes), per sample
  std::vector<Quat> q_E1E2;                       // per sample; empty where the estimates have none
};

// Where one trial's estimates come from: an estimates directory's files (any program's) or
// EstimateDataset's values in memory. Every series is checked against the dataset's sample times
// `t` (angles.csv, `t_file`).
class TrialSource {
 public:
  virtual ~TrialSource() = default;
  virtual bool HasOrientation(const std::string& imu) const = 0;
  virtual std::vector<Quat> Orientation(const std::string& imu, const std::vector<double>& t,
                                        const std::string& t_file) const = 0;
  virtual MethodSeries Method(const PairInfo& pair, const std::string& method,
                              const std::vector<double>& t, const std::string& t_file) const = 0;
};

// An estimates directory's files (any program's): each table read when it is scored.
class FileSource : public TrialSource {
 public:
  FileSource(const EstimatesDir& e, const EstimatesDir::Trial& trial) : e_(e), trial_(trial) {}
  bool HasOrientation(const std::string& imu) const override {
    return eval::HasOrientation(e_, trial_, imu);
  }
  std::vector<Quat> Orientation(const std::string& imu, const std::vector<double>& t,
                                const std::string& t_file) const override {
    return ReadOrientation(e_, trial_, imu, {&t, t_file}).q_ES;
  }
  MethodSeries Method(const PairInfo& p, const std::string& method, const std::vector<double>& t,
                      const std::string& t_file) const override {
    MethodEstimate me = ReadMethod(e_, trial_, p, method, nullptr, {&t, t_file});
    MethodSeries out;
    for (std::size_t k = 0; k < 3; ++k) {
      out.angles_deg[k].resize(me.angles_deg.size());
      for (std::size_t i = 0; i < me.angles_deg.size(); ++i)
        out.angles_deg[k][i] = me.angles_deg[i][k];
    }
    out.q_E1E2 = std::move(me.q_E1E2);
    return out;
  }

 private:
  const EstimatesDir& e_;
  const EstimatesDir::Trial& trial_;
};

class MemorySource : public TrialSource {
 public:
  explicit MemorySource(const TrialEstimates& t) : t_(t) {}
  bool HasOrientation(const std::string& imu) const override {
    return t_.Orientation(imu) != nullptr;
  }
  std::vector<Quat> Orientation(const std::string& imu, const std::vector<double>& t,
                                const std::string& t_file) const override {
    const OrientationEstimate& o = *t_.Orientation(imu);
    Check(o.t_s, t, t_file, "orientation of IMU '" + imu + "'");
    std::vector<Quat> q(o.q_ES.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = AsWritten(o.q_ES[i]);
    return q;
  }
  MethodSeries Method(const PairInfo& p, const std::string& method, const std::vector<double>& t,
                      const std::string& t_file) const override {
    const auto pe = std::find_if(t_.pairs.begin(), t_.pairs.end(),
                                 [&](const PairEstimates& x) { return x.joint == p.pair.joint; });
    if (pe == t_.pairs.end()) Bad(fmt::format("no estimates of pair '{}'", p.pair.joint));
    const auto me = std::find_if(pe->methods.begin(), pe->methods.end(),
                                 [&](const MethodEstimate& x) { return x.method == method; });
    if (me == pe->methods.end() || !me->run())
      Bad(fmt::format("pair '{}': method '{}' was not run", p.pair.joint, method));
    if (!pe->angles || me->angles_deg.size() != pe->t_s.size() ||
        !std::equal(p.pair.axis_names.begin(), p.pair.axis_names.end(), pe->axis_names.begin(),
                    pe->axis_names.end())) {
      Bad(
          fmt::format("pair '{}': method '{}': no joint angles about the dataset's axes (both "
                      "IMUs aligned)",
                      p.pair.joint, method));
    }
    const std::string what = fmt::format("pair '{}' method '{}'", p.pair.joint, method);
    Check(pe->t_s, t, t_file, what);
    MethodSeries out;
    for (std::size_t k = 0; k < 3; ++k) {
      out.angles_deg[k].resize(me->angles_deg.size());
      for (std::size_t i = 0; i < me->angles_deg.size(); ++i)
        out.angles_deg[k][i] = me->angles_deg[i][k];
    }
    if (!me->q_E1E2.empty() && me->q_E1E2.size() != t.size())
      Bad(fmt::format("{}: {} corrections for {} samples", what, me->q_E1E2.size(), t.size()));
    out.q_E1E2.resize(me->q_E1E2.size());
    for (std::size_t i = 0; i < out.q_E1E2.size(); ++i) out.q_E1E2[i] = AsWritten(me->q_E1E2[i]);
    return out;
  }

 private:
  [[noreturn]] void Bad(const std::string& what) const {
    throw dataset::FormatError(fmt::format("estimates of trial '{}': {}", t_.trial, what));
  }
  // The same check as CheckSampleTimes() for the files.
  void Check(const std::vector<double>& ts, const std::vector<double>& t_ref,
             const std::string& t_file, const std::string& what) const {
    if (ts.size() != t_ref.size()) {
      Bad(fmt::format("{}: {} samples, but {} has {} (estimates of another dataset?)", what,
                      ts.size(), t_file, t_ref.size()));
    }
    for (std::size_t i = 0; i < ts.size(); ++i) {
      if (std::abs(ts[i] - t_ref[i]) > 1e-9) {
        Bad(fmt::format("{}: sample {}: t_s {} differs from {}'s {}", what, i,
                        dataset::FormatNumber(ts[i]), t_file, dataset::FormatNumber(t_ref[i])));
      }
    }
  }
  const TrialEstimates& t_;
};

// A MemorySource that owns its trial's estimates (base from member: OwnedEstimates is declared
// first, so its estimates exist before MemorySource keeps a reference to them).
struct OwnedEstimates {
  TrialEstimates estimates;
};
class OwningMemorySource : private OwnedEstimates, public MemorySource {
 public:
  explicit OwningMemorySource(TrialEstimates t)
      : OwnedEstimates{std::move(t)}, MemorySource(OwnedEstimates::estimates) {}
};

}  // namespace eval::score_detail
