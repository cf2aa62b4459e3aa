#include "arm_agent/sim/scripted_policy.h"

#include <gtest/gtest.h>

#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/open_loop_runner.h"
#include "arm_agent/sim/sim_backend.h"

namespace drc::arm::sim {
namespace {

struct EpisodeRun {
  TaskStatus status;
  double duration_s;
};

EpisodeRun RunEpisode(Task task, uint64_t seed, const std::string& object = "") {
  SimBackendConfig config;
  config.task = task;
  SimBackend backend(config);
  EXPECT_TRUE(backend.Configure().ok());
  EXPECT_TRUE(backend.Activate().ok());
  ScriptedPolicyConfig policy_config;
  policy_config.task = task;
  policy_config.mirrors = SimMirrors();
  const ScriptedPolicy policy(policy_config);
  EpisodeSetup setup;
  setup.seed = seed;
  setup.object = object;
  OpenLoopOptions options;
  options.perception.mirrors = SimMirrors();
  absl::StatusOr<OpenLoopResult> result = RunOpenLoopEpisode(backend, policy, setup, options);
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  return {result->status, result->duration_s};
}

TEST(ScriptedPolicyTest, IsLabelledScripted) {
  const ScriptedPolicy policy(ScriptedPolicyConfig{});
  EXPECT_EQ(policy.spec().model, "scripted");
  EXPECT_EQ(policy.spec().prediction_horizon, 16);
  EXPECT_EQ(policy.spec().image_feature_count, perception::kFeatureCount);
}

TEST(ScriptedPolicyTest, RejectsObservationsWithoutFeatures) {
  const ScriptedPolicy policy(ScriptedPolicyConfig{});
  auto state = policy.NewEpisode(1);
  core::Observation observation;
  EXPECT_EQ(policy.Infer(observation, *state).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ScriptedPolicyTest, ChunksMoveFromTheMeasuredPoseAtBoundedSpeed) {
  const ScriptedPolicy policy(ScriptedPolicyConfig{});
  auto state = policy.NewEpisode(1);
  core::Observation observation;
  observation.feature_count = perception::kFeatureCount;
  observation.gripper_pose.translation_m = Eigen::Vector3d(0.0, 0.1, 0.3);
  observation.image_features[perception::kTopVisible] = 1.0f;
  absl::StatusOr<core::ActionChunk> chunk = policy.Infer(observation, *state);
  ASSERT_TRUE(chunk.ok());
  ASSERT_EQ(chunk->length, 16);
  Eigen::Vector3d previous = observation.gripper_pose.translation_m;
  for (int k = 0; k < chunk->length; ++k) {
    const Eigen::Vector3d p = chunk->actions[k].pose.translation_m;
    EXPECT_LE((p - previous).norm(), 0.10 * 0.1 + 1e-9);
    previous = p;
  }
}

TEST(ScriptedPolicyTest, EpisodesAreDeterministicAndFinish) {
  for (Task task : {Task::kHarvest, Task::kWipe}) {
    const EpisodeRun a = RunEpisode(task, 21);
    const EpisodeRun b = RunEpisode(task, 21);
    EXPECT_TRUE(a.status.done);
    EXPECT_EQ(a.status.outcome, b.status.outcome);
    EXPECT_EQ(a.status.score, b.status.score);
    EXPECT_EQ(a.duration_s, b.duration_s);
    EXPECT_LE(a.duration_s, 60.0 + 1e-9);
  }
}

TEST(ScriptedPolicyTest, CanCompleteBothTasks) {
  // Not a success rate: the controller must be able to finish each task at least once in a few
  // episodes, or it is broken.
  for (Task task : {Task::kHarvest, Task::kWipe}) {
    double best = 0.0;
    for (uint64_t seed = 0; seed < 6 && best < 1.0; ++seed) {
      const EpisodeRun run = RunEpisode(task, seed);
      best = std::max(best, run.status.score);
    }
    EXPECT_EQ(best, 1.0) << TaskName(task);
  }
}

}  // namespace
}  // namespace drc::arm::sim
