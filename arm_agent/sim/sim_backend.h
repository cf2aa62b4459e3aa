#ifndef DRC_ARM_AGENT_SIM_SIM_BACKEND_H_
#define DRC_ARM_AGENT_SIM_SIM_BACKEND_H_

// The simulated arm as an ArmBackend (backend.h): a SimWorld driven through the ros2_control
// lifecycle, with rendered cameras, the sim's own scoring and ground truth.
//
// Lifecycle: unconfigured -Configure-> inactive -Activate-> active -Deactivate-> inactive;
// Shutdown from any state but finalized -> finalized. StartEpisode, Read and Write need
// active; Capture needs configured (inactive or active). Anything out of order returns
// FAILED_PRECONDITION; Read/Write/Capture before the first StartEpisode too.
//
// Thread-safety: one thread at a time (the ArmBackend contract).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm_agent/backend.h"
#include "arm_agent/sim/renderer.h"
#include "arm_agent/sim/sim_params.h"
#include "arm_agent/sim/sim_world.h"

namespace drc::arm::sim {

struct SimBackendConfig {
  Task task = Task::kHarvest;
  SimParams params;
  RenderOptions render;
};

class SimBackend : public ArmBackend {
 public:
  explicit SimBackend(const SimBackendConfig& config);

  std::string name() const override { return "sim"; }
  std::vector<std::string> capabilities() const override;

  absl::Status Configure() override;
  absl::Status Activate() override;
  absl::Status Deactivate() override;
  absl::Status Shutdown() override;

  absl::Status StartEpisode(const EpisodeSetup& setup) override;
  absl::StatusOr<BackendState> Read() override;
  // INVALID_ARGUMENT for a non-finite target or a period that is not positive and finite.
  absl::Status Write(const core::GripperAction& target, double period_s) override;
  absl::StatusOr<CameraImages> Capture() override;

  std::optional<TaskStatus> Task() const override;
  std::optional<SimGroundTruth> GroundTruth() const override;

  // The world itself, for tests and the video overlay (nullptr before the first episode).
  const SimWorld* world() const { return episode_started_ ? &world_ : nullptr; }

 private:
  enum class State { kUnconfigured, kInactive, kActive, kFinalized };

  absl::Status Require(State state, const char* call) const;

  SimBackendConfig config_;
  SimWorld world_;
  State state_ = State::kUnconfigured;
  bool episode_started_ = false;
  uint64_t frame_index_ = 0;
};

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_SIM_BACKEND_H_
