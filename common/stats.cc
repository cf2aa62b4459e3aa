#include "common/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace drc::stats {
namespace {

// Counts come from our own bookkeeping; a count out of range is a bug upstream.
void CheckCounts(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "drc::stats: invalid counts (%s)\n", what);
  std::abort();
}

// log(i!) for i = 0..n, summed rather than taken from lgamma, which writes the global signgam
// and so is not thread-safe.
std::vector<double> LogFactorials(int n) {
  std::vector<double> table(n + 1, 0.0);
  for (int i = 2; i <= n; ++i) table[i] = table[i - 1] + std::log(static_cast<double>(i));
  return table;
}

double LogChoose(const std::vector<double>& log_factorial, int n, int k) {
  return log_factorial[n] - log_factorial[k] - log_factorial[n - k];
}

}  // namespace

MeanStd MeanAndSampleStd(const std::vector<double>& unordered) {
  MeanStd out;
  if (unordered.empty()) return out;
  // Summed in sorted order, so the result does not depend on the order the values came in (the
  // server's episodes arrive in wall-clock order, which varies from run to run).
  std::vector<double> values = unordered;
  std::sort(values.begin(), values.end());
  for (double v : values) out.mean += v;
  out.mean /= static_cast<double>(values.size());
  if (values.size() < 2) return out;
  double squares = 0.0;
  for (double v : values) squares += (v - out.mean) * (v - out.mean);
  out.std = std::sqrt(squares / static_cast<double>(values.size() - 1));
  return out;
}

Interval WilsonInterval(int successes, int trials, double z) {
  CheckCounts(0 <= successes && successes <= trials, "WilsonInterval");
  if (trials == 0) return {0.0, 1.0};
  const double n = trials;
  const double p = successes / n;
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double center = p + z2 / (2.0 * n);
  const double half_width = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  // At p = 0 or 1 the bound is exactly 0 or 1; rounding must not move it.
  const double low = successes == 0 ? 0.0 : (center - half_width) / denominator;
  const double high = successes == trials ? 1.0 : (center + half_width) / denominator;
  return {std::clamp(low, 0.0, 1.0), std::clamp(high, 0.0, 1.0)};
}

double BinomialTwoSidedP(int k, int n) {
  CheckCounts(0 <= k && k <= n, "BinomialTwoSidedP");
  if (n == 0) return 1.0;
  // Binomial(n, 0.5) is symmetric, so the smaller tail is the lower tail of m = min(k, n - k),
  // whose largest term is the one at m: sum the terms relative to it so nothing underflows
  // before the final scaling.
  const int m = std::min(k, n - k);
  const std::vector<double> log_factorial = LogFactorials(n);
  const double log_top = LogChoose(log_factorial, n, m);
  double relative_sum = 0.0;
  for (int i = 0; i <= m; ++i) relative_sum += std::exp(LogChoose(log_factorial, n, i) - log_top);
  const double log_tail = log_top + std::log(relative_sum) - n * std::log(2.0);
  return std::min(1.0, 2.0 * std::exp(log_tail));
}

double McNemarExactP(const PairedCounts& counts) {
  CheckCounts(counts.both >= 0 && counts.only_a >= 0 && counts.only_b >= 0 && counts.neither >= 0,
              "McNemarExactP");
  return BinomialTwoSidedP(counts.only_a, counts.only_a + counts.only_b);
}

