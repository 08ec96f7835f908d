#include "eval/stats.h"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

namespace eval {

double Mean(const std::vector<double>& x) {
  if (x.empty()) return 0.0;
  double s = 0.0;
  for (const double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double SampleSd(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double m = Mean(x);
  double s = 0.0;
  for (const double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

double Rms(const std::vector<double>& x) {
  if (x.empty()) return 0.0;
  double s = 0.0;
  for (const double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

const char* ToString(AnovaStatus status) {
  switch (status) {
    case AnovaStatus::kOk:
      return "ok";
    case AnovaStatus::kFewerThanTwoGroups:
      return "fewer_than_two_groups";
    case AnovaStatus::kNoWithinGroupFreedom:
      return "no_within_group_freedom";
    case AnovaStatus::kZeroWithinVariance:
      return "zero_within_variance";
  }
  return "unknown";
}

AnovaResult OneWayAnova(const std::vector<std::vector<double>>& groups) {
  AnovaResult r;
  std::size_t n = 0;
  double grand = 0.0;
  int k = 0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    ++k;
    n += g.size();
    for (const double v : g) grand += v;
  }
  if (k < 2) return r;
  r.status = AnovaStatus::kNoWithinGroupFreedom;
  if (n <= static_cast<std::size_t>(k)) return r;
  grand /= static_cast<double>(n);
  double ss_between = 0.0, ss_within = 0.0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    const double m = Mean(g);
    ss_between += static_cast<double>(g.size()) * (m - grand) * (m - grand);
    for (const double v : g) ss_within += (v - m) * (v - m);
  }
  r.df_between = k - 1;
  r.df_within = static_cast<int>(n) - k;
  r.ms_within = ss_within / r.df_within;
  r.status = AnovaStatus::kZeroWithinVariance;
  if (!(r.ms_within > 0.0)) return r;
  r.f = (ss_between / r.df_between) / r.ms_within;
  const boost::math::fisher_f_distribution<double> dist(r.df_between, r.df_within);
  r.p = boost::math::cdf(boost::math::complement(dist, r.f));
  r.status = AnovaStatus::kOk;
  return r;
}

std::vector<PairwiseResult> BonferroniPairwise(const std::vector<std::vector<double>>& groups,
                                               const AnovaResult& anova) {
  std::vector<PairwiseResult> out;
  const int k = static_cast<int>(groups.size());
  const int pairs = k * (k - 1) / 2;
  for (int a = 0; a < k; ++a) {
    for (int b = a + 1; b < k; ++b) {
      PairwiseResult p;
      p.a = a;
      p.b = b;
      const auto& ga = groups[static_cast<std::size_t>(a)];
      const auto& gb = groups[static_cast<std::size_t>(b)];
      p.mean_diff = Mean(ga) - Mean(gb);
      if (anova.defined() && !ga.empty() && !gb.empty()) {
        const double se = std::sqrt(anova.ms_within * (1.0 / static_cast<double>(ga.size()) +
                                                       1.0 / static_cast<double>(gb.size())));
        p.t = p.mean_diff / se;
        const boost::math::students_t_distribution<double> dist(anova.df_within);
        p.p_raw = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(p.t)));
        p.p_adjusted = std::min(1.0, p.p_raw * pairs);
      }
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace eval
