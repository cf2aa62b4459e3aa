#include "core/operator_input.h"

#include <cmath>

namespace drc::core {

InputVerdict OperatorInputFilter::Check(OperatorSample& sample) {
  if (!IsFinite(sample.handle_displacement) || !std::isfinite(sample.gripper_opening) ||
      !std::isfinite(sample.decay_rate) || !std::isfinite(sample.motion_scale)) {
    return InputVerdict::kRejectedNonFinite;
  }
  if (sample.handle_displacement.translation_m.norm() > limits_.max_handle_translation_m ||
      sample.handle_displacement.rotation_rad.norm() > limits_.max_handle_rotation_rad) {
    return InputVerdict::kRejectedOversized;
  }
  if (has_last_seq_ && sample.input_seq <= last_seq_) return InputVerdict::kRejectedOutOfOrder;
  last_seq_ = sample.input_seq;
  has_last_seq_ = true;

  bool clamped = false;
  auto clamp = [&clamped](double& v, double lo, double hi) {
    if (v < lo || v > hi) {
      v = v < lo ? lo : hi;
      clamped = true;
    }
  };
  clamp(sample.gripper_opening, 0.0, 1.0);
  // 0 means "keep the current value" and passes untouched.
  if (sample.decay_rate != 0.0) clamp(sample.decay_rate, 0.0, limits_.max_decay_rate);
  if (sample.motion_scale != 0.0) {
    clamp(sample.motion_scale, limits_.min_motion_scale, limits_.max_motion_scale);
  }
  return clamped ? InputVerdict::kClamped : InputVerdict::kAccepted;
}

}  // namespace drc::core
