#ifndef DRC_POLICY_SERVICE_SYNTHETIC_DEMOS_H_
#define DRC_POLICY_SERVICE_SYNTHETIC_DEMOS_H_

// Synthetic demonstrations for tests and benchmarks of the learner (not the simulator's tasks):
// a scripted expert on an ideal kinematic gripper, with the goal given in the image features.

#include <cstdint>
#include <random>
#include <vector>

#include "core/observation.h"
#include "policy_service/dataset.h"

namespace drc::policy {

// Reaching: from a random start the gripper moves straight to a target at a bounded speed,
// closes when it arrives and stays. Features: [0..2] target xyz, the rest uniform noise in
// [-1, 1] (distractors).
struct ReachingTask {
  int feature_count = 6;
  int steps = 60;
  double speed_m_per_step = 0.02;
  // Start and target positions are drawn uniformly from these boxes (metres).
  Eigen::Vector3d start_min{0.20, -0.15, 0.15};
  Eigen::Vector3d start_max{0.30, 0.15, 0.25};
  Eigen::Vector3d target_min{0.35, -0.10, 0.05};
  Eigen::Vector3d target_max{0.45, 0.10, 0.12};

  // An episode seeded by `seed`; its id is "reach-<seed>".
  TrainingEpisode MakeEpisode(uint64_t seed) const;
  // The observation at a pose for the episode of `seed` (fresh distractor noise from `rng`).
  core::Observation Observe(uint64_t seed, const core::GripperAction& state,
                            std::mt19937_64& rng) const;
  Eigen::Vector3d Target(uint64_t seed) const;
  Eigen::Vector3d Start(uint64_t seed) const;
  // The expert's next action from the gripper's current state.
  core::GripperAction ExpertAction(const Eigen::Vector3d& target,
                                   const core::GripperAction& state) const;
};

// Harvest-like: approach a fruit at a random place, align, close, lift to unhook, retreat, move
// to a fixed box and release, with a slight rotation on the way. `feature_count` >= 6: [0..2]
// fruit position with 2 mm noise, [3..5] fruit relative to the gripper, the rest distractors.
struct HarvestLikeTask {
  int feature_count = 20;
  int steps = 400;

  TrainingEpisode MakeEpisode(uint64_t seed) const;
};

std::vector<TrainingEpisode> MakeEpisodes(const ReachingTask& task, int count, uint64_t seed);
std::vector<TrainingEpisode> MakeEpisodes(const HarvestLikeTask& task, int count, uint64_t seed);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_SYNTHETIC_DEMOS_H_
