#include "operator_console/keyboard_input.h"

namespace drc::console {
namespace {

// Which axis (0..5: x y z rx ry rz) and direction a key moves; axis -1 for other keys.
struct AxisKey {
  int axis = -1;
  double sign = 0.0;
};

AxisKey AxisOf(int key) {
  switch (key) {
    case 'w':
      return {0, +1.0};
    case 's':
      return {0, -1.0};
    case 'a':
      return {1, +1.0};
    case 'd':
      return {1, -1.0};
    case 'r':
      return {2, +1.0};
    case 'f':
      return {2, -1.0};
    case 'u':
      return {3, +1.0};
    case 'o':
      return {3, -1.0};
    case 'i':
      return {4, +1.0};
    case 'k':
      return {4, -1.0};
    case 'j':
      return {5, +1.0};
    case 'l':
      return {5, -1.0};
    default:
      return {};
  }
}

}  // namespace

void KeyboardSource::ForceRelease() { state_ = HandleState(); }

bool KeyboardSource::OnKey(int key) {
  if (key == ' ') {
    const bool down = !state_.pedal;
    state_ = HandleState();
    state_.pedal = down;
    return true;
  }
  if (key == 'g' || key == 'h') {
    if (state_.pedal) {
      state_.has_gripper = true;
      state_.gripper_opening = key == 'g' ? 0.0 : 1.0;
    }
    return true;
  }
  const AxisKey axis = AxisOf(key);
  if (axis.axis < 0) return false;
  if (!state_.pedal) return true;
  if (axis.axis < 3) {
    state_.displacement.translation_m[axis.axis] += axis.sign * config_.translation_step_m;
  } else {
    // Compose in the base frame, as the arm applies rotation offsets (core/pose.h).
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step[axis.axis - 3] = axis.sign * config_.rotation_step_rad;
    state_.displacement.rotation_rad =
        core::LogSO3(core::ExpSO3(step) * core::ExpSO3(state_.displacement.rotation_rad));
  }
  return true;
}

std::string KeyboardSource::Describe() const {
  return "keyboard (pedal: SPACE toggles it; a terminal cannot see a key being released)";
}

const char* KeyboardSource::KeyHelp() {
  return "SPACE pedal toggle  w/s x  a/d y  r/f z  u/o roll  i/k pitch  j/l yaw  g/h grip "
         "close/open";
}

}  // namespace drc::console
