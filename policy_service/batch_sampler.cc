#include "policy_service/batch_sampler.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>

namespace drc::policy {

BatchSampler::BatchSampler(int64_t demo_count, int64_t corrected_count, int batch_size,
                           uint64_t seed, BatchMixing mixing)
    : demo_count_(demo_count),
      corrected_count_(corrected_count),
      batch_size_(batch_size),
      mixing_(mixing),
      rng_(seed) {
  if (batch_size < 1 || demo_count < 0 || corrected_count < 0 ||
      demo_count + corrected_count == 0) {
    std::abort();
  }
  if (mixing == BatchMixing::kProportional) {
    both_ = Indices(demo_count + corrected_count);
  } else {
    demo_ = Indices(demo_count);
    corrected_ = Indices(corrected_count);
  }
}

BatchSampler::Pool BatchSampler::Indices(int64_t count) {
  Pool pool;
  pool.order.resize(count);
  std::iota(pool.order.begin(), pool.order.end(), 0);
  pool.cursor = pool.order.size();  // Shuffled on first use.
  return pool;
}

int64_t BatchSampler::BatchesPerEpoch() const {
  return (demo_count_ + corrected_count_ + batch_size_ - 1) / batch_size_;
}

void BatchSampler::Draw(Pool& pool, int count, std::vector<int64_t>& out) {
  for (int i = 0; i < count; ++i) {
    if (pool.cursor == pool.order.size()) {
      std::shuffle(pool.order.begin(), pool.order.end(), rng_);
      pool.cursor = 0;
    }
    out.push_back(pool.order[pool.cursor++]);
  }
}

void BatchSampler::NextBatch(std::vector<int64_t>& demo_indices,
                             std::vector<int64_t>& corrected_indices) {
  demo_indices.clear();
  corrected_indices.clear();
  if (mixing_ == BatchMixing::kProportional) {
    std::vector<int64_t> drawn;
    drawn.reserve(batch_size_);
    Draw(both_, batch_size_, drawn);
    for (int64_t i : drawn) {
      if (i < demo_count_) {
        demo_indices.push_back(i);
      } else {
        corrected_indices.push_back(i - demo_count_);
      }
    }
  } else {
    int demo_share = batch_size_;
    if (demo_count_ == 0) {
      demo_share = 0;
    } else if (corrected_count_ > 0) {
      demo_share = batch_size_ / 2 + ((batch_size_ % 2 == 1 && batches_drawn_ % 2 == 0) ? 1 : 0);
    }
    Draw(demo_, demo_share, demo_indices);
    Draw(corrected_, batch_size_ - demo_share, corrected_indices);
  }
  ++batches_drawn_;
}

}  // namespace drc::policy
