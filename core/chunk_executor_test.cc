#include "core/chunk_executor.h"

#include <gtest/gtest.h>

#include <vector>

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
  EXPECT_TRUE((ChunkConfig{16, 8, 2, 16}).Validate().ok());
  EXPECT_FALSE((ChunkConfig{16, 8, 2, 17}).Validate().ok());
  EXPECT_FALSE((ChunkConfig{16, 8, 2, -1}).Validate().ok());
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

// A chunk of `length` identical actions at x = `x_m` with the given opening and yaw.
ActionChunk ConstantChunk(int64_t first_step, double x_m, double opening = 1.0,
                          double yaw_rad = 0.0, int length = 16) {
  ActionChunk chunk;
  chunk.first_step = first_step;
  chunk.length = length;
  for (int i = 0; i < length; ++i) {
    chunk.actions[i].pose.translation_m.x() = x_m;
    chunk.actions[i].pose.rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
    chunk.actions[i].gripper_opening = opening;
  }
  return chunk;
}

// Runs chunk A (from step 0) for 6 steps, offers B (inferred at step 6) and returns the actions
// of steps 6..15: B takes over at step 8.
std::vector<GripperAction> RunAcrossABoundary(const ChunkConfig& config, const ActionChunk& a,
                                              const ActionChunk& b) {
  ChunkExecutor executor{config};
  std::vector<GripperAction> out;
  EXPECT_TRUE(executor.Offer(a).ok());
  int64_t step = 0;
  for (; step < 6; ++step) executor.Next(step);
  EXPECT_TRUE(executor.Offer(b).ok());
  for (; step < 16; ++step) out.push_back(executor.Next(step).action);
  return out;
}

TEST(ChunkExecutorTest, WithoutBlendingTheNewChunkTakesOverAtOnce) {
  const std::vector<GripperAction> out =
      RunAcrossABoundary(ChunkConfig{}, ConstantChunk(0, 0.0), ConstantChunk(6, 0.07));
  EXPECT_DOUBLE_EQ(out[1].pose.translation_m.x(), 0.0);   // step 7, chunk A
  EXPECT_DOUBLE_EQ(out[2].pose.translation_m.x(), 0.07);  // step 8, chunk B
}

TEST(ChunkExecutorTest, BlendingCrossFadesLinearlyOverTheConfiguredSteps) {
  ChunkConfig config;
  config.blend_steps = 6;
  const std::vector<GripperAction> out =
      RunAcrossABoundary(config, ConstantChunk(0, 0.0, 1.0, 0.0), ConstantChunk(6, 0.07, 0.0, 0.7));
  EXPECT_DOUBLE_EQ(out[1].pose.translation_m.x(), 0.0);  // step 7: A, not blended
  for (int k = 0; k < 6; ++k) {
    const GripperAction& action = out[2 + k];  // step 8 + k
    const double w = (k + 1) / 7.0;
    EXPECT_NEAR(action.pose.translation_m.x(), 0.07 * w, 1e-12) << k;
    EXPECT_NEAR(action.gripper_opening, 1.0 - w, 1e-12) << k;
    EXPECT_NEAR(AngleBetween(action.pose.rotation, Eigen::Quaterniond::Identity()), 0.7 * w, 1e-9)
        << k;
  }
  // Step 14: past the blend, chunk B alone.
  EXPECT_DOUBLE_EQ(out[8].pose.translation_m.x(), 0.07);
  EXPECT_DOUBLE_EQ(out[8].gripper_opening, 0.0);
}

TEST(ChunkExecutorTest, BlendingUsesOnlyStepsTheReplacedChunkPredicted) {
  ChunkConfig config;
  config.blend_steps = 6;
  // A predicts steps 0..9 only: steps 8 and 9 are blended, step 10 is B's.
  const std::vector<GripperAction> out =
      RunAcrossABoundary(config, ConstantChunk(0, 0.0, 1.0, 0.0, 10), ConstantChunk(6, 0.07));
  EXPECT_NEAR(out[2].pose.translation_m.x(), 0.01, 1e-12);
  EXPECT_NEAR(out[3].pose.translation_m.x(), 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(out[4].pose.translation_m.x(), 0.07);
}

TEST(ChunkExecutorTest, BlendingNeverReachesBackPastAReset) {
  ChunkConfig config;
  config.blend_steps = 6;
  ChunkExecutor executor{config};
  ASSERT_TRUE(executor.Offer(ConstantChunk(0, 0.0)).ok());
  executor.Next(0);
  executor.Reset();
  ASSERT_TRUE(executor.Offer(ConstantChunk(0, 0.07)).ok());
  EXPECT_DOUBLE_EQ(executor.Next(0).action.pose.translation_m.x(), 0.07);
}

}  // namespace
}  // namespace drc::core
