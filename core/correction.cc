#include "core/correction.h"

#include <cmath>

namespace drc::core {

const char* CorrectionMethodName(CorrectionMethod method) {
  switch (method) {
    case CorrectionMethod::kDrc:
      return "drc";
    case CorrectionMethod::kAbsolute:
      return "absolute";
    case CorrectionMethod::kTeleop:
      return "teleop";
  }
  return "unknown";
}

double DecayRateForHalfLife(double half_life_s, double period_s) {
  return 1.0 - std::pow(0.5, period_s / half_life_s);
}

double DecayHalfLife(double decay_rate, double period_s) {
  return period_s * std::log(0.5) / std::log1p(-decay_rate);
}

CorrectionLaw::CorrectionLaw(const SafetyLimiter& limiter) : limiter_(limiter) {}

void CorrectionLaw::Reset() {
  pressed_ = false;
  press_base_ = Offset::Zero();
  drc_offset_ = Offset::Zero();
  last_input_step_ = 0;
  drc_decay_rate_ = 0.0;
  gripper_latch_.reset();
  adaptive_.Reset(adaptive_.base_rate());
}

namespace {
// Open and closed are the two sides of half open; a learned policy's opening is continuous.
bool SameGripperSide(double a, double b) { return (a < 0.5) == (b < 0.5); }
}  // namespace

Offset CorrectionLaw::DecayedOffset(int64_t step, double* decay_factor) const {
  if (drc_offset_.IsZero()) {
    if (decay_factor != nullptr) *decay_factor = 0.0;
    return Offset::Zero();
  }
  const int64_t elapsed = step > last_input_step_ ? step - last_input_step_ : 0;
  const double s = std::pow(1.0 - drc_decay_rate_, static_cast<double>(elapsed));
  if (decay_factor != nullptr) *decay_factor = s;
  return ScaleOffset(drc_offset_, s);
}

CorrectionOutput CorrectionLaw::Step(int64_t step, const GripperAction& policy_action,
                                     const HandleSample& handle, const GripperAction& last_executed,
                                     const CorrectionParams& params) {
  CorrectionOutput out;
  const bool repress = handle.pedal && handle.new_press && pressed_;
  const bool press_edge = handle.pedal && (!pressed_ || repress);
  const bool release_edge = pressed_ && (!handle.pedal || repress);
  if (release_edge && latched_.method == CorrectionMethod::kDrc && latched_.adaptive_decay) {
    adaptive_.OnPressEnded(press_base_, drc_offset_);
    drc_decay_rate_ = adaptive_.rate();
  }
  if (press_edge) {
    latched_ = params;
    if (latched_.adaptive_decay && latched_.decay_rate != adaptive_.base_rate()) {
      adaptive_.Reset(latched_.decay_rate);
    }
    clutch_origin_ = last_executed;
    // A new DRC press starts from the offset as it has decayed by now: no jump.
    press_base_ = DecayedOffset(step, nullptr);
  }
  pressed_ = handle.pedal;
  out.pedal_held = handle.pedal;
  // Re-gripping: the next clutch starts from the correction as it stands, and the handle's
  // displacement (of the clutch that ended) moves nothing meanwhile.
  const bool indexing = handle.pedal && handle.indexing;
  if (indexing) {
    if (!press_edge) press_base_ = drc_offset_;
    clutch_origin_ = last_executed;
  }

  if (handle.pedal && handle.has_gripper && latched_.method != CorrectionMethod::kTeleop) {
    gripper_latch_ = handle.gripper_opening;
  }

  const Offset scaled_handle = ScaleOffset(handle.handle_displacement,
                                           handle.pedal && !indexing ? latched_.motion_scale : 0.0);

  if (handle.pedal && latched_.method == CorrectionMethod::kDrc) {
    const Limited<Offset> capped = limiter_.LimitOffset(ComposeOffsets(press_base_, scaled_handle));
    drc_offset_ = capped.value;
    drc_decay_rate_ = latched_.adaptive_decay ? adaptive_.rate() : latched_.decay_rate;
    last_input_step_ = step;
    out.report = capped.report;
  }

  // Absolute and teleop while held: drive from the clutch origin, the policy is ignored.
  if (handle.pedal && latched_.method != CorrectionMethod::kDrc) {
    const Limited<Offset> capped = limiter_.LimitOffset(scaled_handle);
    out.report = capped.report;
    out.target.pose = ApplyOffset(capped.value, clutch_origin_.pose);
    out.target.gripper_opening =
        handle.has_gripper ? handle.gripper_opening : clutch_origin_.gripper_opening;
    out.offset = Offset::Zero();
    out.decay_factor = 0.0;
    return out;
  }

  // Teleop released: hold where the operator left the arm (no policy in teleop).
  if (params.method == CorrectionMethod::kTeleop) {
    out.target = last_executed;
    return out;
  }

  // The policy drives, with the DRC offset (held or decaying) applied on top.
  out.offset = DecayedOffset(step, &out.decay_factor);
  out.target.pose = ApplyOffset(out.offset, policy_action.pose);
  if (gripper_latch_.has_value() && !handle.pedal &&
      SameGripperSide(*gripper_latch_, policy_action.gripper_opening)) {
    gripper_latch_.reset();
  }
  out.target.gripper_opening =
      gripper_latch_.has_value() ? *gripper_latch_ : policy_action.gripper_opening;
  return out;
}

}  // namespace drc::core