double FisherExactTwoSidedP(int a_successes, int a_trials, int b_successes, int b_trials) {
  CheckCounts(
      0 <= a_successes && a_successes <= a_trials && 0 <= b_successes && b_successes <= b_trials,
      "FisherExactTwoSidedP");
  if (a_trials == 0 || b_trials == 0) return 1.0;
  const int total = a_trials + b_trials;
  const int successes = a_successes + b_successes;
  const std::vector<double> log_factorial = LogFactorials(total);
  // log P(A has x successes) with both margins fixed (hypergeometric).
  auto log_probability = [&](int x) {
    return LogChoose(log_factorial, successes, x) +
           LogChoose(log_factorial, total - successes, a_trials - x) -
           LogChoose(log_factorial, total, a_trials);
  };
  const int lowest = std::max(0, successes - b_trials);
  const int highest = std::min(successes, a_trials);
  const double log_observed = log_probability(a_successes);
  const double log_threshold = log_observed + std::log1p(1e-7);
  // Sum relative to the observed table's probability, which every counted term is at most.
  double relative_sum = 0.0;
  for (int x = lowest; x <= highest; ++x) {
    const double log_p = log_probability(x);
    if (log_p <= log_threshold) relative_sum += std::exp(log_p - log_observed);
  }
  return std::min(1.0, relative_sum * std::exp(log_observed));
}

namespace {

// J for the group labels `label` of values already sorted ascending, `tie_end[i]` being one past
// the last index equal to value i: one pass, counting per group the values below the current tie
// block and inside it.
double JOfSortedLabels(const std::vector<int>& label, const std::vector<size_t>& tie_end,
                       int group_count, std::vector<double>* below, std::vector<double>* in_block) {
  std::fill(below->begin(), below->end(), 0.0);
  double j = 0.0;
  for (size_t start = 0; start < label.size(); start = tie_end[start]) {
    std::fill(in_block->begin(), in_block->end(), 0.0);
    for (size_t i = start; i < tie_end[start]; ++i) (*in_block)[label[i]] += 1.0;
    double lower_below = 0.0, lower_in_block = 0.0;
    for (int g = 0; g < group_count; ++g) {
      // Each value of group g here is above every lower group's earlier values and ties their
      // values in this block.
      j += (*in_block)[g] * (lower_below + 0.5 * lower_in_block);
      lower_below += (*below)[g];
      lower_in_block += (*in_block)[g];
    }
    for (int g = 0; g < group_count; ++g) (*below)[g] += (*in_block)[g];
  }
  return j;
}

}  // namespace

TrendTest JonckheereTerpstra(const std::vector<std::vector<double>>& groups, int permutations,
                             uint64_t seed) {
  CheckCounts(permutations >= 1, "JonckheereTerpstra permutations");
  TrendTest out;
  std::vector<std::pair<double, int>> pooled;
  int non_empty = 0;
  double sum_sq = 0.0;
  for (size_t g = 0; g < groups.size(); ++g) {
    for (double v : groups[g]) pooled.emplace_back(v, static_cast<int>(g));
    non_empty += groups[g].empty() ? 0 : 1;
    sum_sq += static_cast<double>(groups[g].size()) * groups[g].size();
  }
  const double n = static_cast<double>(pooled.size());
  out.expected_j = (n * n - sum_sq) / 4.0;
  std::stable_sort(pooled.begin(), pooled.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int> label(pooled.size());
  std::vector<size_t> tie_end(pooled.size());
  for (size_t i = pooled.size(); i-- > 0;) {
    label[i] = pooled[i].second;
    tie_end[i] =
        i + 1 < pooled.size() && pooled[i + 1].first == pooled[i].first ? tie_end[i + 1] : i + 1;
  }
  const int group_count = static_cast<int>(groups.size());
  std::vector<double> below(group_count), in_block(group_count);
  out.j = JOfSortedLabels(label, tie_end, group_count, &below, &in_block);
  if (non_empty < 2) return out;
  const double observed = std::abs(out.j - out.expected_j) - 1e-9;
  std::mt19937_64 rng(seed);
  int as_far = 1;  // the observed labelling
  for (int k = 0; k < permutations; ++k) {
    std::shuffle(label.begin(), label.end(), rng);
    const double j = JOfSortedLabels(label, tie_end, group_count, &below, &in_block);
    if (std::abs(j - out.expected_j) >= observed) ++as_far;
  }
  out.permutations = permutations;
  out.p_two_sided = static_cast<double>(as_far) / (permutations + 1);
  return out;
}

}  // namespace drc::stats
