#include "arm_agent/sim/sim_backend.h"

#include <gtest/gtest.h>

#include <cmath>

namespace drc::arm::sim {
namespace {

using absl::StatusCode;

core::GripperAction Hold(const BackendState& state) {
  core::GripperAction action;
  action.pose = state.measured_pose;
  action.gripper_opening = state.gripper_opening;
  return action;
}

TEST(SimBackendTest, LifecycleOrderIsEnforced) {
  SimBackend backend(SimBackendConfig{});
  EXPECT_EQ(backend.Activate().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Deactivate().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.StartEpisode(EpisodeSetup{}).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Read().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Capture().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(backend.Task().has_value());
  ASSERT_TRUE(backend.Configure().ok());
  EXPECT_EQ(backend.Configure().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.StartEpisode(EpisodeSetup{}).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(backend.Activate().ok());
  EXPECT_EQ(backend.Read().status().code(), StatusCode::kFailedPrecondition);  // no episode yet
  ASSERT_TRUE(backend.StartEpisode(EpisodeSetup{}).ok());
  absl::StatusOr<BackendState> state = backend.Read();
  ASSERT_TRUE(state.ok());
  EXPECT_TRUE(backend.Write(Hold(*state), 0.1).ok());
  EXPECT_EQ(backend.Read()->stamp_ns, 100'000'000);
  ASSERT_TRUE(backend.Deactivate().ok());
  EXPECT_EQ(backend.Write(Hold(*state), 0.1).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Read().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(backend.Capture().ok());  // cameras still work while inactive
  ASSERT_TRUE(backend.Activate().ok());
  ASSERT_TRUE(backend.Shutdown().ok());
  EXPECT_EQ(backend.Shutdown().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Configure().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(backend.Read().status().code(), StatusCode::kFailedPrecondition);
}

TEST(SimBackendTest, RejectsBadWrites) {
  SimBackend backend(SimBackendConfig{});
  ASSERT_TRUE(backend.Configure().ok());
  ASSERT_TRUE(backend.Activate().ok());
  ASSERT_TRUE(backend.StartEpisode(EpisodeSetup{}).ok());
  core::GripperAction action = Hold(*backend.Read());
  EXPECT_EQ(backend.Write(action, 0.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(backend.Write(action, NAN).code(), StatusCode::kInvalidArgument);
  action.pose.translation_m.x() = INFINITY;
  EXPECT_EQ(backend.Write(action, 0.1).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(backend.Read()->stamp_ns, 0);
}

TEST(SimBackendTest, ReportsTaskGroundTruthAndCameras) {
  SimBackendConfig config;
  config.task = Task::kWipe;
  SimBackend backend(config);
  EXPECT_EQ(backend.name(), "sim");
  ASSERT_TRUE(backend.Configure().ok());
  ASSERT_TRUE(backend.Activate().ok());
  EpisodeSetup setup;
  setup.seed = 12;
  ASSERT_TRUE(backend.StartEpisode(setup).ok());
  const std::optional<TaskStatus> task = backend.Task();
  ASSERT_TRUE(task.has_value());
  EXPECT_FALSE(task->done);
  EXPECT_EQ(task->phase, "align");
  const std::optional<SimGroundTruth> truth = backend.GroundTruth();
  ASSERT_TRUE(truth.has_value());
  EXPECT_GT(truth->task_error_m, 0.0);
  absl::StatusOr<CameraImages> images = backend.Capture();
  ASSERT_TRUE(images.ok());
  EXPECT_EQ(images->wrist.cols, 320);
  EXPECT_EQ(images->wrist.rows, 240);
  EpisodeSetup bad;
  bad.object = "raspberry";
  EXPECT_EQ(backend.StartEpisode(bad).code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace drc::arm::sim
