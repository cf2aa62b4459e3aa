#include "policy_service/dataset.h"

#include <algorithm>
#include <cmath>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"

namespace drc::policy {
namespace {

bool ObservationIsFinite(const core::Observation& observation) {
  for (int i = 0; i < observation.feature_count; ++i) {
    if (!std::isfinite(observation.image_features[i])) return false;
  }
  return core::IsFinite(observation.gripper_pose) && std::isfinite(observation.gripper_opening);
}

}  // namespace

int64_t Dataset::SampleCount() const {
  int64_t count = 0;
  for (const auto* pool : {&demos, &corrected}) {
    for (const TrainingEpisode& episode : *pool) {
      for (const TrainingStep& step : episode.steps) count += step.sampled;
    }
  }
  return count;
}

std::vector<std::string> Dataset::EpisodeIds() const {
  std::vector<std::string> ids;
  for (const auto* pool : {&demos, &corrected}) {
    for (const TrainingEpisode& episode : *pool) ids.push_back(episode.episode_id);
  }
  return ids;
}

absl::StatusOr<int> CommonFeatureCount(const Dataset& dataset) {
  int feature_count = -1;
  for (const auto* pool : {&dataset.demos, &dataset.corrected}) {
    for (const TrainingEpisode& episode : *pool) {
      for (size_t i = 0; i < episode.steps.size(); ++i) {
        const TrainingStep& step = episode.steps[i];
        const int count = step.observation.feature_count;
        if (count < 0 || count > core::kMaxImageFeatures) {
          return absl::InvalidArgumentError(
              absl::StrCat("episode ", episode.episode_id, " step ", i, ": feature count ", count,
                           " outside [0, ", core::kMaxImageFeatures, "]"));
        }
        if (feature_count >= 0 && count != feature_count) {
          return absl::InvalidArgumentError(
              absl::StrCat("episode ", episode.episode_id, " step ", i, " has ", count,
                           " image features, earlier steps have ", feature_count));
        }
        if (!ObservationIsFinite(step.observation) || !core::IsFinite(step.executed_action.pose) ||
            !std::isfinite(step.executed_action.gripper_opening)) {
          return absl::InvalidArgumentError(
              absl::StrCat("episode ", episode.episode_id, " step ", i, " is not finite"));
        }
        feature_count = count;
      }
    }
  }
  if (feature_count < 0) return absl::FailedPreconditionError("the dataset has no steps");
  return feature_count;
}

void ObservationToVector(const core::Observation& observation, int feature_count, float* out) {
  for (int i = 0; i < feature_count; ++i) out[i] = observation.image_features[i];
  float* proprio = out + feature_count;
  const Eigen::Vector3d& p = observation.gripper_pose.translation_m;
  const Eigen::Vector3d r = core::LogSO3(observation.gripper_pose.rotation);
  for (int k = 0; k < 3; ++k) {
    proprio[k] = static_cast<float>(p[k]);
    proprio[3 + k] = static_cast<float>(r[k]);
  }
  proprio[6] = static_cast<float>(observation.gripper_opening);
}

void ActionToVector(const core::GripperAction& action, float* out) {
  const Eigen::Vector3d& p = action.pose.translation_m;
  const Eigen::Vector3d r = core::LogSO3(action.pose.rotation);
  for (int k = 0; k < 3; ++k) {
    out[k] = static_cast<float>(p[k]);
    out[3 + k] = static_cast<float>(r[k]);
  }
  out[6] = static_cast<float>(action.gripper_opening);
}

core::GripperAction VectorToAction(const float* values) {
  core::GripperAction action;
  action.pose.translation_m = Eigen::Vector3d(values[0], values[1], values[2]);
  action.pose.rotation = core::ExpSO3(Eigen::Vector3d(values[3], values[4], values[5]));
  action.gripper_opening = std::clamp(static_cast<double>(values[6]), 0.0, 1.0);
  return action;
}

SampleSet BuildSamples(const std::vector<TrainingEpisode>& episodes, const SampleLayout& layout) {
  SampleSet samples;
  for (const TrainingEpisode& episode : episodes) {
    for (const TrainingStep& step : episode.steps) samples.count += step.sampled;
  }
  const int frame_dim = FrameDim(layout.feature_count);
  const int observation_dim = layout.ObservationDim();
  const int chunk_dim = layout.ActionChunkDim();
  samples.observations.resize(samples.count * observation_dim);
  samples.actions.resize(samples.count * chunk_dim);
  int64_t row = 0;
  for (const TrainingEpisode& episode : episodes) {
    const int64_t n = static_cast<int64_t>(episode.steps.size());
    for (int64_t t = 0; t < n; ++t) {
      if (!episode.steps[t].sampled) continue;
      float* obs = samples.observations.data() + row * observation_dim;
      for (int frame = 0; frame < layout.history; ++frame) {
        const int64_t source = std::max<int64_t>(0, t - frame * layout.history_lag);
        ObservationToVector(episode.steps[source].observation, layout.feature_count,
                            obs + frame * frame_dim);
      }
      float* act = samples.actions.data() + row * chunk_dim;
      for (int k = 0; k < layout.horizon; ++k) {
        ChunkActionToVector(episode, t, k, layout, act + k * kActionDim);
      }
      ++row;
    }
  }
  return samples;
}

void ChunkActionToVector(const TrainingEpisode& episode, int64_t t, int k,
                         const SampleLayout& layout, float* out) {
  const int64_t last = static_cast<int64_t>(episode.steps.size()) - 1;
  const core::GripperAction& action = episode.steps[std::min<int64_t>(last, t + k)].executed_action;
  ActionToVector(action, out);
  if (layout.gripper_frame) {
    const Eigen::Vector3d& gripper = episode.steps[t].observation.gripper_pose.translation_m;
    for (int i = 0; i < 3; ++i) {
      out[i] = static_cast<float>(action.pose.translation_m[i] - gripper[i]);
    }
  }
}

namespace {

bool Pressed(core::StepSegment segment) {
  return segment == core::StepSegment::kHeld || segment == core::StepSegment::kTakeover;
}

// Whether step t starts a press: held or takeover after a step that was neither.
bool StartsPress(const std::vector<TrainingStep>& steps, int64_t t) {
  return Pressed(steps[t].segment) && (t == 0 || !Pressed(steps[t - 1].segment));
}

// Calls visit(c) for each of the policy's own (autonomous) steps c among the `window` before the
// press that starts at `press`, nearest first, stopping at an earlier press. A step is so visited
// by the press that follows it only: were it within `window` of a later press, the earlier press
// between them would be nearer still.
template <typename Visit>
void ForEachOwnStepBeforePress(const std::vector<TrainingStep>& steps, int64_t press, int window,
                               Visit visit) {
  for (int64_t c = press - 1; c >= std::max<int64_t>(0, press - window); --c) {
    if (Pressed(steps[c].segment)) break;
    if (steps[c].segment == core::StepSegment::kAutonomous) visit(c);
  }
}

int64_t CountSampled(const std::vector<TrainingStep>& steps) {
  int64_t sampled = 0;
  for (const TrainingStep& step : steps) sampled += step.sampled;
  return sampled;
}

}  // namespace

int64_t SelectInterventionSamples(TrainingEpisode& episode, int context_steps) {
  std::vector<TrainingStep>& steps = episode.steps;
  const int64_t n = static_cast<int64_t>(steps.size());
  for (TrainingStep& step : steps) step.sampled = step.segment != core::StepSegment::kAutonomous;
  for (int64_t t = 0; t < n; ++t) {
    if (!StartsPress(steps, t)) continue;
    for (int64_t c = std::max<int64_t>(0, t - context_steps); c < t; ++c) steps[c].sampled = true;
  }
  return CountSampled(steps);
}

int64_t ExcludeStepsBeforePresses(TrainingEpisode& episode, int excluded_steps) {
  std::vector<TrainingStep>& steps = episode.steps;
  const int64_t n = static_cast<int64_t>(steps.size());
  for (int64_t t = 0; t < n; ++t) {
    if (!StartsPress(steps, t)) continue;
    ForEachOwnStepBeforePress(steps, t, excluded_steps,
                              [&](int64_t c) { steps[c].sampled = false; });
  }
  return CountSampled(steps);
}

int64_t RelabelStepsBeforePresses(TrainingEpisode& episode, int relabelled_steps) {
  std::vector<TrainingStep>& steps = episode.steps;
  const int64_t n = static_cast<int64_t>(steps.size());
  int64_t relabelled = 0;
  for (int64_t press = 0; press < n; ++press) {
    if (!StartsPress(steps, press)) continue;
    const bool drc = steps[press].segment == core::StepSegment::kHeld;
    int64_t release = press;
    while (release + 1 < n && steps[release + 1].segment == core::StepSegment::kHeld) ++release;
    const core::Offset& offset = steps[release].drc_offset;
    const double first_opening = steps[press].executed_action.gripper_opening;
    ForEachOwnStepBeforePress(steps, press, relabelled_steps, [&](int64_t c) {
      core::GripperAction& action = steps[c].executed_action;
      if (drc) {
        action.pose = core::ApplyOffset(offset, action.pose);
      } else {
        action.gripper_opening = first_opening;
      }
      ++relabelled;
    });
  }
  return relabelled;
}

}  // namespace drc::policy
