#include "common/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace drc::stats {
namespace {

// Reference values computed exactly (rational arithmetic with Python's math.comb and
// fractions.Fraction) and, for Wilson, from the closed form. The functions work in log space, so
// they match to rounding (1e-12), not bit for bit.

TEST(MeanAndSampleStdTest, KnownValues) {
  const MeanStd none = MeanAndSampleStd({});
  EXPECT_EQ(none.mean, 0.0);
  EXPECT_EQ(none.std, 0.0);
  const MeanStd one = MeanAndSampleStd({0.25});
  EXPECT_EQ(one.mean, 0.25);
  EXPECT_EQ(one.std, 0.0);
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, squared deviations 32, sample variance 32 / 7.
  const MeanStd eight = MeanAndSampleStd({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_DOUBLE_EQ(eight.mean, 5.0);
  EXPECT_NEAR(eight.std, std::sqrt(32.0 / 7.0), 1e-12);
  // Floating-point sums depend on their order; this one does not.
  const std::vector<double> rates = {0.1, 0.7, 0.2, 1e-17, 0.3, 0.123456789, 0.9};
  std::vector<double> reversed(rates.rbegin(), rates.rend());
  EXPECT_EQ(MeanAndSampleStd(rates).mean, MeanAndSampleStd(reversed).mean);
  EXPECT_EQ(MeanAndSampleStd(rates).std, MeanAndSampleStd(reversed).std);
}

TEST(WilsonIntervalTest, KnownValues) {
  Interval none = WilsonInterval(0, 10);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.2775328, 1e-6);
  Interval half = WilsonInterval(5, 10);
  EXPECT_NEAR(half.low, 0.2365931, 1e-6);
  EXPECT_NEAR(half.high, 0.7634069, 1e-6);
  Interval all = WilsonInterval(20, 20);
  EXPECT_NEAR(all.low, 0.8388748, 1e-6);
  EXPECT_EQ(all.high, 1.0);
  Interval most = WilsonInterval(17, 20);
  EXPECT_NEAR(most.low, 0.6395811, 1e-6);
  EXPECT_NEAR(most.high, 0.9476313, 1e-6);
}

TEST(WilsonIntervalTest, NoTrialsIsTheWholeRange) {
  Interval unknown = WilsonInterval(0, 0);
  EXPECT_EQ(unknown.low, 0.0);
  EXPECT_EQ(unknown.high, 1.0);
}

TEST(WilsonIntervalTest, WiderForHigherConfidence) {
  Interval narrow = WilsonInterval(5, 10, 1.0);
  Interval wide = WilsonInterval(5, 10);
  EXPECT_GT(narrow.low, wide.low);
  EXPECT_LT(narrow.high, wide.high);
}

TEST(BinomialTwoSidedPTest, KnownValues) {
  EXPECT_NEAR(BinomialTwoSidedP(0, 5), 0.0625, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(5, 5), 0.0625, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(3, 10), 0.34375, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(7, 10), 0.34375, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(5, 10), 1.0, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(7, 20), 0.26317596435546875, 1e-12);
  EXPECT_NEAR(BinomialTwoSidedP(0, 0), 1.0, 1e-12);
}

TEST(BinomialTwoSidedPTest, LargeNStaysAccurate) {
  EXPECT_NEAR(BinomialTwoSidedP(400, 1000) / 2.7284641560660184e-10, 1.0, 1e-9);
  EXPECT_NEAR(BinomialTwoSidedP(1450, 3000), 0.07066904481175774, 1e-10);
  // 2^-2999 is below the smallest double: the p-value underflows to 0, never to NaN.
  EXPECT_EQ(BinomialTwoSidedP(0, 3000), 0.0);
}

TEST(McNemarExactPTest, UsesOnlyTheDiscordantPairs) {
  EXPECT_NEAR(McNemarExactP({.both = 5, .only_a = 0, .only_b = 10, .neither = 5}), 0.001953125,
              1e-12);
  EXPECT_NEAR(McNemarExactP({.both = 0, .only_a = 10, .only_b = 0, .neither = 0}), 0.001953125,
              1e-12);
  EXPECT_NEAR(McNemarExactP({.both = 7, .only_a = 3, .only_b = 7, .neither = 3}), 0.34375, 1e-12);
}

TEST(McNemarExactPTest, NoDiscordantPairsIsOne) {
  EXPECT_NEAR(McNemarExactP({.both = 12, .only_a = 0, .only_b = 0, .neither = 8}), 1.0, 1e-12);
  EXPECT_NEAR(McNemarExactP({}), 1.0, 1e-12);
}

TEST(FisherExactTwoSidedPTest, KnownValues) {
  EXPECT_NEAR(FisherExactTwoSidedP(25, 60, 9, 60), 0.00210885357609406, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(9, 60, 25, 60), 0.00210885357609406, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(3, 10, 8, 10), 0.06977851869492736, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(0, 5, 5, 5), 0.007936507936507936, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(1, 20, 12, 20), 0.00043162501449486987, 1e-13);
  EXPECT_NEAR(FisherExactTwoSidedP(13, 40, 30, 40), 0.00027704552135084706, 1e-13);
}

TEST(FisherExactTwoSidedPTest, EqualGroupsAndEmptyGroupsGiveOne) {
  EXPECT_NEAR(FisherExactTwoSidedP(10, 20, 10, 20), 1.0, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(2, 4, 0, 0), 1.0, 1e-12);
  EXPECT_NEAR(FisherExactTwoSidedP(0, 20, 0, 20), 1.0, 1e-12);
}

// J counted pair by pair, the definition the one-pass count must agree with.
double BruteForceJ(const std::vector<std::vector<double>>& groups) {
  double j = 0.0;
  for (size_t a = 0; a < groups.size(); ++a) {
    for (size_t b = a + 1; b < groups.size(); ++b) {
      for (double x : groups[a]) {
        for (double y : groups[b]) j += x < y ? 1.0 : x == y ? 0.5 : 0.0;
      }
    }
  }
  return j;
}

TEST(JonckheereTerpstraTest, StatisticMatchesItsDefinitionWithTies) {
  const std::vector<std::vector<double>> groups = {
      {0.0, 0.3, 0.3, 0.5}, {0.0, 0.0, 0.2, 0.3, 0.9}, {0.1, 0.3, 0.0}};
  const TrendTest t = JonckheereTerpstra(groups, 10);
  EXPECT_DOUBLE_EQ(t.j, BruteForceJ(groups));
  EXPECT_DOUBLE_EQ(t.expected_j, (12.0 * 12.0 - (16.0 + 25.0 + 9.0)) / 4.0);
  EXPECT_EQ(t.permutations, 10);
}

TEST(JonckheereTerpstraTest, TwoGroupsIsMannWhitneyWithItsExactP) {
  // Every value of the second group above the first: U = 9 of 9; exactly 2 of the 20 equally
  // likely splits are as extreme, so the exact two-sided p is 0.1.
  const TrendTest t = JonckheereTerpstra({{1, 2, 3}, {4, 5, 6}}, 40000);
  EXPECT_DOUBLE_EQ(t.j, 9.0);
  EXPECT_DOUBLE_EQ(t.expected_j, 4.5);
  EXPECT_NEAR(t.p_two_sided, 0.1, 0.01);
}

TEST(JonckheereTerpstraTest, AFallingTrendIsBelowItsExpectationAndSignificant) {
  const std::vector<std::vector<double>> rounds = {{0.5, 0.45, 0.4, 0.6, 0.55, 0.42, 0.48, 0.52},
                                                   {0.3, 0.35, 0.25, 0.4, 0.32, 0.28, 0.38, 0.33},
                                                   {0.1, 0.05, 0.2, 0.15, 0.0, 0.12, 0.08, 0.18}};
  const TrendTest t = JonckheereTerpstra(rounds);
  EXPECT_LT(t.j, t.expected_j);
  EXPECT_LT(t.p_two_sided, 0.001);
  EXPECT_GT(t.p_two_sided, 0.0);
}

TEST(JonckheereTerpstraTest, NoOrderGivesOneAndTheSameSeedTheSameP) {
  EXPECT_DOUBLE_EQ(JonckheereTerpstra({{0.2, 0.2}, {0.2, 0.2, 0.2}}).p_two_sided, 1.0);
  const std::vector<std::vector<double>> mixed = {{0.1, 0.4, 0.2}, {0.3, 0.0, 0.5}, {0.25}};
  EXPECT_EQ(JonckheereTerpstra(mixed, 500, 7).p_two_sided,
            JonckheereTerpstra(mixed, 500, 7).p_two_sided);
}

TEST(JonckheereTerpstraTest, FewerThanTwoNonEmptyGroupsGiveOne) {
  EXPECT_DOUBLE_EQ(JonckheereTerpstra({{0.1, 0.2}, {}}).p_two_sided, 1.0);
  EXPECT_DOUBLE_EQ(JonckheereTerpstra({}).p_two_sided, 1.0);
}

TEST(StatsDeathTest, CountsOutOfRangeAbort) {
  EXPECT_DEATH(WilsonInterval(11, 10), "invalid counts");
  EXPECT_DEATH(BinomialTwoSidedP(-1, 3), "invalid counts");
  EXPECT_DEATH(FisherExactTwoSidedP(1, 0, 0, 1), "invalid counts");
  EXPECT_DEATH(JonckheereTerpstra({{1.0}, {2.0}}, 0), "invalid counts");
}

}  // namespace
}  // namespace drc::stats
