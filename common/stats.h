#ifndef DRC_COMMON_STATS_H_
#define DRC_COMMON_STATS_H_

// The statistics drc reports, in one place: the mean and sample standard deviation of per-episode
// rates (the server's GetStats, the experiment), and for success counts Wilson score intervals,
// the exact binomial sign test, McNemar's exact test for paired trials and Fisher's exact test
// for unpaired ones (the experiment's reports, drc-console stats). Plain functions of their
// arguments; safe to call from any thread.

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

}  // namespace drc::stats

#endif  // DRC_COMMON_STATS_H_
