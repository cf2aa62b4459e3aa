#include "core/safety_limiter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace drc::core {
namespace {

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

// Scales v down to `max_norm` if it is longer; returns whether it did.
bool CapNorm(Eigen::Vector3d& v, double max_norm) {
  const double norm = v.norm();
  if (norm <= max_norm) return false;
  v *= max_norm / norm;
  return true;
}

}  // namespace

absl::Status SafetyLimits::Validate() const {
  auto bad = [](const std::string& field) {
    return absl::InvalidArgumentError("safety limit '" + field + "' must be finite and positive");
  };
  if (!PositiveFinite(max_offset_translation_m)) return bad("max_offset_translation_m");
  if (!PositiveFinite(max_offset_rotation_rad)) return bad("max_offset_rotation_rad");
  if (!PositiveFinite(max_speed_mps)) return bad("max_speed_mps");
  if (!PositiveFinite(max_angular_speed_radps)) return bad("max_angular_speed_radps");
  if (!workspace_min_m.allFinite() || !workspace_max_m.allFinite() ||
      (workspace_max_m.array() <= workspace_min_m.array()).any()) {
    return absl::InvalidArgumentError("workspace box must be finite with max > min on every axis");
  }
  return absl::OkStatus();
}

void SafetyReport::Merge(const SafetyReport& other) {
  rejected_non_finite |= other.rejected_non_finite;
  offset_translation_clamped |= other.offset_translation_clamped;
  offset_rotation_clamped |= other.offset_rotation_clamped;
  speed_clamped |= other.speed_clamped;
  workspace_clamped |= other.workspace_clamped;
}

SafetyLimiter::SafetyLimiter(const SafetyLimits& limits) : limits_(limits) {
  if (const absl::Status status = limits_.Validate(); !status.ok()) {
    std::fprintf(stderr, "drc::core::SafetyLimiter: %s\n", std::string(status.message()).c_str());
    std::abort();
  }
}

Limited<Offset> SafetyLimiter::LimitOffset(const Offset& offset) const {
  Limited<Offset> out{offset, {}};
  if (!IsFinite(offset)) {
    out.value = Offset::Zero();
    out.report.rejected_non_finite = true;
    return out;
  }
  out.report.offset_translation_clamped =
      CapNorm(out.value.translation_m, limits_.max_offset_translation_m);
  out.report.offset_rotation_clamped =
      CapNorm(out.value.rotation_rad, limits_.max_offset_rotation_rad);
  return out;
}

Pose SafetyLimiter::ClampToWorkspace(const Pose& pose, bool* clamped) const {
  Pose out = pose;
  out.translation_m =
      pose.translation_m.cwiseMax(limits_.workspace_min_m).cwiseMin(limits_.workspace_max_m);
  if (clamped != nullptr) *clamped = out.translation_m != pose.translation_m;
  return out;
}

Limited<GripperAction> SafetyLimiter::LimitTarget(const GripperAction& previous,
                                                  const GripperAction& desired,
                                                  double period_s) const {
  Limited<GripperAction> out{desired, {}};
  // A quaternion whose norm overflows or vanishes names no rotation; treat it as non-finite.
  const double quaternion_norm = desired.pose.rotation.norm();
  const bool finite = IsFinite(desired.pose) && std::isfinite(desired.gripper_opening) &&
                      std::isfinite(quaternion_norm) && quaternion_norm > 1e-6;
  if (!finite) {
    out.value = previous;
    out.report.rejected_non_finite = true;
    return out;
  }
  out.value.pose.rotation.normalize();

  // Per-step change: translation and rotation capped separately, direction kept.
  const double step_s = std::isfinite(period_s) && period_s > 0.0 ? period_s : 0.0;
  Eigen::Vector3d delta = out.value.pose.translation_m - previous.pose.translation_m;
  if (CapNorm(delta, limits_.max_speed_mps * step_s)) {
    out.value.pose.translation_m = previous.pose.translation_m + delta;
    out.report.speed_clamped = true;
  }
  Eigen::Vector3d rotation_delta =
      LogSO3(out.value.pose.rotation * previous.pose.rotation.conjugate());
  if (CapNorm(rotation_delta, limits_.max_angular_speed_radps * step_s)) {
    out.value.pose.rotation = (ExpSO3(rotation_delta) * previous.pose.rotation).normalized();
    out.report.speed_clamped = true;
  }

  bool clamped = false;
  out.value.pose = ClampToWorkspace(out.value.pose, &clamped);
  out.report.workspace_clamped = clamped;
  out.value.gripper_opening = std::clamp(out.value.gripper_opening, 0.0, 1.0);
  return out;
}

}  // namespace drc::core
