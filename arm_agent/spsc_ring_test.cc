#include "arm_agent/spsc_ring.h"

#include <gtest/gtest.h>

#include <thread>

namespace drc::arm {
namespace {

TEST(SpscRingTest, FifoAndFull) {
  SpscRing<int, 4> ring;
  EXPECT_TRUE(ring.Empty());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.Push(i));
  EXPECT_FALSE(ring.Push(99));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(*ring.Pop(), i);
  EXPECT_FALSE(ring.Pop().has_value());
}

// Two threads: every value arrives once and in order.
TEST(SpscRingTest, ConcurrentProducerConsumerLosesNothing) {
  SpscRing<int, 64> ring;
  constexpr int kCount = 200000;
  std::thread producer([&] {
    for (int i = 0; i < kCount; ++i) {
      while (!ring.Push(i)) std::this_thread::yield();
    }
  });
  int expected = 0;
  while (expected < kCount) {
    if (std::optional<int> v = ring.Pop()) {
      ASSERT_EQ(*v, expected);
      ++expected;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace drc::arm
