#include "arm_agent/sim/sim_backend.h"

#include <cmath>

namespace drc::arm::sim {

SimBackend::SimBackend(const SimBackendConfig& config)
    : config_(config), world_(config.task, config.params) {}

std::vector<std::string> SimBackend::capabilities() const {
  return {"ground_truth", "camera_top", "camera_wrist", "task_score",
          std::string("task_") + std::string(TaskName(config_.task))};
}

absl::Status SimBackend::Require(State state, const char* call) const {
  if (state_ == state) return absl::OkStatus();
  return absl::FailedPreconditionError(std::string(call) + " called in the wrong lifecycle state");
}

absl::Status SimBackend::Configure() {
  if (absl::Status status = Require(State::kUnconfigured, "Configure"); !status.ok()) return status;
  state_ = State::kInactive;
  return absl::OkStatus();
}

absl::Status SimBackend::Activate() {
  if (absl::Status status = Require(State::kInactive, "Activate"); !status.ok()) return status;
  state_ = State::kActive;
  return absl::OkStatus();
}

absl::Status SimBackend::Deactivate() {
  if (absl::Status status = Require(State::kActive, "Deactivate"); !status.ok()) return status;
  state_ = State::kInactive;
  return absl::OkStatus();
}

absl::Status SimBackend::Shutdown() {
  if (state_ == State::kFinalized) {
    return absl::FailedPreconditionError("Shutdown called twice");
  }
  state_ = State::kFinalized;
  return absl::OkStatus();
}

absl::Status SimBackend::StartEpisode(const EpisodeSetup& setup) {
  if (absl::Status status = Require(State::kActive, "StartEpisode"); !status.ok()) return status;
  if (absl::Status status = world_.Reset(setup); !status.ok()) return status;
  episode_started_ = true;
  frame_index_ = 0;
  return absl::OkStatus();
}

absl::StatusOr<BackendState> SimBackend::Read() {
  if (absl::Status status = Require(State::kActive, "Read"); !status.ok()) return status;
  if (!episode_started_) return absl::FailedPreconditionError("Read before StartEpisode");
  BackendState state;
  state.stamp_ns = world_.stamp_ns();
  state.measured_pose = world_.measured_pose();
  state.gripper_opening = world_.measured_opening();
  return state;
}

absl::Status SimBackend::Write(const core::GripperAction& target, double period_s) {
  if (absl::Status status = Require(State::kActive, "Write"); !status.ok()) return status;
  if (!episode_started_) return absl::FailedPreconditionError("Write before StartEpisode");
  if (!core::IsFinite(target.pose) || !std::isfinite(target.gripper_opening)) {
    return absl::InvalidArgumentError("non-finite target");
  }
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    return absl::InvalidArgumentError("period_s must be positive and finite");
  }
  world_.Step(target, period_s);
  return absl::OkStatus();
}

absl::StatusOr<CameraImages> SimBackend::Capture() {
  if (state_ != State::kInactive && state_ != State::kActive) {
    return absl::FailedPreconditionError("Capture called in the wrong lifecycle state");
  }
  if (!episode_started_) return absl::FailedPreconditionError("Capture before StartEpisode");
  return RenderCameras(world_, frame_index_++, config_.render);
}

std::optional<TaskStatus> SimBackend::Task() const {
  if (!episode_started_) return std::nullopt;
  return world_.Status();
}

std::optional<SimGroundTruth> SimBackend::GroundTruth() const {
  if (!episode_started_) return std::nullopt;
  return world_.GroundTruth();
}

}  // namespace drc::arm::sim
