#include "core/stall_timer.h"

#include <gtest/gtest.h>

namespace drc::core {
namespace {

TEST(StallTimerTest, StallsWhenNeitherPoseNorProgressMoves) {
  StallTimer t;
  const int64_t s = 1'000'000'000;
  EXPECT_DOUBLE_EQ(t.StalledSeconds(5 * s), 0.0);  // nothing seen yet
  t.Observe(0, 0.5, 0, 0.2, 0.1, "ep");
  t.Observe(1 * s, 0.5005, 0, 0.2, 0.1, "ep");  // 0.5 mm: not a move
  EXPECT_DOUBLE_EQ(t.StalledSeconds(3 * s), 3.0);
  t.Observe(3 * s, 0.5, 0, 0.2, 0.2, "ep");  // progress moved
  EXPECT_DOUBLE_EQ(t.StalledSeconds(4 * s), 1.0);
  t.Observe(5 * s, 0.51, 0, 0.2, 0.2, "ep");  // 10 mm: a move
  EXPECT_DOUBLE_EQ(t.StalledSeconds(5 * s), 0.0);
  t.Observe(8 * s, 0.51, 0, 0.2, 0.0, "ep2");  // a new episode restarts the clock
  EXPECT_DOUBLE_EQ(t.StalledSeconds(9 * s), 1.0);
}

TEST(StallTimerTest, AClockThatGoesBackRestartsTheTimer) {
  StallTimer t;
  const int64_t s = 1'000'000'000;
  t.Observe(100 * s, 0.5, 0, 0.2, -1, "ep");  // e.g. a wall clock before the arm's own
  t.Observe(1 * s, 0.5, 0, 0.2, -1, "ep");    // the arm's clock from here on
  t.Observe(4 * s, 0.5, 0, 0.2, -1, "ep");
  EXPECT_DOUBLE_EQ(t.StalledSeconds(4 * s), 3.0);
}

TEST(StallTimerTest, SmallDriftDoesNotAddUpToAMove) {
  // Each sample is 1.5 mm from the last but the drift is measured from the last move, so
  // 3 mm in two samples counts as one.
  StallTimer t;
  const int64_t s = 1'000'000'000;
  t.Observe(0, 0.5, 0, 0.2, -1, "ep");
  t.Observe(1 * s, 0.5015, 0, 0.2, -1, "ep");
  EXPECT_DOUBLE_EQ(t.StalledSeconds(1 * s), 1.0);
  t.Observe(2 * s, 0.503, 0, 0.2, -1, "ep");
  EXPECT_DOUBLE_EQ(t.StalledSeconds(2 * s), 0.0);
}

}  // namespace
}  // namespace drc::core
