// drc-sim-replay: replays stored simulated episodes through the simulator and prints what the
// store cannot hold: the ground truth (where the object really was relative to the gripper) at
// each step, or at each grasp attempt.
//
// The simulator is deterministic given the scene seed and the executed targets, so writing a
// stored episode's executed actions (a'_t, what the arm sent to the backend, 0.1 s apart) into a
// fresh SimWorld reset with the episode's object and seed reproduces its world. Each replay is
// checked: its outcome and score must match the stored ones, or the replay says it diverged
// (the episode ran with other simulator parameters, or was stopped from outside). The failure it
// prints is the simulator's cause, the episode's first failure event.
//
//   drc-sim-replay --db RUN/drc.db --label harvest-r2-eval-raspberry [--failure missed_fruit]
//   drc-sim-replay --db RUN/drc.db --task wipe
//   drc-sim-replay --db RUN/drc.db --episode ID --steps
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "arm_agent/sim/sim_world.h"
#include "storage/store.h"

namespace {

using drc::arm::sim::SimParams;
using drc::arm::sim::SimWorld;
using drc::arm::sim::Task;

constexpr int kAllSteps = 1 << 30;

struct Replay {
  std::string outcome;
  double score = 0.0;
  // SimWorld's cause: the episode's first failure event (harvest).
  std::string failure;
};

const char* FruitStateName(drc::arm::sim::FruitState state) {
  using drc::arm::sim::FruitState;
  switch (state) {
    case FruitState::kHanging:
      return "hanging";
    case FruitState::kGraspedHooked:
      return "grasped (hooked)";
    case FruitState::kCarried:
      return "carried";
    case FruitState::kInBox:
      return "in the box";
    case FruitState::kDropped:
      return "dropped";
  }
  return "?";
}

drc::core::GripperAction ExecutedTarget(const drc::storage::StepRow& step) {
  drc::core::GripperAction action;
  const drc::storage::ActionValue& a = step.executed_action;
  action.pose.translation_m = Eigen::Vector3d(a.pose.x_m, a.pose.y_m, a.pose.z_m);
  action.pose.rotation = Eigen::Quaterniond(a.pose.qw, a.pose.qx, a.pose.qy, a.pose.qz);
  action.gripper_opening = a.gripper_opening;
  return action;
}

struct ReplayOptions {
  // The arm's control period (drc-arm --rate-hz 10 in drc-experiment).
  double period_s = 0.1;
  // drc-arm --sim-settle-scale of the run.
  double settle_scale = 1.0;
  // The episodes' time limit (drc-experiment --episode-time-limit-s; 30 s under --quick).
  double time_limit_s = 60.0;
  bool every_step = false;
};

Replay ReplayEpisode(const drc::storage::EpisodeRow& episode,
                     const std::vector<drc::storage::StepRow>& steps,
                     const ReplayOptions& options) {
  const bool harvest = episode.start.task == "harvest";
  const bool every_step = options.every_step;
  SimParams params;
  params.arm.rail_settle_max_m *= options.settle_scale;
  SimWorld world(harvest ? Task::kHarvest : Task::kWipe, params);
  drc::arm::EpisodeSetup setup;
  setup.object = episode.start.object;
  setup.seed = episode.start.seed;
  setup.time_limit_s = options.time_limit_s;
  if (absl::Status status = world.Reset(setup); !status.ok()) {
    return {"error", -1.0, status.ToString()};
  }
  const double held_aperture = world.HeldAperture();
  double previous_aperture = world.aperture_m();
  drc::arm::sim::FruitState previous_state = world.fruit_state();
  for (const drc::storage::StepRow& step : steps) {
    world.Step(ExecutedTarget(step), options.period_s);
    if (harvest && world.fruit_state() != previous_state) {
      // A hooked fruit back on the rope was let go (the jaws opened) or torn off (pulled
      // sideways or down); SimWorld names the cause only when the episode ends.
      const bool lost = previous_state == drc::arm::sim::FruitState::kGraspedHooked &&
                        world.fruit_state() == drc::arm::sim::FruitState::kHanging;
      const char* how = !lost                                        ? ""
                        : world.aperture_m() > held_aperture + 0.001 ? " (let go: released_hooked)"
                                                                     : " (torn off: stem_tear)";
      std::printf("  step %4u  fruit %s%s, jaws %.1f mm, commanded opening %.2f\n", step.step_index,
                  FruitStateName(world.fruit_state()), how, world.aperture_m() * 1e3,
                  step.executed_action.gripper_opening);
    }
    previous_state = world.fruit_state();
    const double aperture = world.aperture_m();
    const bool grasp_attempt = aperture <= held_aperture && previous_aperture > held_aperture;
    if (harvest && (every_step || grasp_attempt)) {
      const Eigen::Vector3d fruit = world.FruitInGripper();
      std::printf(
          "  step %4u  %s jaws %5.1f mm  fruit in gripper x %6.1f y %6.1f z %6.1f mm  %s%s\n",
          step.step_index, grasp_attempt ? "GRASP" : "     ", aperture * 1e3, fruit.x() * 1e3,
          fruit.y() * 1e3, fruit.z() * 1e3, world.Status().phase.c_str(),
          world.GroundTruth().failing ? "  failing" : "");
    } else if (!harvest && every_step) {
      // Where the cloth is against the stain's centre (in the board plane: x and z) and against
      // where the ideal expert would put it now (x, y toward the board, z).
      const drc::arm::SimGroundTruth truth = world.GroundTruth();
      const Eigen::Vector3d tip = world.actual_pose().translation_m;
      const Eigen::Vector2d to_stain =
          world.stain().center_xz_m - Eigen::Vector2d(tip.x(), tip.z());
      const Eigen::Vector3d to_desired = truth.desired_pose.translation_m - tip;
      std::printf(
          "  step %4u  contact %d  stain left %d of %d  to stain centre x %6.1f z %6.1f mm  "
          "to desired x %6.1f y %6.1f z %6.1f mm  %s%s\n",
          step.step_index, world.in_contact() ? 1 : 0, world.stain().remaining_cells,
          world.stain().total_cells, to_stain.x() * 1e3, to_stain.y() * 1e3, to_desired.x() * 1e3,
          to_desired.y() * 1e3, to_desired.z() * 1e3, world.Status().phase.c_str(),
          truth.failing ? "  failing" : "");
    }
    previous_aperture = aperture;
    if (world.Status().done) break;
  }
  const drc::arm::TaskStatus status = world.Status();
  return {status.done ? status.outcome : "unfinished", status.score, status.failure};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "drc-sim-replay: replays stored simulated episodes through the simulator and prints the "
      "ground truth at each grasp attempt (harvest) or each step (--steps)."};
  std::string db;
  std::string episode_id;
  std::string label;
  std::string task;
  std::string failure;
  ReplayOptions options;
  app.add_option("--db", db,
                 "the run's drc.db (opened as drc-server opens it: an older schema is migrated; "
                 "copy it first to keep the original untouched)")
      ->required();
  app.add_option("--episode", episode_id, "one episode");
  app.add_option("--label", label, "every episode with this label");
  app.add_option("--task", task, "every episode of this task (harvest, wipe)");
  app.add_option("--failure", failure, "only episodes that failed this way");
  app.add_flag("--steps", options.every_step, "print every step, not only the grasp attempts");
  app.add_option("--period-s", options.period_s, "the arm's control period in seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--sim-settle-scale", options.settle_scale, "the run's drc-arm --sim-settle-scale")
      ->check(CLI::Range(0.0, 5.0))
      ->capture_default_str();
  app.add_option("--time-limit-s", options.time_limit_s,
                 "the episodes' time limit in simulated seconds (drc-experiment "
                 "--episode-time-limit-s; 30 for a --quick run)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (episode_id.empty() && label.empty() && task.empty()) {
    std::fprintf(stderr, "drc-sim-replay: give --episode, --label or --task\n");
    return 2;
  }
  if (!std::filesystem::is_regular_file(db)) {
    std::fprintf(stderr, "drc-sim-replay: no store at %s\n", db.c_str());
    return 1;
  }
  drc::storage::StoreOptions store_options;
  store_options.path = db;
  absl::StatusOr<std::unique_ptr<drc::storage::Store>> store =
      drc::storage::Store::Open(store_options);
  if (!store.ok()) {
    std::fprintf(stderr, "drc-sim-replay: %s\n", store.status().ToString().c_str());
    return 1;
  }
  drc::storage::EpisodeFilter filter;
  if (!episode_id.empty()) filter.episode_ids.push_back(episode_id);
  filter.label = label;
  filter.task = task;
  absl::StatusOr<std::vector<drc::storage::EpisodeRow>> episodes =
      (*store)->ListEpisodes(filter, 10000, 0);
  if (!episodes.ok()) {
    std::fprintf(stderr, "drc-sim-replay: %s\n", episodes.status().ToString().c_str());
    return 1;
  }
  std::map<std::string, int> failures;
  int replayed = 0;
  int diverged = 0;
  for (const drc::storage::EpisodeRow& episode : *episodes) {
    if (!episode.ended) continue;
    if (!failure.empty() && episode.failure != failure) continue;
    std::printf("%s seed %llu %s: stored %s%s%s\n", episode.start.episode_id.c_str(),
                static_cast<unsigned long long>(episode.start.seed), episode.start.object.c_str(),
                episode.outcome.c_str(), episode.failure.empty() ? "" : " / ",
                episode.failure.c_str());
    absl::StatusOr<std::vector<drc::storage::StepRow>> steps =
        (*store)->ReadSteps(episode.start.episode_id, -1, kAllSteps, false);
    if (!steps.ok()) {
      std::fprintf(stderr, "drc-sim-replay: %s\n", steps.status().ToString().c_str());
      return 1;
    }
    const Replay replay = ReplayEpisode(episode, *steps, options);
    // The stored failure may differ from the replay's: runs before 2026-12-16 evening stored
    // the last failure event, not the first. Outcome and score must match.
    const bool same = replay.outcome == episode.outcome && replay.score == episode.score;
    std::printf("  replayed %s%s%s%s\n", replay.outcome.c_str(),
                replay.failure.empty() ? "" : " / ", replay.failure.c_str(),
                same ? "" : "  (DIVERGED from the stored episode)");
    if (!replay.failure.empty()) ++failures[replay.failure];
    ++replayed;
    if (!same) ++diverged;
  }
  std::printf("%d episode(s) replayed, %d diverged; first failures:", replayed, diverged);
  for (const auto& [name, count] : failures) std::printf(" %s %d", name.c_str(), count);
  std::printf("\n");
  return diverged == 0 ? 0 : 3;
}
