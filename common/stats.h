#ifndef DRC_COMMON_STATS_H_
#define DRC_COMMON_STATS_H_

// The statistics drc reports, in one place: the mean and sample standard deviation of per-episode
// rates (the server's GetStats, the experiment), and for success counts Wilson score intervals,
// the exact binomial sign test, McNemar's exact test for paired trials and Fisher's exact test
// for unpaired ones (the experiment's reports, drc-console stats), and for per-episode rates
// across rounds a permutation test of an ordered trend. Plain functions of their arguments; safe
// to call from any thread.

#include <cstdint>
#include <vector>

namespace drc::stats {

// The mean and the sample standard deviation (n - 1 in the denominator) of some values.
struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // 0 with fewer than two values
};
// {0, 0} for no values. The same values in any order give the same result, to the bit.
MeanStd MeanAndSampleStd(const std::vector<double>& values);

// A closed interval [low, high] within [0, 1].
struct Interval {
  double low = 0.0;
  double high = 1.0;
};

// The Wilson score interval of the success probability after `successes` out of `trials`
// (z = 1.96 gives the 95 % interval). {0, 1} when trials == 0. Requires
// 0 <= successes <= trials; aborts otherwise.
Interval WilsonInterval(int successes, int trials, double z = 1.959963984540054);

// The exact two-sided p-value of observing k successes out of n under Binomial(n, 0.5):
// min(1, 2 * min(P(X <= k), P(X >= k))). 1 when n == 0. Computed in log space, accurate for n
// up to many thousands. Requires 0 <= k <= n; aborts otherwise.
double BinomialTwoSidedP(int k, int n);

// Paired binary outcomes of two conditions A and B on the same trials (scenes).
struct PairedCounts {
  int both = 0;     // A and B succeeded.
  int only_a = 0;   // A succeeded, B failed.
  int only_b = 0;   // B succeeded, A failed.
  int neither = 0;  // Both failed.
};

// McNemar's exact two-sided test of "A and B succeed equally often": the binomial sign test on
// the discordant pairs, BinomialTwoSidedP(only_a, only_a + only_b). 1 without discordant pairs.
// Requires non-negative counts; aborts otherwise.
double McNemarExactP(const PairedCounts& counts);

// Fisher's exact two-sided test that two independent groups have the same success probability:
// the sum of the hypergeometric probabilities (margins fixed) of every table no more likely than
// the observed one, within a 1e-7 relative tolerance; at most 1. 1 when either group has no
// trials. Requires 0 <= successes <= trials for both groups; aborts otherwise.
double FisherExactTwoSidedP(int a_successes, int a_trials, int b_successes, int b_trials);

// The Jonckheere–Terpstra test of an ordered trend among groups of values (the per-episode
// intervention rates of rounds 0, 1, 2, ...; with two groups it is the Mann–Whitney test).
struct TrendTest {
  // J = the sum over group pairs i < j and value pairs (x from i, y from j) of [x < y] plus half
  // of [x == y]: below `expected_j` when the values fall from group to group, above when they
  // rise.
  double j = 0.0;
  double expected_j = 0.0;  // (N^2 - sum of n_i^2) / 4, J's mean when the order means nothing
  // Two-sided: the share of random relabellings of the pooled values (group sizes kept) whose J
  // lies at least as far from expected_j as the observed one, counting the observed labelling
  // among them, so never 0. Ties need no correction: relabelling keeps them.
  double p_two_sided = 1.0;
  int permutations = 0;
};
// Deterministic: the relabellings come from a generator seeded with `seed`. p is 1 when fewer than
// two groups have values. Requires permutations >= 1; aborts otherwise.
TrendTest JonckheereTerpstra(const std::vector<std::vector<double>>& groups,
                             int permutations = 20000, uint64_t seed = 1);

}  // namespace drc::stats

#endif  // DRC_COMMON_STATS_H_
