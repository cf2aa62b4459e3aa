#include "policy_service/batch_sampler.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>

namespace drc::policy {

EqualProportionSampler::EqualProportionSampler(int64_t demo_count, int64_t corrected_count,
                                               int batch_size, uint64_t seed)
    : batch_size_(batch_size), rng_(seed) {
  if (batch_size < 1 || demo_count < 0 || corrected_count < 0 ||
      demo_count + corrected_count == 0) {
    std::abort();
  }
  demo_.order.resize(demo_count);
  std::iota(demo_.order.begin(), demo_.order.end(), 0);
  demo_.cursor = demo_.order.size();  // Shuffled on first use.
  corrected_.order.resize(corrected_count);
  std::iota(corrected_.order.begin(), corrected_.order.end(), 0);
  corrected_.cursor = corrected_.order.size();
}

int64_t EqualProportionSampler::BatchesPerEpoch() const {
  const int64_t total = static_cast<int64_t>(demo_.order.size() + corrected_.order.size());
  return (total + batch_size_ - 1) / batch_size_;
}

void EqualProportionSampler::Draw(Pool& pool, int count, std::vector<int64_t>& out) {
  for (int i = 0; i < count; ++i) {
    if (pool.cursor == pool.order.size()) {
      std::shuffle(pool.order.begin(), pool.order.end(), rng_);
      pool.cursor = 0;
    }
    out.push_back(pool.order[pool.cursor++]);
  }
}

void EqualProportionSampler::NextBatch(std::vector<int64_t>& demo_indices,
                                       std::vector<int64_t>& corrected_indices) {
  demo_indices.clear();
  corrected_indices.clear();
  int demo_share = batch_size_;
  if (demo_.order.empty()) {
    demo_share = 0;
  } else if (!corrected_.order.empty()) {
    demo_share = batch_size_ / 2 + ((batch_size_ % 2 == 1 && batches_drawn_ % 2 == 0) ? 1 : 0);
  }
  Draw(demo_, demo_share, demo_indices);
  Draw(corrected_, batch_size_ - demo_share, corrected_indices);
  ++batches_drawn_;
}

}  // namespace drc::policy
