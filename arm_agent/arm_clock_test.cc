#include "arm_agent/arm_clock.h"

#include <gtest/gtest.h>

namespace drc::arm {
namespace {

TEST(ArmClockTest, WallTimeIsSteadyTimeTimesTheScale) {
  int64_t steady = 5'000'000'000;
  ArmClock clock(ClockMode::kWall, 0.1, 10.0, [&] { return steady; });
  EXPECT_EQ(clock.NowNs(), 0);
  steady += 20'000'000;  // 20 ms of wall time at time scale 10
  EXPECT_EQ(clock.NowNs(), 200'000'000);
  clock.Advance();  // no effect on a wall clock
  EXPECT_EQ(clock.NowNs(), 200'000'000);
  EXPECT_EQ(clock.next_step(), 0u);
}

TEST(ArmClockTest, LockstepTimeCountsStepsAndIgnoresTheWallClock) {
  int64_t steady = 0;
  ArmClock clock(ClockMode::kLockstep, 0.1, 10.0, [&] { return steady; });
  EXPECT_EQ(clock.next_step(), 1u);
  EXPECT_EQ(clock.NowNs(), 0);
  steady += 7'000'000'000;  // the wall clock runs on while nobody answers
  EXPECT_EQ(clock.NowNs(), 0);
  for (int i = 0; i < 25; ++i) clock.Advance();
  EXPECT_EQ(clock.next_step(), 26u);
  EXPECT_EQ(clock.NowNs(), 2'500'000'000);
}

// Arm time (Telemetry.arm_time_s, the server's "stuck" rule) means the same in both modes.
TEST(ArmClockTest, OneSecondOfArmTimeIsTenStepsAtTenHertz) {
  int64_t steady = 0;
  ArmClock wall(ClockMode::kWall, 0.1, 4.0, [&] { return steady; });
  ArmClock lockstep(ClockMode::kLockstep, 0.1, 4.0, [&] { return steady; });
  steady += 250'000'000;  // 10 periods at time scale 4
  for (int i = 0; i < 10; ++i) lockstep.Advance();
  EXPECT_EQ(wall.NowNs(), lockstep.NowNs());
}

}  // namespace
}  // namespace drc::arm
