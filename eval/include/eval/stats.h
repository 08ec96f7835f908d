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

struct AnovaResult {
  double f = 0.0;
  int df_between = 0;
  int df_within = 0;
  double p = 1.0;      // P(F >= f) under H0
  double ms_within = 0.0;
  bool defined = false;  // false when there are < 2 groups, no within-group freedom or zero variance
};

// One-way ANOVA of k groups (each a vector of observations).
AnovaResult OneWayAnova(const std::vector<std::vector<double>>& groups);

struct PairwiseResult {
  int a = 0, b = 0;         // group indices
  double mean_diff = 0.0;   // mean(a) - mean(b)
  double t = 0.0;
  double p_raw = 1.0;       // two-sided, df = ANOVA's within-group df
  double p_adjusted = 1.0;  // Bonferroni: min(1, p_raw * number of pairs)
};

// Post-hoc: pairwise t-tests on the pooled ANOVA variance (Fisher's LSD statistic) with Bonferroni
// correction over all k(k-1)/2 pairs.
std::vector<PairwiseResult> BonferroniPairwise(const std::vector<std::vector<double>>& groups,
                                               const AnovaResult& anova);

inline constexpr const char* kPostHocName = "pairwise t-tests on the pooled ANOVA variance, Bonferroni-corrected";

}  // namespace eval
