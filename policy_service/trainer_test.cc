#include "policy_service/trainer.h"

#include <gtest/gtest.h>

#include <atomic>

#include "policy_service/learned_policy.h"
#include "policy_service/synthetic_demos.h"

namespace drc::policy {
namespace {

TrainingOptions SmallOptions(const std::string& model, int epochs) {
  TrainingOptions options;
  options.model = model;
  options.epochs = epochs;
  options.batch_size = 128;
  options.learning_rate = 2e-3;
  options.seed = 42;
  options.model_config.hidden_dim = 128;
  options.model_config.blocks = 2;
  options.model_config.condition_dim = 64;
  options.model_config.inference_steps = 10;
  // One thread: tests share the machine, and torch's spinning OpenMP workers slow down
  // many-fold when another process holds a core.
  options.threads = 1;
  options.version = "v1";
  return options;
}

Dataset ReachingDataset(int episodes, uint64_t seed) {
  Dataset dataset;
  dataset.demos = MakeEpisodes(ReachingTask{}, episodes, seed);
  return dataset;
}

ExpectedSpec ReachingSpec() {
  ExpectedSpec spec;
  spec.image_feature_count = ReachingTask{}.feature_count;
  return spec;
}

struct Rollout {
  double final_error_m = 0.0;
  double mean_path_error_m = 0.0;
  double final_opening = 1.0;
};

// Runs the policy closed-loop on an ideal arm (each commanded pose is reached within the step),
// inferring a 16-step chunk and executing 8 of it, as the arm does, next to the expert.
Rollout RunReaching(const Policy& policy, const ReachingTask& task, uint64_t seed) {
  std::mt19937_64 rng(seed);
  core::GripperAction state;
  state.pose.translation_m = task.Start(seed);
  core::GripperAction expert = state;
  const Eigen::Vector3d target = task.Target(seed);
  std::unique_ptr<PolicyEpisodeState> episode = policy.NewEpisode(seed);
  double path_error = 0.0;
  for (int t = 0; t < task.steps; t += 8) {
    absl::StatusOr<core::ActionChunk> chunk =
        policy.Infer(task.Observe(seed, state, rng), *episode);
    EXPECT_TRUE(chunk.ok()) << chunk.status();
    if (!chunk.ok()) return {};
    EXPECT_EQ(chunk->length, 16);
    for (int k = 0; k < 8 && t + k < task.steps; ++k) {
      state = chunk->actions[k];
      expert = task.ExpertAction(target, expert);
      path_error += (state.pose.translation_m - expert.pose.translation_m).norm();
    }
  }
  return Rollout{.final_error_m = (state.pose.translation_m - target).norm(),
                 .mean_path_error_m = path_error / task.steps,
                 .final_opening = state.gripper_opening};
}

TEST(TrainerTest, EmptyDatasetIsFailedPrecondition) {
  const absl::StatusOr<TrainingResult> result =
      TrainPolicy(Dataset{}, SmallOptions("diffusion", 1), "", nullptr, nullptr);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(TrainerTest, BadOptionsAreInvalidArgument) {
  const Dataset dataset = ReachingDataset(1, 1);
  TrainingOptions options = SmallOptions("transformer", 1);
  EXPECT_EQ(TrainPolicy(dataset, options, "", nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  options = SmallOptions("mlp", 1);
  options.batch_size = 0;
  EXPECT_EQ(TrainPolicy(dataset, options, "", nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Trains `options` on 20 reaching demonstrations and runs the policy on 8 unseen targets: each
// rollout ends within final_bound_m of its target, within 3 cm of the expert's path on average,
// with the gripper closed. Returns the artifact's metadata.
ArtifactMetadata ExpectItReaches(const TrainingOptions& options, double final_bound_m) {
  const ReachingTask task;
  absl::StatusOr<TrainingResult> result =
      TrainPolicy(ReachingDataset(20, 100), options, "", nullptr, nullptr);
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  EXPECT_LT(result->metadata.loss_curve.back(), result->metadata.loss_curve.front());
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(result->artifact, ReachingSpec());
  EXPECT_TRUE(policy.ok()) << policy.status();
  if (!policy.ok()) return {};
  for (uint64_t seed = 5000; seed < 5008; ++seed) {
    const Rollout rollout = RunReaching(**policy, task, seed);
    EXPECT_LT(rollout.final_error_m, final_bound_m) << "seed " << seed;
    EXPECT_LT(rollout.mean_path_error_m, 0.03) << "seed " << seed;
    EXPECT_LT(rollout.final_opening, 0.5) << "seed " << seed;
  }
  return result->metadata;
}

// The learning test: 20 demonstrations of reaching a target named in the features; on 8 unseen
// targets the trained diffusion policy, run closed-loop, ends within 1.5 cm of the target (the
// expert's own error is 0), stays within 3 cm of the expert's path on average (the expert moves
// 2 cm per step) and closes the gripper (ExpectItReaches).
TEST(TrainerTest, DiffusionPolicyReproducesAReachingMotion) {
  EXPECT_EQ(ExpectItReaches(SmallOptions("diffusion", 150), 0.015).model_config.action_frame,
            "base");
}

// The same learning test with the targets predicted relative to the gripper (ModelConfig's
// gripper frame): the artifact says so, and the arm gets base-frame targets back. Here the
// target is named in base-frame coordinates, which the base frame predicts directly: on these 8
// seeds the gripper frame ended 0.4-2.7 cm from it (path 0.4-2.6 cm) when this was written,
// hence 3 cm (a frame left out of inference misses by tens of centimetres).
TEST(TrainerTest, DiffusionPolicyInTheGripperFrameReproducesAReachingMotion) {
  TrainingOptions options = SmallOptions("diffusion", 150);
  options.action_frame = kGripperFrame;
  EXPECT_EQ(ExpectItReaches(options, 0.03).model_config.action_frame, "gripper");
}

// An update keeps its parent's frame: "" inherits it, another frame is refused.
TEST(TrainerTest, AnUpdateCannotChangeItsParentsActionFrame) {
  Dataset dataset = ReachingDataset(2, 7);
  TrainingOptions options = SmallOptions("mlp", 1);
  options.action_frame = kGripperFrame;
  absl::StatusOr<TrainingResult> parent = TrainPolicy(dataset, options, "", nullptr, nullptr);
  ASSERT_TRUE(parent.ok()) << parent.status();
  TrainingOptions update = SmallOptions("mlp", 1);
  update.version = "v2";
  absl::StatusOr<TrainingResult> child =
      TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr);
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_EQ(child->metadata.model_config.action_frame, "gripper");
  update.action_frame = kBaseFrame;
  EXPECT_EQ(TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  update.action_frame = "camera";
  EXPECT_EQ(TrainPolicy(dataset, update, "", nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TrainerTest, MlpBaselineLearnsReachingToo) {
  const ReachingTask task;
  absl::StatusOr<TrainingResult> result =
      TrainPolicy(ReachingDataset(20, 100), SmallOptions("mlp", 150), "", nullptr, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(result->artifact, ReachingSpec());
  ASSERT_TRUE(policy.ok()) << policy.status();
  EXPECT_EQ((*policy)->spec().model, "mlp");
  for (uint64_t seed = 5000; seed < 5004; ++seed) {
    EXPECT_LT(RunReaching(**policy, task, seed).final_error_m, 0.02) << "seed " << seed;
  }
}

TEST(TrainerTest, TrainingIsDeterministicForASeed) {
  const Dataset dataset = ReachingDataset(3, 7);
  TrainingOptions options = SmallOptions("diffusion", 3);
  const absl::StatusOr<TrainingResult> a = TrainPolicy(dataset, options, "", nullptr, nullptr);
  const absl::StatusOr<TrainingResult> b = TrainPolicy(dataset, options, "", nullptr, nullptr);
  options.seed = 43;
  const absl::StatusOr<TrainingResult> c = TrainPolicy(dataset, options, "", nullptr, nullptr);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->metadata.payload_sha256, b->metadata.payload_sha256);
  EXPECT_EQ(a->metadata.loss_curve, b->metadata.loss_curve);
  EXPECT_NE(a->metadata.payload_sha256, c->metadata.payload_sha256);
}

TEST(TrainerTest, InferenceIsDeterministicForAnEpisodeSeed) {
  const ReachingTask task;
  absl::StatusOr<TrainingResult> result =
      TrainPolicy(ReachingDataset(3, 7), SmallOptions("diffusion", 2), "", nullptr, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(result->artifact, ReachingSpec());
  ASSERT_TRUE(policy.ok()) << policy.status();
  std::mt19937_64 rng(1);
  core::GripperAction state;
  state.pose.translation_m = task.Start(1);
  const core::Observation observation = task.Observe(1, state, rng);
  auto first_chunk = [&](uint64_t seed) {
    std::unique_ptr<PolicyEpisodeState> episode = (*policy)->NewEpisode(seed);
    absl::StatusOr<core::ActionChunk> chunk = (*policy)->Infer(observation, *episode);
    EXPECT_TRUE(chunk.ok());
    return chunk->actions[15].pose.translation_m;
  };
  EXPECT_EQ(first_chunk(9), first_chunk(9));
  EXPECT_NE(first_chunk(9), first_chunk(10));
  core::Observation wrong = observation;
  wrong.feature_count = 2;
  std::unique_ptr<PolicyEpisodeState> episode = (*policy)->NewEpisode(1);
  EXPECT_EQ((*policy)->Infer(wrong, *episode).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TrainerTest, LoadPolicyRefusesCorruptionAndSpecMismatch) {
  absl::StatusOr<TrainingResult> result =
      TrainPolicy(ReachingDataset(2, 7), SmallOptions("mlp", 1), "", nullptr, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::string& bytes = result->artifact;
  ASSERT_TRUE(LoadPolicy(bytes, ReachingSpec()).ok());
  for (size_t at : {size_t{3}, size_t{30}, bytes.size() / 2, bytes.size() - 40, bytes.size() - 1}) {
    std::string corrupt = bytes;
    corrupt[at] = static_cast<char>(corrupt[at] + 1);
    EXPECT_EQ(LoadPolicy(corrupt, ReachingSpec()).status().code(), absl::StatusCode::kDataLoss)
        << "byte " << at;
  }
  ExpectedSpec other = ReachingSpec();
  other.image_feature_count = 20;
  EXPECT_EQ(LoadPolicy(bytes, other).status().code(), absl::StatusCode::kFailedPrecondition);
  other = ReachingSpec();
  other.model = "diffusion";
  EXPECT_EQ(LoadPolicy(bytes, other).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(TrainerTest, ProgressIsReportedEveryEpoch) {
  std::vector<TrainingProgress> seen;
  absl::StatusOr<TrainingResult> result = TrainPolicy(
      ReachingDataset(2, 7), SmallOptions("mlp", 4), "",
      [&](const TrainingProgress& p) { seen.push_back(p); }, nullptr);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(seen.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(seen[i].epoch, i + 1);
    EXPECT_EQ(seen[i].total_epochs, 4);
    EXPECT_DOUBLE_EQ(seen[i].loss, result->metadata.loss_curve[i]);
  }
  EXPECT_EQ(seen.back().eta_s, 0.0);
}

TEST(TrainerTest, CancellationStopsTrainingAndProducesNothing) {
  std::atomic<bool> cancel{false};
  int epochs_seen = 0;
  const absl::StatusOr<TrainingResult> result = TrainPolicy(
      ReachingDataset(2, 7), SmallOptions("diffusion", 1000), "",
      [&](const TrainingProgress& p) {
        epochs_seen = p.epoch;
        if (p.epoch == 2) cancel = true;
      },
      &cancel);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(epochs_seen, 2);
  std::atomic<bool> already{true};
  EXPECT_EQ(TrainPolicy(ReachingDataset(2, 7), SmallOptions("mlp", 5), "", nullptr, &already)
                .status()
                .code(),
            absl::StatusCode::kCancelled);
}

TEST(TrainerTest, WarmStartContinuesFromTheParent) {
  Dataset dataset = ReachingDataset(4, 7);
  TrainingOptions options = SmallOptions("diffusion", 20);
  absl::StatusOr<TrainingResult> parent = TrainPolicy(dataset, options, "", nullptr, nullptr);
  ASSERT_TRUE(parent.ok());
  // The update sees demos plus "corrections" (other episodes), in equal proportion.
  dataset.corrected = MakeEpisodes(ReachingTask{}, 2, 900);
  TrainingOptions update = SmallOptions("mlp", 2);  // the parent's model wins
  update.version = "v2";
  update.parent_version = "v1";
  update.model_config.hidden_dim = 32;  // and its network shape
  absl::StatusOr<TrainingResult> child =
      TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr);
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_EQ(child->metadata.parent_version, "v1");
  EXPECT_EQ(child->metadata.spec.model, "diffusion");
  EXPECT_EQ(child->metadata.model_config.hidden_dim, 128);
  EXPECT_EQ(child->metadata.corrected_episode_ids.size(), 2u);
  // Starting from trained weights, the first update epoch is far below a fresh model's first
  // epoch on the same data.
  TrainingOptions scratch_options = SmallOptions("diffusion", 2);
  absl::StatusOr<TrainingResult> scratch =
      TrainPolicy(dataset, scratch_options, "", nullptr, nullptr);
  ASSERT_TRUE(scratch.ok());
  EXPECT_LT(child->metadata.loss_curve.front(), 0.5 * scratch->metadata.loss_curve.front());

  update.parent_version = "v9";
  EXPECT_EQ(TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::string corrupt = parent->artifact;
  corrupt[corrupt.size() / 2] ^= 0x10;
  update.parent_version = "v1";
  EXPECT_EQ(TrainPolicy(dataset, update, corrupt, nullptr, nullptr).status().code(),
            absl::StatusCode::kDataLoss);
}

// Issue 11: a warm start must not change what the parent computes before it has learned anything.
// The new data reaches 10 cm beyond the parent's ranges (which the old range merge widened, so the
// same weights read different inputs); with zero epochs the child must answer as the parent does.
TEST(TrainerTest, ZeroEpochWarmStartReproducesTheParentOnNewData) {
  for (const std::string model : {"mlp", "diffusion"}) {
    SCOPED_TRACE(model);
    Dataset dataset = ReachingDataset(3, 7);
    absl::StatusOr<TrainingResult> parent =
        TrainPolicy(dataset, SmallOptions(model, 3), "", nullptr, nullptr);
    ASSERT_TRUE(parent.ok()) << parent.status();
    dataset.corrected = MakeEpisodes(ReachingTask{}, 2, 900);
    for (TrainingEpisode& episode : dataset.corrected) {
      for (TrainingStep& step : episode.steps) {
        step.observation.gripper_pose.translation_m.x() += 0.10;
        step.executed_action.pose.translation_m.x() += 0.10;
      }
    }
    TrainingOptions update = SmallOptions(model, 0);
    update.version = "v2";
    update.parent_version = "v1";
    absl::StatusOr<TrainingResult> child =
        TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr);
    ASSERT_TRUE(child.ok()) << child.status();
    EXPECT_EQ(child->metadata.normalization.action_max, parent->metadata.normalization.action_max);
    EXPECT_TRUE(child->metadata.loss_curve.empty());
    EXPECT_TRUE(child->metadata.normalization.sample_min.empty()) << "no training, no new box";

    absl::StatusOr<std::unique_ptr<Policy>> before = LoadPolicy(parent->artifact, ReachingSpec());
    absl::StatusOr<std::unique_ptr<Policy>> after = LoadPolicy(child->artifact, ReachingSpec());
    ASSERT_TRUE(before.ok() && after.ok());
    int compared = 0;
    for (const TrainingEpisode& episode : dataset.corrected) {
      std::unique_ptr<PolicyEpisodeState> a = (*before)->NewEpisode(5);
      std::unique_ptr<PolicyEpisodeState> b = (*after)->NewEpisode(5);
      for (size_t t = 0; t < episode.steps.size(); t += 8) {
        absl::StatusOr<core::ActionChunk> x = (*before)->Infer(episode.steps[t].observation, *a);
        absl::StatusOr<core::ActionChunk> y = (*after)->Infer(episode.steps[t].observation, *b);
        ASSERT_TRUE(x.ok() && y.ok());
        ASSERT_EQ(x->length, y->length);
        for (int k = 0; k < x->length; ++k) {
          EXPECT_EQ(x->actions[k].pose.translation_m, y->actions[k].pose.translation_m);
          EXPECT_EQ(x->actions[k].gripper_opening, y->actions[k].gripper_opening);
        }
        ++compared;
      }
    }
    EXPECT_GT(compared, 10);
  }
}

// Under the parent's normalisation corrections 10 cm beyond the demonstrations' x range lie
// beyond [-1, 1]; an update that trains widens the sampler's box to them (and no further), so a
// diffusion child can put its targets there, and the box survives the artifact's round trip.
TEST(TrainerTest, AnUpdateThatTrainsWidensTheSampleBoxToItsData) {
  Dataset dataset = ReachingDataset(3, 7);
  absl::StatusOr<TrainingResult> parent =
      TrainPolicy(dataset, SmallOptions("diffusion", 3), "", nullptr, nullptr);
  ASSERT_TRUE(parent.ok()) << parent.status();
  EXPECT_TRUE(parent->metadata.normalization.sample_min.empty()) << "from scratch: [-1, 1]";
  double corrected_max_x = -1e9;
  dataset.corrected = MakeEpisodes(ReachingTask{}, 2, 900);
  for (TrainingEpisode& episode : dataset.corrected) {
    for (TrainingStep& step : episode.steps) {
      step.executed_action.pose.translation_m.x() += 0.10;
      corrected_max_x = std::max(corrected_max_x, step.executed_action.pose.translation_m.x());
    }
  }
  TrainingOptions update = SmallOptions("diffusion", 1);
  update.version = "v2";
  update.parent_version = "v1";
  absl::StatusOr<TrainingResult> child =
      TrainPolicy(dataset, update, parent->artifact, nullptr, nullptr);
  ASSERT_TRUE(child.ok()) << child.status();
  const Normalization& n = child->metadata.normalization;
  EXPECT_EQ(n.action_max, parent->metadata.normalization.action_max) << "normalisation kept";
  ASSERT_EQ(n.sample_max.size(), static_cast<size_t>(kActionDim));
  const double half_range = 0.5 * (n.action_max[0] - n.action_min[0]);
  const double centre = 0.5 * (n.action_max[0] + n.action_min[0]);
  EXPECT_NEAR(n.sample_max[0], (corrected_max_x - centre) / half_range, 1e-4);
  EXPECT_GT(n.sample_max[0], 1.5f);
  for (int i = 0; i < kActionDim; ++i) EXPECT_LE(n.sample_min[i], -1.0f) << i;
  absl::StatusOr<Artifact> decoded = DecodeArtifact(child->artifact);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(decoded->metadata.normalization.sample_max, n.sample_max);
  EXPECT_TRUE(LoadPolicy(child->artifact, ReachingSpec()).ok());
}

}  // namespace
}  // namespace drc::policy
