#ifndef DRC_CORE_SAFETY_LIMITER_H_
#define DRC_CORE_SAFETY_LIMITER_H_

// The arm-side safety limits of DESIGN.md: finite inputs only, a capped correction offset, a
// capped per-step target change (the reduced speed of collaborative teaching) and a workspace box.
// Every target the arm executes passes through LimitTarget; every correction offset through
// LimitOffset. Nothing an operator, the network or a policy sends can bypass them.

#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "core/pose.h"

namespace drc::core {

struct SafetyLimits {
  // Largest correction offset the operator may apply.
  double max_offset_translation_m = 0.05;
  double max_offset_rotation_rad = 0.4;
  // Largest target change per second; per step this is the value times the control period.
  double max_speed_mps = 0.25;
  double max_angular_speed_radps = 1.0;
  // Box the gripper target must stay in, in the base frame.
  Eigen::Vector3d workspace_min_m{-0.30, -0.30, 0.00};
  Eigen::Vector3d workspace_max_m{0.30, 0.30, 0.50};

  // OK when every limit is finite and positive and the box is non-empty; INVALID_ARGUMENT with
  // the offending field named otherwise.
  absl::Status Validate() const;
};

// What the limiter changed in one step; all false when the input passed untouched.
struct SafetyReport {
  bool rejected_non_finite = false;
  bool offset_translation_clamped = false;
  bool offset_rotation_clamped = false;
  bool speed_clamped = false;
  bool workspace_clamped = false;

  bool any() const {
    return rejected_non_finite || offset_translation_clamped || offset_rotation_clamped ||
           speed_clamped || workspace_clamped;
  }
  // Accumulates another report into this one.
  void Merge(const SafetyReport& other);
};

template <typename T>
struct Limited {
  T value;
  SafetyReport report;
};

// Thread-safety: immutable after construction; safe to share between threads.
class SafetyLimiter {
 public:
  // `limits` must pass Validate() (checked with an abort: a limiter with bad limits is a bug).
  explicit SafetyLimiter(const SafetyLimits& limits);

  const SafetyLimits& limits() const { return limits_; }

  // The offset with its translation and rotation norms capped (directions kept). A non-finite
  // offset becomes zero and is reported as rejected.
  Limited<Offset> LimitOffset(const Offset& offset) const;

  // The target the arm may execute this step, coming from `previous` (the last executed target,
  // which is always finite and inside the box): non-finite desired values keep the previous
  // target; the change is capped to max speed × period_s (translation and rotation separately);
  // the position is clamped into the workspace box; the gripper opening into [0, 1].
  // The output is always finite and inside the box.
  Limited<GripperAction> LimitTarget(const GripperAction& previous, const GripperAction& desired,
                                     double period_s) const;

  // Clamps a pose into the workspace box (used for start poses that come from outside).
  Pose ClampToWorkspace(const Pose& pose, bool* clamped) const;

 private:
  SafetyLimits limits_;
};

}  // namespace drc::core

#endif  // DRC_CORE_SAFETY_LIMITER_H_
