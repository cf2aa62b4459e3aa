#ifndef DRC_POLICY_SERVICE_BATCH_SAMPLER_H_
#define DRC_POLICY_SERVICE_BATCH_SAMPLER_H_

// How a training batch mixes the two pools, D_P (demos) and D_H (corrections). The paper's update
// objective takes half of every batch from each, so a handful of corrected episodes weighs as
// much as all the demonstrations; proportional mixing draws every sample of D_P ∪ D_H with the
// same probability instead. Either way, when one pool is empty the other fills the batch.

#include <cstdint>
#include <random>
#include <vector>

namespace drc::policy {

enum class BatchMixing {
  kEqual,         // half of each batch from each pool (the paper's)
  kProportional,  // each pool's share of a batch is its share of the samples
};

// Draws sample indices without replacement, reshuffling when a pass runs out: per pool under
// kEqual (so the smaller pool is revisited more often), over D_P ∪ D_H together under
// kProportional (every sample once per pass). Deterministic for a seed. Not thread-safe.
class BatchSampler {
 public:
  // At least one count > 0 and batch_size >= 1 (aborts otherwise: a programming error).
  BatchSampler(int64_t demo_count, int64_t corrected_count, int batch_size, uint64_t seed,
               BatchMixing mixing = BatchMixing::kEqual);

  // One epoch is one pass's worth of samples over D_P ∪ D_H:
  // ceil((demo_count + corrected_count) / batch_size) batches.
  int64_t BatchesPerEpoch() const;

  // Fills the next batch's indices into each pool (cleared first); their sizes add up to
  // batch_size. kEqual with both pools present: the sizes differ by at most one, the odd sample
  // alternating between the pools from batch to batch. kProportional: the sizes follow the
  // shuffled pass, so they vary from batch to batch around the pools' shares.
  void NextBatch(std::vector<int64_t>& demo_indices, std::vector<int64_t>& corrected_indices);

 private:
  struct Pool {
    std::vector<int64_t> order;
    size_t cursor = 0;
  };
  static Pool Indices(int64_t count);
  void Draw(Pool& pool, int count, std::vector<int64_t>& out);

  const int64_t demo_count_;
  const int64_t corrected_count_;
  const int batch_size_;
  const BatchMixing mixing_;
  Pool demo_;       // kEqual
  Pool corrected_;  // kEqual
  Pool both_;       // kProportional: indices >= demo_count_ are D_H's, offset by demo_count_
  int64_t batches_drawn_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_BATCH_SAMPLER_H_
