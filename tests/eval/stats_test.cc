// Statistics against closed forms: F(2, d2) and t(2) have elementary survival functions.

#include "eval/stats.h"

#include <cmath>

#include "test_util.h"

namespace {

TEST(Stats, DescriptiveFigures) {
  EXPECT_DOUBLE_EQ(eval::Mean({1, 2, 3, 6}), 3.0);
  EXPECT_DOUBLE_EQ(eval::SampleSd({2, 4, 4, 4, 5, 5, 7, 9}), std::sqrt(32.0 / 7.0));
  EXPECT_DOUBLE_EQ(eval::Rms({3, -4}), std::sqrt(12.5));
  EXPECT_EQ(eval::SampleSd({5}), 0.0);
}

TEST(Stats, OneWayAnovaMatchesHandComputationAndClosedFormP) {
  // Means 2, 5, 8; SS_between = 54 (df 2), SS_within = 6 (df 6) -> F = 27.
  // For F(2, d2): P(F > f) = (1 + 2 f / d2)^(-d2/2) = (1 + 9)^-3 = 1e-3.
  const auto r = eval::OneWayAnova({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}});
  ASSERT_TRUE(r.defined());
  EXPECT_DOUBLE_EQ(r.f, 27.0);
  EXPECT_EQ(r.df_between, 2);
  EXPECT_EQ(r.df_within, 6);
  EXPECT_NEAR(r.p, 1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(r.ms_within, 1.0);
}

TEST(Stats, AnovaOfIdenticalGroupsIsNotSignificantAndDegenerateCasesAreFlagged) {
  const auto same = eval::OneWayAnova({{1, 2, 3}, {1, 2, 3}});
  ASSERT_TRUE(same.defined());
  EXPECT_EQ(same.f, 0.0);
  EXPECT_NEAR(same.p, 1.0, 1e-12);
  using eval::AnovaStatus;
  EXPECT_EQ(eval::OneWayAnova({{1, 2, 3}}).status, AnovaStatus::kFewerThanTwoGroups);  // one group
  EXPECT_EQ(eval::OneWayAnova({{1, 2}, {}}).status,
            AnovaStatus::kFewerThanTwoGroups);  // one non-empty
  EXPECT_EQ(eval::OneWayAnova({{1}, {2}}).status, AnovaStatus::kNoWithinGroupFreedom);  // n = k
  EXPECT_EQ(eval::OneWayAnova({{1, 1}, {2, 2}}).status,
            AnovaStatus::kZeroWithinVariance);  // F unbounded
  EXPECT_FALSE(eval::OneWayAnova({{1, 1}, {2, 2}}).defined());
  EXPECT_STREQ(eval::ToString(AnovaStatus::kNoWithinGroupFreedom), "no_within_group_freedom");
}

TEST(Stats, BonferroniPairwiseMatchesTheTwoDegreeOfFreedomClosedForm) {
  // Two groups {0, 2}, {4, 6}: MS_within = 2 (df 2), t = (1 - 5) / sqrt(2 (1/2 + 1/2)) = -2 sqrt 2.
  // For t(2): P(|T| > t) = 1 - t / sqrt(2 + t^2) = 1 - sqrt(8/10).
  const std::vector<std::vector<double>> g = {{0, 2}, {4, 6}};
  const auto a = eval::OneWayAnova(g);
  const auto pairs = eval::BonferroniPairwise(g, a);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_NEAR(pairs[0].t, -2 * std::sqrt(2.0), 1e-12);
  const double p = 1 - std::sqrt(0.8);
  EXPECT_NEAR(pairs[0].p_raw, p, 1e-12);
  EXPECT_NEAR(pairs[0].p_adjusted, p, 1e-12);  // one pair: no correction
  EXPECT_NEAR(a.p, p, 1e-12);                  // F = t^2 for two groups
  // Three groups: three pairs, p multiplied by 3 (capped at 1).
  const auto three = eval::BonferroniPairwise({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}},
                                              eval::OneWayAnova({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}));
  ASSERT_EQ(three.size(), 3u);
  for (const auto& q : three) EXPECT_NEAR(q.p_adjusted, std::min(1.0, 3 * q.p_raw), 1e-15);
  EXPECT_EQ(three[1].a, 0);
  EXPECT_EQ(three[1].b, 2);
  EXPECT_DOUBLE_EQ(three[1].mean_diff, -6.0);
}

}  // namespace
