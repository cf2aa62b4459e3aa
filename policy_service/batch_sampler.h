#ifndef DRC_POLICY_SERVICE_BATCH_SAMPLER_H_
#define DRC_POLICY_SERVICE_BATCH_SAMPLER_H_

// The paper's update objective: when both D_P (demos) and D_H (corrections) have samples, every
// batch takes half of its samples from each, so a handful of corrected episodes weighs as much as
// all the demonstrations; otherwise all samples come from the pool that exists.

#include <cstdint>
#include <random>
#include <vector>

namespace drc::policy {

// Draws sample indices without replacement from each pool, reshuffling a pool when it runs out
// (so the smaller pool is revisited more often). Deterministic for a seed. Not thread-safe.
class EqualProportionSampler {
 public:
  // At least one count > 0 and batch_size >= 1 (aborts otherwise: a programming error).
  EqualProportionSampler(int64_t demo_count, int64_t corrected_count, int batch_size,
                         uint64_t seed);

  // One epoch is one pass's worth of samples over D_P ∪ D_H:
  // ceil((demo_count + corrected_count) / batch_size) batches.
  int64_t BatchesPerEpoch() const;

  // Fills the next batch's indices into each pool (cleared first). Their sizes add up to
  // batch_size; with both pools present they differ by at most one, the odd sample alternating
  // between the pools from batch to batch.
  void NextBatch(std::vector<int64_t>& demo_indices, std::vector<int64_t>& corrected_indices);

 private:
  struct Pool {
    std::vector<int64_t> order;
    size_t cursor = 0;
  };
  void Draw(Pool& pool, int count, std::vector<int64_t>& out);

  Pool demo_;
  Pool corrected_;
  int batch_size_;
  int64_t batches_drawn_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_BATCH_SAMPLER_H_
