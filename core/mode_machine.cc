#include "core/mode_machine.h"

#include <string>

#include "core/status_macros.h"

namespace drc::core {

const char* ArmModeName(ArmMode mode) {
  switch (mode) {
    case ArmMode::kAutonomous:
      return "autonomous";
    case ArmMode::kCorrecting:
      return "correcting";
    case ArmMode::kTeleop:
      return "teleop";
    case ArmMode::kHold:
      return "hold";
    case ArmMode::kEStop:
      return "estop";
  }
  return "unknown";
}

const char* ModeEventName(ModeEvent event) {
  switch (event) {
    case ModeEvent::kPedalDown:
      return "pedal down";
    case ModeEvent::kPedalUp:
      return "pedal up";
    case ModeEvent::kEnterTeleop:
      return "enter teleop";
    case ModeEvent::kLeaveTeleop:
      return "leave teleop";
    case ModeEvent::kHold:
      return "hold";
    case ModeEvent::kResume:
      return "resume";
    case ModeEvent::kEStop:
      return "estop";
    case ModeEvent::kResetEStop:
      return "reset estop";
  }
  return "unknown";
}

absl::Status ModeMachine::Next(ArmMode from, ModeEvent event, ArmMode* to) {
  *to = from;
  auto illegal = [&] {
    return absl::FailedPreconditionError(std::string("'") + ModeEventName(event) +
                                         "' is not allowed in mode " + ArmModeName(from));
  };
  if (event == ModeEvent::kEStop) {
    *to = ArmMode::kEStop;
    return absl::OkStatus();
  }
  if (from == ArmMode::kEStop) {
    if (event == ModeEvent::kResetEStop) {
      *to = ArmMode::kHold;
      return absl::OkStatus();
    }
    // The pedal is ignored while stopped; anything else must wait for the reset.
    if (event == ModeEvent::kPedalDown || event == ModeEvent::kPedalUp) return absl::OkStatus();
    return illegal();
  }
  switch (event) {
    case ModeEvent::kPedalDown:
      if (from == ArmMode::kAutonomous) *to = ArmMode::kCorrecting;
      return absl::OkStatus();
    case ModeEvent::kPedalUp:
      if (from == ArmMode::kCorrecting) *to = ArmMode::kAutonomous;
      return absl::OkStatus();
    case ModeEvent::kEnterTeleop:
      if (from == ArmMode::kTeleop) return absl::OkStatus();
      *to = ArmMode::kTeleop;
      return absl::OkStatus();
    case ModeEvent::kLeaveTeleop:
      if (from != ArmMode::kTeleop) return illegal();
      *to = ArmMode::kAutonomous;
      return absl::OkStatus();
    case ModeEvent::kHold:
      *to = ArmMode::kHold;
      return absl::OkStatus();
    case ModeEvent::kResume:
      if (from == ArmMode::kHold || from == ArmMode::kTeleop) {
        *to = ArmMode::kAutonomous;
        return absl::OkStatus();
      }
      if (from == ArmMode::kAutonomous) return absl::OkStatus();
      return illegal();
    case ModeEvent::kResetEStop:
      return illegal();
    case ModeEvent::kEStop:
      break;
  }
  return illegal();
}

absl::Status ModeMachine::Apply(ModeEvent event) {
  ArmMode next = mode_;
  DRC_RETURN_IF_ERROR(Next(mode_, event, &next));
  mode_ = next;
  return absl::OkStatus();
}

}  // namespace drc::core
