#ifndef DRC_CORE_CORRECTION_H_
#define DRC_CORE_CORRECTION_H_

// The correction laws of DESIGN.md: how the operator's handle changes the target the policy asks
// for, one control step at a time.
//
// - DRC: while the pedal is held the offset v follows the handle and a'_t = v ∘ a_t. From the
//   last held step t_DRC on, a'_t = v^s ∘ a_t with s = (1 - r)^(t - t_DRC); rotation decays along
//   the geodesic. A new press starts from the decayed offset, so the target never jumps. With
//   adaptive_decay the rate r is AdaptiveDecay's, changed only when a press ends.
// - Absolute: while held, the handle drives the arm from where it was at the press and the
//   policy is ignored; on release the policy's target applies again at once.
// - Teleop: no policy; the handle drives the arm while held and the arm holds when released.
//
// In every method the handle displacement is the one since the pedal went down (a clutch), or
// since the operator last let go of the handle's indexing button with the pedal held (a re-grip
// that keeps the correction, HandleSample::indexing), multiplied by the motion scale. Each such
// clutch is capped as a press is.
//
// Gripper latch (DRC and absolute): a gripper command the operator gave while holding the pedal
// stays in force after the release until the policy's own command agrees with it (both on the
// same side of half open) or the episode ends; a later press with a gripper command replaces
// it. A person who closes the jaws on a fruit can let go of the pedal without the policy
// reopening them, and the policy gets the gripper back as soon as it asks for the same.

#include <cstdint>
#include <optional>

#include "core/adaptive_decay.h"
#include "core/pose.h"
#include "core/safety_limiter.h"

namespace drc::core {

enum class CorrectionMethod { kDrc, kAbsolute, kTeleop };

const char* CorrectionMethodName(CorrectionMethod method);

// The decay as a half-life in seconds and as the rate r per control step of period_s:
// (1 - r)^(half_life / period) = 1/2. Both need positive arguments; a rate of 0 (no decay) has
// an infinite half-life.
double DecayRateForHalfLife(double half_life_s, double period_s);
double DecayHalfLife(double decay_rate, double period_s);

struct CorrectionParams {
  CorrectionMethod method = CorrectionMethod::kDrc;
  // DRC decay rate r per control step, in [0, 1).
  double decay_rate = 0.05;
  // Arm displacement per unit of handle displacement, in (0, 10].
  double motion_scale = 1.0;
  // DRC: adapt the rate from decay_rate by the operator's next press (core/adaptive_decay.h).
  bool adaptive_decay = false;
};

// One operator sample after the stale-input watchdog: `pedal` is false when input went stale.
struct HandleSample {
  bool pedal = false;
  // Handle displacement since the pedal went down, before the motion scale.
  Offset handle_displacement;
  // When set, the operator commands the gripper while the pedal is held.
  bool has_gripper = false;
  double gripper_opening = 1.0;
  // The pedal went up and down again since the previous step (a re-grip quicker than a control
  // period, or samples bunched by the network): this step ends the last press and starts a new
  // one, as a release and a press seen a step apart would. Without it the displacement, which
  // restarts at the new press, would be read as the old press's and undo its correction.
  bool new_press = false;
  // With the pedal: the operator is re-gripping the handle (its indexing button). The correction
  // stands where it is (DRC: the offset, held without decay; absolute and teleop: the target
  // executed last) and the displacement of the next sample without it counts from there: an
  // indexing clutch, for a handle whose range is smaller than the correction. The press goes on
  // (its method and parameters stay latched, and the steps count as intervention steps).
  bool indexing = false;
};

struct CorrectionOutput {
  // The target before the per-step limiter (the offset inside it is already capped).
  GripperAction target;
  // The DRC offset applied this step (zero outside DRC) and its decay factor s (1 while held).
  Offset offset;
  double decay_factor = 0.0;
  // Whether this step is an intervention step (pedal held).
  bool pedal_held = false;
  SafetyReport report;
};

// Per-arm correction state. Not thread-safe: owned by the control loop.
class CorrectionLaw {
 public:
  // `limiter` is borrowed and must outlive this object; offsets are capped through it.
  explicit CorrectionLaw(const SafetyLimiter& limiter);

  // Forgets every offset and press (start of an episode).
  void Reset();

  // Step t of the episode. `policy_action` is the policy's target a_t (ignored by absolute while
  // held and by teleop); `last_executed` is the target executed at t - 1 (the clutch origin and
  // the hold target). `params` are latched at each press and held until release.
  CorrectionOutput Step(int64_t step, const GripperAction& policy_action,
                        const HandleSample& handle, const GripperAction& last_executed,
                        const CorrectionParams& params);

  // The DRC offset and decay factor the law would apply at `step` with the pedal up.
  Offset DecayedOffset(int64_t step, double* decay_factor) const;

  bool pressed() const { return pressed_; }
  // The operator's gripper command still in force (see the latch above), if any.
  std::optional<double> gripper_latch() const { return gripper_latch_; }
  // The adaptive rate's state (meaningful with CorrectionParams::adaptive_decay).
  const AdaptiveDecay& adaptive_decay() const { return adaptive_; }

 private:
  const SafetyLimiter& limiter_;
  CorrectionParams latched_;
  bool pressed_ = false;
  // DRC: the offset at the start of the current press, the full offset v, and t_DRC.
  Offset press_base_;
  Offset drc_offset_;
  int64_t last_input_step_ = 0;
  double drc_decay_rate_ = 0.0;
  // Absolute and teleop: the executed target when the pedal went down.
  GripperAction clutch_origin_;
  std::optional<double> gripper_latch_;
  AdaptiveDecay adaptive_;
};

}  // namespace drc::core

#endif  // DRC_CORE_CORRECTION_H_
