#include "core/chunk_executor.h"

#include <gtest/gtest.h>

namespace drc::core {
namespace {

// A chunk whose action i has x = first_step + i, so every executed action names its own step.
ActionChunk ChunkFrom(int64_t first_step, int length = 16) {
  ActionChunk chunk;
  chunk.first_step = first_step;
  chunk.length = length;
  for (int i = 0; i < length; ++i) {
    chunk.actions[i].pose.translation_m.x() = static_cast<double>(first_step + i);
  }
  return chunk;
}

TEST(ChunkExecutorTest, ConfigValidation) {
  EXPECT_TRUE(ChunkConfig{}.Validate().ok());
  EXPECT_FALSE((ChunkConfig{16, 17, 2}).Validate().ok());
  EXPECT_FALSE((ChunkConfig{16, 8, 8}).Validate().ok());
  EXPECT_FALSE((ChunkConfig{100, 8, 2}).Validate().ok());
}

TEST(ChunkExecutorTest, WithoutChunkNothingIsValid) {
  ChunkExecutor executor{ChunkConfig{}};
  EXPECT_TRUE(executor.WantsRequest());
  EXPECT_FALSE(executor.Next(0).valid);
}

TEST(ChunkExecutorTest, ExecutesEightThenSwitchesAtTheBoundary) {
  ChunkExecutor executor{ChunkConfig{}};
  ASSERT_TRUE(executor.Offer(ChunkFrom(0)).ok());
  int64_t step = 0;
  for (; step < 6; ++step) {
    const ChunkStep s = executor.Next(step);
    EXPECT_EQ(s.boundary, step == 0);
    EXPECT_DOUBLE_EQ(s.action.pose.translation_m.x(), static_cast<double>(step));
    EXPECT_EQ(executor.WantsRequest(), step == 5) << step;
  }
  // Two steps before the boundary the next inference is asked for, early.
  EXPECT_TRUE(executor.WantsRequest());
  executor.MarkRequested();
  EXPECT_FALSE(executor.WantsRequest());
  ASSERT_TRUE(executor.Offer(ChunkFrom(6)).ok());  // inferred from the observation of step 6
  EXPECT_DOUBLE_EQ(executor.Next(step++).action.pose.translation_m.x(), 6.0);
  EXPECT_DOUBLE_EQ(executor.Next(step++).action.pose.translation_m.x(), 7.0);
  // Step 8: the new chunk takes over, aligned in time (its action for step 8).
  const ChunkStep boundary = executor.Next(step++);
  EXPECT_TRUE(boundary.boundary);
  EXPECT_DOUBLE_EQ(boundary.action.pose.translation_m.x(), 8.0);
}

TEST(ChunkExecutorTest, RunsOnIntoPredictedStepsThenHoldsWhenStarved) {
  ChunkExecutor executor{ChunkConfig{}};
  ASSERT_TRUE(executor.Offer(ChunkFrom(0)).ok());
  for (int64_t step = 0; step < 16; ++step) {
    const ChunkStep s = executor.Next(step);
    EXPECT_FALSE(s.starved);
    EXPECT_DOUBLE_EQ(s.action.pose.translation_m.x(), static_cast<double>(step));
  }
  const ChunkStep starved = executor.Next(16);
  EXPECT_TRUE(starved.starved);
  EXPECT_DOUBLE_EQ(starved.action.pose.translation_m.x(), 15.0);
}

TEST(ChunkExecutorTest, LateChunkSkipsPassedSteps) {
  ChunkExecutor executor{ChunkConfig{}};
  ASSERT_TRUE(executor.Offer(ChunkFrom(0)).ok());
  for (int64_t step = 0; step < 10; ++step) executor.Next(step);
  ASSERT_TRUE(executor.Offer(ChunkFrom(6)).ok());
  const ChunkStep s = executor.Next(10);
  EXPECT_TRUE(s.boundary);
  EXPECT_DOUBLE_EQ(s.action.pose.translation_m.x(), 10.0);
}

TEST(ChunkExecutorTest, RejectsEmptyChunkAndCanRequestAgain) {
  ChunkExecutor executor{ChunkConfig{}};
  executor.MarkRequested();
  EXPECT_EQ(executor.Offer(ChunkFrom(0, 0)).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(executor.WantsRequest());
}

TEST(ChunkExecutorTest, ResetDropsEverything) {
  ChunkExecutor executor{ChunkConfig{}};
  ASSERT_TRUE(executor.Offer(ChunkFrom(0)).ok());
  executor.Next(0);
  executor.Reset();
  EXPECT_FALSE(executor.Next(1).valid);
}

}  // namespace
}  // namespace drc::core
