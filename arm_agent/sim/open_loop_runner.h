#ifndef DRC_ARM_AGENT_SIM_OPEN_LOOP_RUNNER_H_
#define DRC_ARM_AGENT_SIM_OPEN_LOOP_RUNNER_H_

// A bare episode loop for tests, benchmarks and offline evaluation of a policy on the sim: every
// `execute_steps` control periods it captures both cameras, builds the observation and infers a
// chunk, then writes the chunk's first `execute_steps` actions. No operator, no correction, no
// safety limiter: this is NOT the arm agent's control loop (arm_agent/ owns that) and must not
// drive a real arm.

#include <functional>

#include "absl/status/statusor.h"
#include "arm_agent/backend.h"
#include "arm_agent/perception/features.h"
#include "policy_service/policy.h"

namespace drc::arm::sim {

struct OpenLoopOptions {
  double period_s = 0.1;
  int execute_steps = 8;
  perception::PerceptionConfig perception;
  // Called after each inference with the images, observation and chunk (e.g. to record video).
  std::function<void(const CameraImages&, const core::Observation&, const core::ActionChunk&)>
      on_inference;
};

struct OpenLoopResult {
  TaskStatus status;
  double duration_s = 0.0;
  int inferences = 0;
};

// Runs one episode on an active backend that can score it (Task() != nullopt) until it is done.
// Errors: whatever the backend, perception or policy return; FAILED_PRECONDITION when the
// backend cannot score episodes.
absl::StatusOr<OpenLoopResult> RunOpenLoopEpisode(
    ArmBackend& backend, const policy::Policy& policy, const EpisodeSetup& setup,
    const OpenLoopOptions& options = OpenLoopOptions{});

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_OPEN_LOOP_RUNNER_H_
