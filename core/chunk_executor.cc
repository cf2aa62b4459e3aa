#include "core/chunk_executor.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace drc::core {

absl::Status ChunkConfig::Validate() const {
  if (action_horizon < 1 || action_horizon > prediction_horizon ||
      prediction_horizon > kMaxPredictionHorizon) {
    return absl::InvalidArgumentError(
        "chunk config needs 1 <= action_horizon <= prediction_horizon <= " +
        std::to_string(kMaxPredictionHorizon));
  }
  if (request_lead_steps < 0 || request_lead_steps >= action_horizon) {
    return absl::InvalidArgumentError(
        "chunk config needs 0 <= request_lead_steps < action_horizon");
  }
  if (blend_steps < 0 || blend_steps > prediction_horizon) {
    return absl::InvalidArgumentError("chunk config needs 0 <= blend_steps <= prediction_horizon");
  }
  return absl::OkStatus();
}

ChunkExecutor::ChunkExecutor(const ChunkConfig& config) : config_(config) {
  if (const absl::Status status = config_.Validate(); !status.ok()) {
    std::fprintf(stderr, "drc::core::ChunkExecutor: %s\n", std::string(status.message()).c_str());
    std::abort();
  }
}

void ChunkExecutor::Reset() {
  has_current_ = false;
  has_pending_ = false;
  has_replaced_ = false;
  request_outstanding_ = false;
  index_ = 0;
  executed_ = 0;
}

bool ChunkExecutor::WantsRequest() const {
  if (request_outstanding_ || has_pending_) return false;
  if (!has_current_) return true;
  return executed_ >= config_.action_horizon - config_.request_lead_steps;
}

absl::Status ChunkExecutor::Offer(const ActionChunk& chunk) {
  request_outstanding_ = false;
  if (chunk.length < 1 || chunk.length > kMaxPredictionHorizon) {
    return absl::InvalidArgumentError("action chunk must hold 1.." +
                                      std::to_string(kMaxPredictionHorizon) + " actions, got " +
                                      std::to_string(chunk.length));
  }
  pending_ = chunk;
  has_pending_ = true;
  return absl::OkStatus();
}

void ChunkExecutor::TakePending(int64_t step) {
  has_replaced_ = has_current_;
  if (has_replaced_) replaced_ = current_;
  current_ = pending_;
  has_current_ = true;
  has_pending_ = false;
  // Skip the actions meant for steps that passed while the chunk was being inferred.
  const int64_t late = step - current_.first_step;
  index_ = static_cast<int>(std::clamp<int64_t>(late, 0, current_.length - 1));
  executed_ = 0;
}

ChunkStep ChunkExecutor::Next(int64_t step) {
  ChunkStep out;
  if (has_pending_ && (!has_current_ || executed_ >= config_.action_horizon)) {
    TakePending(step);
    out.boundary = true;
  }
  if (!has_current_) return out;
  out.valid = true;
  if (index_ < current_.length) {
    out.action = current_.actions[index_];
    ++index_;
  } else {
    out.action = current_.actions[current_.length - 1];
    out.starved = true;
  }
  GripperAction replaced;
  if (executed_ < config_.blend_steps && !out.starved && ReplacedPrediction(step, &replaced)) {
    const double w = static_cast<double>(executed_ + 1) / (config_.blend_steps + 1);
    out.action.pose.translation_m =
        (1.0 - w) * replaced.pose.translation_m + w * out.action.pose.translation_m;
    out.action.pose.rotation = replaced.pose.rotation.slerp(w, out.action.pose.rotation);
    out.action.gripper_opening =
        (1.0 - w) * replaced.gripper_opening + w * out.action.gripper_opening;
  }
  ++executed_;
  return out;
}

bool ChunkExecutor::ReplacedPrediction(int64_t step, GripperAction* action) const {
  if (!has_replaced_) return false;
  const int64_t index = step - replaced_.first_step;
  if (index < 0 || index >= replaced_.length) return false;
  *action = replaced_.actions[index];
  return true;
}

}  // namespace drc::core
