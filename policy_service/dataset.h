#ifndef DRC_POLICY_SERVICE_DATASET_H_
#define DRC_POLICY_SERVICE_DATASET_H_

// In-memory training data and the fixed vector layouts the learned models read and write.
//
// Observation vector of one frame (feature_count + 7 floats): the image features, then the
// measured gripper position xyz (m), its rotation as a rotation vector (core::LogSO3, rad) and
// the gripper opening. Action vector (7 floats): target position xyz, rotation vector, opening.
// Rotation vectors are continuous away from a rotation of pi; the tasks' grippers stay far from
// that.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/intervention.h"
#include "core/observation.h"
#include "core/pose.h"

namespace drc::policy {

inline constexpr int kActionDim = 7;
inline constexpr int kProprioceptionDim = 7;

// One recorded control step: what the policy saw and what was executed (a'_t, after the
// operator's correction). Training uses the executed action, never the policy's own a_t.
struct TrainingStep {
  core::Observation observation;
  core::GripperAction executed_action;
  // What the step was (who shaped the executed action).
  core::StepSegment segment = core::StepSegment::kAutonomous;
  // The DRC offset applied at this step (zero outside DRC; the full offset v while held).
  core::Offset drc_offset;
  // Whether a training sample is cut at this step. A sample's observation history and action
  // chunk read the episode's neighbouring steps whether or not they are sampled.
  bool sampled = true;
};

struct TrainingEpisode {
  std::string episode_id;
  // In step order.
  std::vector<TrainingStep> steps;
};

// D_P (demonstrations) and D_H (corrected episodes).
struct Dataset {
  std::vector<TrainingEpisode> demos;
  std::vector<TrainingEpisode> corrected;

  // Steps a training sample is cut at (TrainingStep::sampled).
  int64_t SampleCount() const;
  std::vector<std::string> EpisodeIds() const;
};

// The feature count every step of the dataset shares. FAILED_PRECONDITION when the dataset has
// no steps; INVALID_ARGUMENT when steps disagree, a count is outside [0, kMaxImageFeatures] or a
// value is not finite.
absl::StatusOr<int> CommonFeatureCount(const Dataset& dataset);

inline int FrameDim(int feature_count) { return feature_count + kProprioceptionDim; }

// Writes FrameDim(feature_count) floats to `out`.
void ObservationToVector(const core::Observation& observation, int feature_count, float* out);
// Writes kActionDim floats to `out`.
void ActionToVector(const core::GripperAction& action, float* out);
// Inverse of ActionToVector; the opening is clamped to [0, 1].
core::GripperAction VectorToAction(const float* values);

// How a training sample is cut from an episode.
struct SampleLayout {
  int feature_count = 0;
  // Actions per sample (the prediction horizon).
  int horizon = 16;
  // Frames per observation: 1 (current) or 2 (current, then the one `history_lag` steps back,
  // clamped at the episode start).
  int history = 2;
  int history_lag = 8;
  // Target positions relative to the gripper position at the sample's step (ModelConfig's
  // kGripperFrame) instead of in the base frame.
  bool gripper_frame = false;

  int ObservationDim() const { return history * FrameDim(feature_count); }
  int ActionChunkDim() const { return horizon * kActionDim; }
};

// Flat row-major training samples: one per sampled step of every episode, the observation at t and
// the executed actions t .. t + horizon - 1, padded with the episode's last action.
struct SampleSet {
  int64_t count = 0;
  // count x layout.ObservationDim()
  std::vector<float> observations;
  // count x layout.ActionChunkDim()
  std::vector<float> actions;
};

SampleSet BuildSamples(const std::vector<TrainingEpisode>& episodes, const SampleLayout& layout);

// Writes the kActionDim floats of action k of the chunk cut at step t (the executed action of
// step min(t + k, last), in the layout's frame) to `out`.
void ChunkActionToVector(const TrainingEpisode& episode, int64_t t, int k,
                         const SampleLayout& layout, float* out);

// Keeps as samples only the steps the operator shaped (held, decaying, takeover) and the
// `context_steps` before each press (a held or takeover step after one that was neither), the
// drc.v1.CorrectionSelection STEPS_INTERVENTIONS choice. Returns the number of sampled steps.
int64_t SelectInterventionSamples(TrainingEpisode& episode, int context_steps);

// Leaves out of the samples the policy's own (autonomous) steps among the `excluded_steps`
// before each press: the stretch the operator judged to be going wrong by pressing, which the
// press's reaction time puts before it. The drc.v1.CorrectionSelection
// exclude_before_press_steps choice, applied after the step choice. Returns the number of
// sampled steps.
int64_t ExcludeStepsBeforePresses(TrainingEpisode& episode, int excluded_steps);

// Relabels the policy's own (autonomous) steps among the `relabelled_steps` before each press
// (a held or takeover step after one that was neither) with the correction the press made, as if
// the operator had made it without their reaction time:
// - a DRC press (held): each step's executed target a_t becomes v ∘ a_t, with v the offset of the
//   press's last held step, the correction the operator had reached on release; the opening is
//   kept (DRC offsets the pose only);
// - a takeover: each step's opening becomes the one the press executed first (the operator's
//   first command: in harvest most takeovers reopen jaws the policy had shut too early); the
//   pose is kept (a takeover replaces the target where the arm is, so it has no offset to carry
//   back).
// The stretch stops early at an earlier press, so a step is relabelled once, by the press that
// follows it. The drc.v1.CorrectionSelection relabel_before_press_steps choice. Returns the
// number of relabelled steps.
int64_t RelabelStepsBeforePresses(TrainingEpisode& episode, int relabelled_steps);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_DATASET_H_
