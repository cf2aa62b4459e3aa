#include "policy_service/dataset.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "policy_service/synthetic_demos.h"

namespace drc::policy {
namespace {

TrainingEpisode LineEpisode(int steps, int features) {
  TrainingEpisode episode;
  episode.episode_id = "line";
  for (int t = 0; t < steps; ++t) {
    TrainingStep step;
    step.observation.feature_count = features;
    for (int i = 0; i < features; ++i) step.observation.image_features[i] = 100.0f * t + i;
    step.observation.gripper_pose.translation_m = Eigen::Vector3d(t, 0, 0);
    step.executed_action.pose.translation_m = Eigen::Vector3d(t + 0.5, 0, 0);
    step.executed_action.gripper_opening = t == steps - 1 ? 0.25 : 1.0;
    episode.steps.push_back(step);
  }
  return episode;
}

// LineEpisode(segments.size(), 1) with these segments, A autonomous, H held, D decaying and T
// takeover, one letter per step.
TrainingEpisode SegmentedEpisode(const std::string& segments) {
  TrainingEpisode episode = LineEpisode(static_cast<int>(segments.size()), 1);
  const std::map<char, core::StepSegment> by_letter = {{'A', core::StepSegment::kAutonomous},
                                                       {'H', core::StepSegment::kHeld},
                                                       {'D', core::StepSegment::kDecaying},
                                                       {'T', core::StepSegment::kTakeover}};
  for (size_t t = 0; t < segments.size(); ++t) episode.steps[t].segment = by_letter.at(segments[t]);
  return episode;
}

std::vector<int> SampledSteps(const TrainingEpisode& episode) {
  std::vector<int> sampled;
  for (size_t t = 0; t < episode.steps.size(); ++t) {
    if (episode.steps[t].sampled) sampled.push_back(static_cast<int>(t));
  }
  return sampled;
}

TEST(DatasetTest, SamplesPadWithTheLastActionAndClampTheHistory) {
  const SampleLayout layout{.feature_count = 2, .horizon = 4, .history = 2, .history_lag = 3};
  const SampleSet samples = BuildSamples({LineEpisode(5, 2)}, layout);
  ASSERT_EQ(samples.count, 5);
  ASSERT_EQ(samples.observations.size(), 5u * 2 * (2 + 7));
  ASSERT_EQ(samples.actions.size(), 5u * 4 * 7);
  auto action_x = [&](int row, int k) { return samples.actions[(row * 4 + k) * 7]; };
  EXPECT_FLOAT_EQ(action_x(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(action_x(0, 3), 3.5f);
  EXPECT_FLOAT_EQ(action_x(3, 1), 4.5f);
  EXPECT_FLOAT_EQ(action_x(3, 3), 4.5f);  // padded
  EXPECT_FLOAT_EQ(samples.actions[(4 * 4 + 3) * 7 + 6], 0.25f);
  auto frame_feature = [&](int row, int frame) {
    return samples.observations[row * 18 + frame * 9];
  };
  EXPECT_FLOAT_EQ(frame_feature(1, 0), 100.0f);
  EXPECT_FLOAT_EQ(frame_feature(1, 1), 0.0f);               // clamped to step 0
  EXPECT_FLOAT_EQ(frame_feature(4, 1), 100.0f);             // step 4 - 3
  EXPECT_FLOAT_EQ(samples.observations[4 * 18 + 2], 4.0f);  // gripper x after the features
}

// In the gripper frame every action of a chunk is its target minus the gripper position at the
// step the chunk is cut at (rotation and opening unchanged).
TEST(DatasetTest, GripperFrameSamplesSubtractTheGripperAtTheirStep) {
  const SampleLayout layout{
      .feature_count = 2, .horizon = 4, .history = 1, .history_lag = 3, .gripper_frame = true};
  TrainingEpisode episode = LineEpisode(5, 2);
  for (TrainingStep& step : episode.steps) step.observation.gripper_pose.translation_m.y() = 0.25;
  const SampleSet samples = BuildSamples({episode}, layout);
  ASSERT_EQ(samples.count, 5);
  auto action = [&](int row, int k, int i) { return samples.actions[(row * 4 + k) * 7 + i]; };
  EXPECT_FLOAT_EQ(action(0, 0, 0), 0.5f);    // target x 0.5, gripper x 0
  EXPECT_FLOAT_EQ(action(2, 0, 0), 0.5f);    // 2.5 - 2
  EXPECT_FLOAT_EQ(action(2, 3, 0), 2.5f);    // step 5 is past the end: 4.5 - 2
  EXPECT_FLOAT_EQ(action(2, 1, 1), -0.25f);  // target y 0, gripper y 0.25
  EXPECT_FLOAT_EQ(action(4, 0, 6), 0.25f);   // the opening stays absolute
  EXPECT_FLOAT_EQ(samples.observations[2 * 9 + 2], 2.0f) << "observations stay as measured";
}

TEST(DatasetTest, FeatureCountMustAgreeAndTheDatasetMustHaveSteps) {
  Dataset empty;
  EXPECT_EQ(CommonFeatureCount(empty).status().code(), absl::StatusCode::kFailedPrecondition);
  empty.demos.push_back(TrainingEpisode{"no-steps", {}});
  EXPECT_EQ(CommonFeatureCount(empty).status().code(), absl::StatusCode::kFailedPrecondition);
  Dataset mixed;
  mixed.demos.push_back(LineEpisode(3, 2));
  mixed.corrected.push_back(LineEpisode(3, 4));
  EXPECT_EQ(CommonFeatureCount(mixed).status().code(), absl::StatusCode::kInvalidArgument);
  mixed.corrected = {LineEpisode(3, 2)};
  EXPECT_EQ(*CommonFeatureCount(mixed), 2);
  mixed.corrected[0].steps[1].executed_action.gripper_opening = std::nan("");
  EXPECT_EQ(CommonFeatureCount(mixed).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(DatasetTest, ActionVectorRoundTrips) {
  core::GripperAction action;
  action.pose.translation_m = Eigen::Vector3d(0.1, -0.2, 0.3);
  action.pose.rotation = core::ExpSO3(Eigen::Vector3d(0.2, -0.1, 0.4));
  action.gripper_opening = 0.3;
  float v[kActionDim];
  ActionToVector(action, v);
  const core::GripperAction back = VectorToAction(v);
  EXPECT_NEAR((back.pose.translation_m - action.pose.translation_m).norm(), 0.0, 1e-6);
  EXPECT_NEAR(core::AngleBetween(back.pose.rotation, action.pose.rotation), 0.0, 1e-6);
  EXPECT_NEAR(back.gripper_opening, 0.3, 1e-6);
}

TEST(DatasetTest, SyntheticHarvestDemoHasTheRequestedShape) {
  const TrainingEpisode episode = HarvestLikeTask{}.MakeEpisode(3);
  ASSERT_EQ(episode.steps.size(), 400u);
  EXPECT_EQ(episode.steps[0].observation.feature_count, 20);
  // It closes on the fruit and opens again over the box.
  EXPECT_LT(episode.steps[200].executed_action.gripper_opening, 0.05);
  EXPECT_GT(episode.steps.back().executed_action.gripper_opening, 0.95);
  Dataset dataset;
  dataset.demos = {episode};
  EXPECT_EQ(*CommonFeatureCount(dataset), 20);
}

TEST(DatasetTest, InterventionSelectionKeepsShapedStepsAndContextAndChunksStillReadTheRest) {
  TrainingEpisode episode = SegmentedEpisode("AAAAHHDAAATA");
  EXPECT_EQ(SelectInterventionSamples(episode, 2), 4 + 2 + 2);
  EXPECT_EQ(SampledSteps(episode), (std::vector<int>{2, 3, 4, 5, 6, 8, 9, 10}));
  EXPECT_EQ(SelectInterventionSamples(episode, 0), 4);

  const SampleLayout layout{.feature_count = 1, .horizon = 3, .history = 2, .history_lag = 2};
  const SampleSet samples = BuildSamples({episode}, layout);
  ASSERT_EQ(samples.count, 4);
  // Row 0 is step 4: its chunk is steps 4..6 and its older frame step 2, unsampled or not.
  EXPECT_FLOAT_EQ(samples.actions[0], 4.5f);
  EXPECT_FLOAT_EQ(samples.actions[2 * 7], 6.5f);
  EXPECT_FLOAT_EQ(samples.observations[(1 + 7) + 1], 2.0f);  // second frame's x
  // Row 3 is step 10.
  EXPECT_FLOAT_EQ(samples.actions[3 * 3 * 7], 10.5f);
}

TEST(DatasetTest, ExclusionBeforePressesLeavesOutOnlyThePolicysOwnStepsBeforeEachPress) {
  // Two presses (steps 3 and 9); the decaying steps 5-6 are the first press's offset, not the
  // policy's own, and the takeover at 10 continues the press that began at 9.
  TrainingEpisode episode = SegmentedEpisode("AAAHHDDAAHTA");
  // Whole episode, 0 excluded: every step.
  EXPECT_EQ(ExcludeStepsBeforePresses(episode, 0), 12);
  // Whole episode, 3 excluded: steps 0-2 before the first press, and of 6-8 before the second
  // only 7 and 8 (6 is decaying).
  EXPECT_EQ(ExcludeStepsBeforePresses(episode, 3), 7);
  EXPECT_EQ(SampledSteps(episode), (std::vector<int>{3, 4, 5, 6, 9, 10, 11}));
  // After an intervention selection with 4 context steps (0-2 and 7-8 autonomous), 2 excluded
  // keep only the context beyond them: step 0.
  for (TrainingStep& step : episode.steps) step.sampled = true;
  EXPECT_EQ(SelectInterventionSamples(episode, 4), 11);
  EXPECT_EQ(ExcludeStepsBeforePresses(episode, 2), 7);
  EXPECT_EQ(SampledSteps(episode), (std::vector<int>{0, 3, 4, 5, 6, 9, 10}));
}

TEST(DatasetTest, RelabellingBeforePressesGivesThePolicysOwnStepsTheCorrectionOfThePressAfterThem) {
  // DRC presses at 3 (released at 4), 9 (released at 10, then a takeover at 11 continues it)
  // and 13; a takeover press at 16 that opens the jaws to 0.6.
  TrainingEpisode episode = SegmentedEpisode("AAAHHDDAAHHTAHAATA");
  episode.steps[16].executed_action.gripper_opening = 0.6;
  episode.steps[3].drc_offset.translation_m = Eigen::Vector3d(0.05, 0.0, 0.0);
  episode.steps[4].drc_offset.translation_m = Eigen::Vector3d(0.1, 0.0, 0.0);
  episode.steps[10].drc_offset.translation_m = Eigen::Vector3d(0.0, 0.2, 0.0);
  episode.steps[13].drc_offset.rotation_rad = Eigen::Vector3d(0.0, 0.0, 0.1);
  const TrainingEpisode original = episode;
  // 0-2 with step 4's offset; 7-8 with step 10's (6 is decaying, the first press's own); 12 with
  // step 13's (the stretch stops at the takeover at 11); 14-15 with step 16's opening.
  EXPECT_EQ(RelabelStepsBeforePresses(episode, 3), 3 + 2 + 1 + 2);
  auto moved = [&](int t) {
    return (episode.steps[t].executed_action.pose.translation_m -
            original.steps[t].executed_action.pose.translation_m)
        .eval();
  };
  for (int t : {0, 1, 2}) EXPECT_TRUE(moved(t).isApprox(Eigen::Vector3d(0.1, 0.0, 0.0))) << t;
  for (int t : {7, 8}) EXPECT_TRUE(moved(t).isApprox(Eigen::Vector3d(0.0, 0.2, 0.0))) << t;
  for (int t : {3, 4, 5, 6, 9, 10, 11, 13, 14, 15, 16, 17}) {
    EXPECT_TRUE(moved(t).isZero()) << t;
    EXPECT_NEAR(core::AngleBetween(episode.steps[t].executed_action.pose.rotation,
                                   original.steps[t].executed_action.pose.rotation),
                0.0, 1e-12)
        << t;
  }
  EXPECT_TRUE(moved(12).isZero());
  EXPECT_NEAR(core::AngleBetween(episode.steps[12].executed_action.pose.rotation,
                                 original.steps[12].executed_action.pose.rotation),
              0.1, 1e-9);
  for (size_t t = 0; t < episode.steps.size(); ++t) {
    EXPECT_EQ(episode.steps[t].executed_action.gripper_opening,
              t == 14 || t == 15 ? 0.6 : original.steps[t].executed_action.gripper_opening)
        << t;
    EXPECT_TRUE(episode.steps[t].sampled);
  }

  TrainingEpisode one = original;
  EXPECT_EQ(RelabelStepsBeforePresses(one, 1), 4);  // steps 2, 8, 12 and 15
  EXPECT_EQ(RelabelStepsBeforePresses(one = original, 0), 0);
}

}  // namespace
}  // namespace drc::policy
