#include "operator_console/input_encoder.h"

#include "proto/convert.h"

namespace drc::console {

v1::OperatorInput InputEncoder::Make(const std::string& arm_id, const HandleState& handle,
                                     const SendParams& params, int64_t wall_ns) {
  v1::OperatorInput input;
  input.set_arm_id(arm_id);
  input.set_input_seq(++seq_);
  input.set_stamp_ns(wall_ns);
  input.set_pedal(handle.pedal);
  if (handle.pedal) {
    convert::ToProto(handle.displacement, input.mutable_handle_displacement());
    input.set_has_gripper(handle.has_gripper);
    input.set_indexing(handle.indexing);
    if (handle.has_gripper) input.set_gripper_opening(handle.gripper_opening);
  } else {
    input.mutable_handle_displacement();
  }
  // The handle's own method (one correction switched by the operator) wins over the session's.
  input.set_method(handle.method != v1::CORRECTION_METHOD_UNSPECIFIED ? handle.method
                                                                      : params.method);
  input.set_decay_rate(params.decay_rate);
  input.set_motion_scale(params.motion_scale);
  last_sent_ns_ = wall_ns;
  return input;
}

std::vector<v1::OperatorInput> InputEncoder::Encode(const std::string& arm_id,
                                                    const HandleState& handle,
                                                    const SendParams& params, int64_t wall_ns,
                                                    bool tick) {
  std::vector<v1::OperatorInput> out;
  const bool pedal = handle.pedal && !arm_id.empty();
  if (held_ && (!pedal || arm_id != held_arm_)) {
    // The pedal came up (or moved to another arm): release where it was held.
    releases_left_ = config_.release_repeats;
    release_arm_ = held_arm_;
    held_ = false;
  }
  if (releases_left_ > 0 && !release_arm_.empty()) {
    --releases_left_;
    out.push_back(Make(release_arm_, HandleState(), params, wall_ns));
  }
  if (pedal) {
    const bool due = tick || !held_ || wall_ns - last_sent_ns_ >= config_.min_interval_ns;
    if (due || !out.empty()) out.push_back(Make(arm_id, handle, params, wall_ns));
    held_ = true;
    held_arm_ = arm_id;
    if (release_arm_ == arm_id) releases_left_ = 0;
  }
  return out;
}

v1::OperatorInput InputEncoder::Answer(const std::string& arm_id, const HandleState& handle,
                                       const SendParams& params, uint64_t clock_step,
                                       int64_t wall_ns) {
  v1::OperatorInput input = Make(arm_id, handle, params, wall_ns);
  input.set_answers_step(clock_step);
  return input;
}

v1::OperatorInput InputEncoder::Resend(const v1::OperatorInput& answer, int64_t wall_ns) {
  v1::OperatorInput again = answer;
  again.set_input_seq(++seq_);
  again.set_stamp_ns(wall_ns);
  return again;
}

void InputEncoder::Reset() {
  held_ = false;
  held_arm_.clear();
  releases_left_ = 0;
  release_arm_.clear();
}

}  // namespace drc::console
