#include "arm_agent/sim/open_loop_runner.h"

#include <algorithm>

#include "core/status_macros.h"

namespace drc::arm::sim {

absl::StatusOr<OpenLoopResult> RunOpenLoopEpisode(ArmBackend& backend, const policy::Policy& policy,
                                                  const EpisodeSetup& setup,
                                                  const OpenLoopOptions& options) {
  if (absl::Status status = backend.StartEpisode(setup); !status.ok()) return status;
  std::unique_ptr<policy::PolicyEpisodeState> episode = policy.NewEpisode(setup.seed);
  OpenLoopResult result;
  // Bounded even if the backend never says done: twice the time limit.
  const int max_inferences =
      static_cast<int>(2.0 * setup.time_limit_s / (options.period_s * options.execute_steps)) + 1;
  for (int i = 0; i < max_inferences; ++i) {
    std::optional<TaskStatus> task = backend.Task();
    if (!task) return absl::FailedPreconditionError("backend cannot score episodes");
    if (task->done) {
      result.status = *task;
      return result;
    }
    DRC_ASSIGN_OR_RETURN(BackendState state, backend.Read());
    DRC_ASSIGN_OR_RETURN(CameraImages images, backend.Capture());
    DRC_ASSIGN_OR_RETURN(core::Observation observation,
                         perception::BuildObservation(images, state, options.perception));
    DRC_ASSIGN_OR_RETURN(core::ActionChunk chunk, policy.Infer(observation, *episode));
    ++result.inferences;
    if (options.on_inference) options.on_inference(images, observation, chunk);
    const int steps = std::min(options.execute_steps, chunk.length);
    for (int k = 0; k < steps; ++k) {
      if (absl::Status status = backend.Write(chunk.actions[k], options.period_s); !status.ok()) {
        return status;
      }
      result.duration_s += options.period_s;
    }
  }
  return absl::DeadlineExceededError("backend never finished the episode");
}

}  // namespace drc::arm::sim
