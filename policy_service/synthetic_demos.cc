#include "policy_service/synthetic_demos.h"

#include <algorithm>
#include <string>

namespace drc::policy {
namespace {

Eigen::Vector3d UniformIn(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                          std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = lo[k] + (hi[k] - lo[k]) * unit(rng);
  return v;
}

// Moves `from` towards `to` by at most `step`.
Eigen::Vector3d StepTowards(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double step) {
  const Eigen::Vector3d delta = to - from;
  const double distance = delta.norm();
  if (distance <= step) return to;
  return from + delta * (step / distance);
}

}  // namespace

Eigen::Vector3d ReachingTask::Start(uint64_t seed) const {
  std::mt19937_64 rng(seed);
  return UniformIn(start_min, start_max, rng);
}

Eigen::Vector3d ReachingTask::Target(uint64_t seed) const {
  std::mt19937_64 rng(seed);
  UniformIn(start_min, start_max, rng);
  return UniformIn(target_min, target_max, rng);
}

core::Observation ReachingTask::Observe(uint64_t seed, const core::GripperAction& state,
                                        std::mt19937_64& rng) const {
  core::Observation observation;
  observation.feature_count = feature_count;
  const Eigen::Vector3d target = Target(seed);
  std::uniform_real_distribution<float> noise(-1.0f, 1.0f);
  for (int i = 0; i < feature_count; ++i) {
    observation.image_features[i] = i < 3 ? static_cast<float>(target[i]) : noise(rng);
  }
  observation.gripper_pose = state.pose;
  observation.gripper_opening = state.gripper_opening;
  return observation;
}

core::GripperAction ReachingTask::ExpertAction(const Eigen::Vector3d& target,
                                               const core::GripperAction& state) const {
  core::GripperAction action = state;
  action.pose.translation_m = StepTowards(state.pose.translation_m, target, speed_m_per_step);
  const bool arrived = (action.pose.translation_m - target).norm() < 1e-9;
  action.gripper_opening = arrived ? 0.0 : state.gripper_opening;
  return action;
}

TrainingEpisode ReachingTask::MakeEpisode(uint64_t seed) const {
  TrainingEpisode episode;
  episode.episode_id = "reach-" + std::to_string(seed);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
  core::GripperAction state;
  state.pose.translation_m = Start(seed);
  state.gripper_opening = 1.0;
  const Eigen::Vector3d target = Target(seed);
  for (int t = 0; t < steps; ++t) {
    TrainingStep step;
    step.observation = Observe(seed, state, rng);
    step.executed_action = ExpertAction(target, state);
    state = step.executed_action;  // An ideal arm reaches each target within the step.
    episode.steps.push_back(step);
  }
  return episode;
}

TrainingEpisode HarvestLikeTask::MakeEpisode(uint64_t seed) const {
  TrainingEpisode episode;
  episode.episode_id = "harvest-" + std::to_string(seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> millimetre(0.0, 0.002);
  std::uniform_real_distribution<float> distractor(-1.0f, 1.0f);
  const Eigen::Vector3d fruit =
      UniformIn({0.40, -0.15, 0.25}, {0.50, 0.15, 0.30}, rng);  // along the rope
  const Eigen::Vector3d box(0.20, 0.30, 0.10);
  const Eigen::Vector3d home(0.25, 0.0, 0.30);
  // Waypoints (position, opening) with the step budget of each phase, in that order.
  struct Phase {
    Eigen::Vector3d position;
    double opening;
    double rotation_z_rad;
    int steps;
  };
  const int s = steps;
  const std::vector<Phase> phases = {
      {fruit - Eigen::Vector3d(0.05, 0, 0), 1.0, 0.0, s * 30 / 100},      // approach
      {fruit, 1.0, 0.0, s * 10 / 100},                                    // align
      {fruit, 0.0, 0.0, s * 5 / 100},                                     // close
      {fruit + Eigen::Vector3d(0, 0, 0.02), 0.0, 0.0, s * 5 / 100},       // lift to unhook
      {fruit + Eigen::Vector3d(-0.08, 0, 0.02), 0.0, 0.0, s * 10 / 100},  // retreat
      {box + Eigen::Vector3d(0, 0, 0.05), 0.0, 0.3, s * 30 / 100},        // to the box
      {box + Eigen::Vector3d(0, 0, 0.05), 1.0, 0.3, 0},                   // release
  };
  core::GripperAction state;
  state.pose.translation_m = home;
  state.gripper_opening = 1.0;
  int phase_index = 0;
  int phase_step = 0;
  double rotation_z = 0.0;
  for (int t = 0; t < steps; ++t) {
    while (phase_index + 1 < static_cast<int>(phases.size()) &&
           phase_step >= phases[phase_index].steps) {
      ++phase_index;
      phase_step = 0;
    }
    const Phase& phase = phases[phase_index];
    TrainingStep step;
    core::Observation& o = step.observation;
    o.feature_count = feature_count;
    const Eigen::Vector3d seen =
        fruit + Eigen::Vector3d(millimetre(rng), millimetre(rng), millimetre(rng));
    const Eigen::Vector3d relative = seen - state.pose.translation_m;
    for (int i = 0; i < feature_count; ++i) {
      o.image_features[i] = i < 3   ? static_cast<float>(seen[i])
                            : i < 6 ? static_cast<float>(relative[i - 3])
                                    : distractor(rng);
    }
    o.gripper_pose = state.pose;
    o.gripper_opening = state.gripper_opening;
    // The expert covers the remaining distance evenly over the phase's remaining steps.
    const int remaining = std::max(1, phase.steps - phase_step);
    core::GripperAction action = state;
    action.pose.translation_m =
        state.pose.translation_m + (phase.position - state.pose.translation_m) / remaining;
    rotation_z += (phase.rotation_z_rad - rotation_z) / remaining;
    action.pose.rotation = core::ExpSO3(Eigen::Vector3d(0, 0, rotation_z));
    action.gripper_opening =
        state.gripper_opening + (phase.opening - state.gripper_opening) / remaining;
    step.executed_action = action;
    episode.steps.push_back(step);
    state = action;
    ++phase_step;
  }
  return episode;
}

std::vector<TrainingEpisode> MakeEpisodes(const ReachingTask& task, int count, uint64_t seed) {
  std::vector<TrainingEpisode> episodes;
  for (int i = 0; i < count; ++i) episodes.push_back(task.MakeEpisode(seed + i));
  return episodes;
}

std::vector<TrainingEpisode> MakeEpisodes(const HarvestLikeTask& task, int count, uint64_t seed) {
  std::vector<TrainingEpisode> episodes;
  for (int i = 0; i < count; ++i) episodes.push_back(task.MakeEpisode(seed + i));
  return episodes;
}

}  // namespace drc::policy
