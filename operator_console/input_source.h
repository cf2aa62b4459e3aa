#ifndef DRC_OPERATOR_CONSOLE_INPUT_SOURCE_H_
#define DRC_OPERATOR_CONSOLE_INPUT_SOURCE_H_

// What every operator input source produces, and the interface the operate session polls.
//
// A source reports the master handle as a clutch: the displacement since the pedal went down or
// the indexing button was let go (zero while the pedal is up), before the arm's motion scale, in
// the arm's base frame (x forward, y left, z up; rotation vector in radians), plus the pedal and
// optionally the gripper.

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "core/pose.h"
#include "drc/v1/common.pb.h"

namespace drc::console {

struct HandleState {
  bool pedal = false;
  // Since the pedal went down; zero while it is up.
  core::Offset displacement;
  // Whether the operator commands the gripper (else the policy keeps it).
  bool has_gripper = false;
  double gripper_opening = 1.0;
  // With the pedal: the operator is re-gripping the handle (its indexing button). The arm holds
  // the correction meanwhile, and the displacement restarts at zero when the button is let go.
  bool indexing = false;
  // The method this correction uses; UNSPECIFIED = the session's. The arm takes a new method
  // when the pedal goes down, never in the middle of a press.
  v1::CorrectionMethod method = v1::CORRECTION_METHOD_UNSPECIFIED;
};

// Thread-safety: a source is used by one thread (the operate session's input loop).
class InputSource {
 public:
  virtual ~InputSource() = default;

  // The state at `wall_ns` (system clock), after reading whatever the device has delivered.
  // UNAVAILABLE when the device has gone (the caller releases the pedal and calls Reopen
  // later); OUT_OF_RANGE when a finite stream (replay) has ended.
  virtual absl::StatusOr<HandleState> Poll(int64_t wall_ns) = 0;

  // Tries to get a vanished device back. OK when it is usable again.
  virtual absl::Status Reopen() { return absl::OkStatus(); }

  // The pedal counts as released until the operator presses it again (after a link loss or a
  // change of arm, a pedal that stayed down must not re-engage by itself).
  virtual void ForceRelease() = 0;

  // A key the live view did not use (the keyboard source takes its axis keys here). Returns
  // whether it was used.
  virtual bool OnKey(int /*key*/) { return false; }

  // A file descriptor that becomes readable when the device has events (-1 if none): the
  // session waits on it so a device event goes out at once instead of at the next tick.
  virtual int fd() const { return -1; }

  // The arm the source itself wants to drive (a replay's recorded arm, the expert's choice);
  // empty = the arm the operator selected.
  virtual std::string TargetArm() const { return ""; }

  // For the screen: the device and how its pedal works.
  virtual std::string Describe() const = 0;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_INPUT_SOURCE_H_
