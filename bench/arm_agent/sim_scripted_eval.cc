// Runs the sim-only scripted policy (NOT a learned policy) through the bare open-loop runner and
// prints its scores per task and object over seeds 0..N-1. Usage: sim_scripted_eval [N=20]

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/open_loop_runner.h"
#include "arm_agent/sim/scripted_policy.h"
#include "arm_agent/sim/sim_backend.h"

namespace drc::arm::sim {
namespace {

int Evaluate(int episodes) {
  struct Case {
    Task task;
    std::string object;
  };
  const std::vector<Case> cases = {{Task::kHarvest, "raspberry"},
                                   {Task::kHarvest, "orange_tomato"},
                                   {Task::kHarvest, "green_tomato"},
                                   {Task::kWipe, "stain"}};
  std::printf("%-8s %-14s %5s %5s %5s %5s %9s %10s\n", "task", "object", "n", "1", "0.5", "0",
              "mean", "mean_time");
  for (const Case& c : cases) {
    SimBackendConfig config;
    config.task = c.task;
    SimBackend backend(config);
    if (!backend.Configure().ok() || !backend.Activate().ok()) return 1;
    ScriptedPolicyConfig policy_config;
    policy_config.task = c.task;
    policy_config.mirrors = SimMirrors();
    const ScriptedPolicy policy(policy_config);
    OpenLoopOptions options;
    options.perception.mirrors = SimMirrors();
    int full = 0;
    int half = 0;
    int zero = 0;
    double total_score = 0.0;
    double total_time = 0.0;
    for (int seed = 0; seed < episodes; ++seed) {
      EpisodeSetup setup;
      setup.seed = static_cast<uint64_t>(seed);
      setup.object = c.object;
      absl::StatusOr<OpenLoopResult> result = RunOpenLoopEpisode(backend, policy, setup, options);
      if (!result.ok()) {
        std::fprintf(stderr, "episode failed: %s\n",
                     std::string(result.status().message()).c_str());
        return 1;
      }
      const double score = result->status.score;
      full += score == 1.0;
      half += score == 0.5;
      zero += score == 0.0;
      total_score += score;
      total_time += result->duration_s;
    }
    std::printf("%-8s %-14s %5d %5d %5d %5d %9.3f %9.1fs\n", std::string(TaskName(c.task)).c_str(),
                c.object.c_str(), episodes, full, half, zero, total_score / episodes,
                total_time / episodes);
  }
  return 0;
}

}  // namespace
}  // namespace drc::arm::sim

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 20;
  return drc::arm::sim::Evaluate(episodes > 0 ? episodes : 20);
}
