#pragma once
// Statistics for the evaluation: descriptive figures, one-way ANOVA and a post-hoc test.
// Distributions (F, Student's t) come from Boost.Math; nothing here hand-rolls a special function.

#include <string>
#include <vector>

namespace eval {

double Mean(const std::vector<double>& x);
// Sample standard deviation (n - 1); 0 for fewer than two values.
double SampleSd(const std::vector<double>& x);
double Rms(const std::vector<double>& x);

// Why an ANOVA has no F and p. In tables the f and p cells are then left empty and a status column
// says why (docs/evaluation.md); nothing is written as NaN.
enum class AnovaStatus {
  kOk,
  kFewerThanTwoGroups,    // fewer than two non-empty groups (e.g. one method scored)
  kNoWithinGroupFreedom,  // no more observations than groups (e.g. one subject per method)
  kZeroWithinVariance,    // every group constant: F is unbounded
};
// "ok", "fewer_than_two_groups", "no_within_group_freedom", "zero_within_variance".
const char* ToString(AnovaStatus status);

struct AnovaResult {
  double f = 0.0;  // meaningful only when defined()
  int df_between = 0;
  int df_within = 0;
  double p = 1.0;  // P(F >= f) under H0; meaningful only when defined()
  double ms_within = 0.0;
  AnovaStatus status = AnovaStatus::kFewerThanTwoGroups;
  bool defined() const { return status == AnovaStatus::kOk; }
};

// One-way ANOVA of k groups (each a vector of observations).
AnovaResult OneWayAnova(const std::vector<std::vector<double>>& groups);

struct PairwiseResult {
  int a = 0, b = 0;        // group indices
  double mean_diff = 0.0;  // mean(a) - mean(b)
  double t = 0.0;
  double p_raw = 1.0;       // two-sided, df = ANOVA's within-group df
  double p_adjusted = 1.0;  // Bonferroni: min(1, p_raw * number of pairs)
};

// Post-hoc: pairwise t-tests on the pooled ANOVA variance (Fisher's LSD statistic) with Bonferroni
// correction over all k(k-1)/2 pairs.
std::vector<PairwiseResult> BonferroniPairwise(const std::vector<std::vector<double>>& groups,
                                               const AnovaResult& anova);

inline constexpr const char* kPostHocName =
    "pairwise t-tests on the pooled ANOVA variance, Bonferroni-corrected";

}  // namespace eval
