#ifndef DRC_OPERATOR_CONSOLE_KEYBOARD_INPUT_H_
#define DRC_OPERATOR_CONSOLE_KEYBOARD_INPUT_H_

// `--input keyboard`: the six handle axes and the gripper on keys, for trying the console out.
//
// A terminal reports key presses, never releases, so the pedal cannot be hold-to-correct here:
// SPACE toggles it (the live view says so). Each axis key press moves the handle one step while
// the pedal is down; presses while it is up move nothing (the handle is a clutch).
//
//   w / s   +x / -x  (forward / back)        u / o   +rx / -rx (roll)
//   a / d   +y / -y  (left / right)          i / k   +ry / -ry (pitch)
//   r / f   +z / -z  (up / down)             j / l   +rz / -rz (yaw)
//   g / h   gripper close / open             SPACE   pedal down / up

#include <string>

#include "operator_console/input_source.h"

namespace drc::console {

struct KeyboardConfig {
  double translation_step_m = 0.005;
  double rotation_step_rad = 0.05;
};

// The key table above as a pure state machine. Thread-safety: none (one thread).
class KeyboardSource final : public InputSource {
 public:
  explicit KeyboardSource(KeyboardConfig config = {}) : config_(config) {}

  absl::StatusOr<HandleState> Poll(int64_t /*wall_ns*/) override { return state_; }
  void ForceRelease() override;
  bool OnKey(int key) override;
  std::string Describe() const override;

  // The help line the live view shows for this source.
  static const char* KeyHelp();

 private:
  KeyboardConfig config_;
  HandleState state_;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_KEYBOARD_INPUT_H_
