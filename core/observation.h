#ifndef DRC_CORE_OBSERVATION_H_
#define DRC_CORE_OBSERVATION_H_

// What a policy sees at one control step and what it answers, as plain fixed-size values so the
// control loop can pass them around without allocating.

#include <array>
#include <cstdint>

#include "core/pose.h"

namespace drc::core {

// Upper bound on the image features an observation carries (see arm_agent's perception).
inline constexpr int kMaxImageFeatures = 32;

// The policy's input: image features from the top and wrist cameras plus proprioception.
struct Observation {
  int64_t stamp_ns = 0;
  std::array<float, kMaxImageFeatures> image_features{};
  // How many entries of image_features are meaningful.
  int feature_count = 0;
  Pose gripper_pose;
  double gripper_opening = 1.0;
};

// Upper bound on a chunk's length (the paper predicts 16 steps).
inline constexpr int kMaxPredictionHorizon = 64;

// A chunk of future actions predicted from one observation.
struct ActionChunk {
  std::array<GripperAction, kMaxPredictionHorizon> actions{};
  // Number of valid entries in actions.
  int length = 0;
  // The step index (of the episode) at which the observation was taken; action[0] is meant for
  // this step.
  int64_t first_step = 0;
};

}  // namespace drc::core

#endif  // DRC_CORE_OBSERVATION_H_
