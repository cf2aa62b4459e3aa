#include "server/heap_trim.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace drc::server {
namespace {

constexpr int64_t kMiB = 1024 * 1024;

TEST(HeapTrimTest, ReadsTheResidentAnonymousSize) {
  const std::optional<int64_t> bytes = ResidentAnonymousBytes();
  ASSERT_TRUE(bytes.has_value());
  EXPECT_GT(*bytes, 0);
}

// 32 MiB of touched heap, then every block freed but one in 64 (one per 128 KiB): a fragmented
// heap, as a burst of traffic leaves it. The trim gives most of the freed pages back and says so.
TEST(HeapTrimTest, GivesTheFreedPagesBetweenLiveBlocksBack) {
  TrimHeap();  // from a heap with nothing freed kept (other tests leave some)
  std::vector<void*> blocks(16384), kept;
  for (void*& block : blocks) {
    block = std::malloc(2048);    // below any mmap threshold: from an arena
    std::memset(block, 1, 2048);  // touched, so resident
  }
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (i % 64 == 0) {
      kept.push_back(blocks[i]);
    } else {
      std::free(blocks[i]);
    }
  }
  const int64_t before = *ResidentAnonymousBytes();
  const HeapTrim trim = TrimHeap();
  const int64_t after = *ResidentAnonymousBytes();
  EXPECT_LT(after, before - 16 * kMiB);
  EXPECT_GT(trim.released_bytes, 16 * kMiB);
  EXPECT_GE(trim.seconds, 0.0);
  // Nothing more to give back.
  EXPECT_LT(TrimHeap().released_bytes, 4 * kMiB);
  for (void* block : kept) std::free(block);
}

}  // namespace
}  // namespace drc::server
