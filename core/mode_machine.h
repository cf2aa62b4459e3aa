#ifndef DRC_CORE_MODE_MACHINE_H_
#define DRC_CORE_MODE_MACHINE_H_

// The arm's control mode and its legal transitions.
//
//   AUTONOMOUS --pedal down--> CORRECTING --pedal up--> AUTONOMOUS
//   AUTONOMOUS | CORRECTING | HOLD --enter teleop--> TELEOP --leave teleop | resume--> AUTONOMOUS
//   any but ESTOP --hold--> HOLD --resume--> AUTONOMOUS
//   any --estop--> ESTOP --reset estop--> HOLD
//
// Pedal events outside AUTONOMOUS/CORRECTING change nothing (the pedal is not a mode command
// there) and are accepted; every other event that the diagram does not show is refused.

#include "absl/status/status.h"

namespace drc::core {

enum class ArmMode { kAutonomous, kCorrecting, kTeleop, kHold, kEStop };

enum class ModeEvent {
  kPedalDown,
  kPedalUp,
  kEnterTeleop,
  kLeaveTeleop,
  kHold,
  kResume,
  kEStop,
  kResetEStop,
};

const char* ArmModeName(ArmMode mode);
const char* ModeEventName(ModeEvent event);

// Not thread-safe: owned by the control loop.
class ModeMachine {
 public:
  explicit ModeMachine(ArmMode initial = ArmMode::kHold) : mode_(initial) {}

  ArmMode mode() const { return mode_; }

  // Applies the event. FAILED_PRECONDITION (mode unchanged) when it is not legal in this mode.
  absl::Status Apply(ModeEvent event);

  // The mode `event` leads to from `from`, or an error when it is not legal.
  static absl::Status Next(ArmMode from, ModeEvent event, ArmMode* to);

  // Whether the policy's targets drive the arm in this mode.
  static bool PolicyDrives(ArmMode mode) {
    return mode == ArmMode::kAutonomous || mode == ArmMode::kCorrecting;
  }

 private:
  ArmMode mode_;
};

}  // namespace drc::core

#endif  // DRC_CORE_MODE_MACHINE_H_
