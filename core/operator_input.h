#ifndef DRC_CORE_OPERATOR_INPUT_H_
#define DRC_CORE_OPERATOR_INPUT_H_

// Operator samples as the arm receives them, and the filter that decides which ones it uses.
// Non-finite and oversized samples and samples older than the last one used are rejected;
// parameters out of range are clamped. A rejected sample changes nothing.

#include <cstdint>
#include <optional>

#include "core/correction.h"
#include "core/pose.h"

namespace drc::core {

struct OperatorSample {
  // Strictly increasing on one arm link (the server numbers what it forwards).
  uint64_t input_seq = 0;
  bool pedal = false;
  Offset handle_displacement;
  bool has_gripper = false;
  double gripper_opening = 1.0;
  // With the pedal: the operator is re-gripping the handle (HandleSample::indexing).
  bool indexing = false;
  // Parameters to switch to; nullopt / 0 keep the current ones.
  std::optional<CorrectionMethod> method;
  double decay_rate = 0.0;
  double motion_scale = 0.0;
};

enum class InputVerdict {
  kAccepted,
  // Accepted with a parameter brought into range.
  kClamped,
  kRejectedNonFinite,
  kRejectedOutOfOrder,
  kRejectedOversized,
};

inline bool IsRejected(InputVerdict verdict) {
  return verdict != InputVerdict::kAccepted && verdict != InputVerdict::kClamped;
}

struct InputLimits {
  // A handle displacement beyond these is not a hand movement but a broken message.
  double max_handle_translation_m = 1.0;
  double max_handle_rotation_rad = 3.14159;
  double max_decay_rate = 0.99;
  double min_motion_scale = 0.01;
  double max_motion_scale = 10.0;
};

// Not thread-safe: owned by the control loop.
class OperatorInputFilter {
 public:
  explicit OperatorInputFilter(const InputLimits& limits = {}) : limits_(limits) {}

  // Checks `sample`, clamping its parameters in place; the caller uses it unless rejected.
  InputVerdict Check(OperatorSample& sample);

  // Accept any sequence number next (a new link to the server).
  void ResetSequence() { has_last_seq_ = false; }

 private:
  InputLimits limits_;
  uint64_t last_seq_ = 0;
  bool has_last_seq_ = false;
};

}  // namespace drc::core

#endif  // DRC_CORE_OPERATOR_INPUT_H_
