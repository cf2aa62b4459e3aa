#include "proto/convert.h"

#include <algorithm>
#include <cmath>

namespace drc::convert {

void ToProto(const core::Pose& pose, drc::v1::Pose* out) {
  out->set_x_m(pose.translation_m.x());
  out->set_y_m(pose.translation_m.y());
  out->set_z_m(pose.translation_m.z());
  out->set_qw(pose.rotation.w());
  out->set_qx(pose.rotation.x());
  out->set_qy(pose.rotation.y());
  out->set_qz(pose.rotation.z());
}

void ToProto(const core::Offset& offset, drc::v1::Offset6* out) {
  out->set_dx_m(offset.translation_m.x());
  out->set_dy_m(offset.translation_m.y());
  out->set_dz_m(offset.translation_m.z());
  out->set_rx_rad(offset.rotation_rad.x());
  out->set_ry_rad(offset.rotation_rad.y());
  out->set_rz_rad(offset.rotation_rad.z());
}

void ToProto(const core::GripperAction& action, drc::v1::GripperAction* out) {
  ToProto(action.pose, out->mutable_pose());
  out->set_gripper_opening(action.gripper_opening);
}

void ToProto(const core::SafetyReport& report, drc::v1::SafetyReport* out) {
  out->set_input_rejected_non_finite(report.rejected_non_finite);
  out->set_offset_translation_clamped(report.offset_translation_clamped);
  out->set_offset_rotation_clamped(report.offset_rotation_clamped);
  out->set_speed_clamped(report.speed_clamped);
  out->set_workspace_clamped(report.workspace_clamped);
}

core::Pose FromProto(const drc::v1::Pose& pose) {
  core::Pose out;
  out.translation_m = Eigen::Vector3d(pose.x_m(), pose.y_m(), pose.z_m());
  Eigen::Quaterniond q(pose.qw(), pose.qx(), pose.qy(), pose.qz());
  const double norm = q.norm();
  out.rotation =
      std::isfinite(norm) && norm > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
  return out;
}

core::Offset FromProto(const drc::v1::Offset6& offset) {
  return core::Offset{Eigen::Vector3d(offset.dx_m(), offset.dy_m(), offset.dz_m()),
                      Eigen::Vector3d(offset.rx_rad(), offset.ry_rad(), offset.rz_rad())};
}

core::GripperAction FromProto(const drc::v1::GripperAction& action) {
  return core::GripperAction{FromProto(action.pose()), action.gripper_opening()};
}

drc::v1::ArmMode ToProto(core::ArmMode mode) {
  switch (mode) {
    case core::ArmMode::kAutonomous:
      return drc::v1::ARM_MODE_AUTONOMOUS;
    case core::ArmMode::kCorrecting:
      return drc::v1::ARM_MODE_CORRECTING;
    case core::ArmMode::kTeleop:
      return drc::v1::ARM_MODE_TELEOP;
    case core::ArmMode::kHold:
      return drc::v1::ARM_MODE_HOLD;
    case core::ArmMode::kEStop:
      return drc::v1::ARM_MODE_ESTOP;
  }
  return drc::v1::ARM_MODE_UNSPECIFIED;
}

drc::v1::CorrectionMethod ToProto(core::CorrectionMethod method) {
  switch (method) {
    case core::CorrectionMethod::kDrc:
      return drc::v1::CORRECTION_METHOD_DRC;
    case core::CorrectionMethod::kAbsolute:
      return drc::v1::CORRECTION_METHOD_ABSOLUTE;
    case core::CorrectionMethod::kTeleop:
      return drc::v1::CORRECTION_METHOD_TELEOP;
  }
  return drc::v1::CORRECTION_METHOD_UNSPECIFIED;
}

std::optional<core::CorrectionMethod> FromProto(drc::v1::CorrectionMethod method) {
  switch (method) {
    case drc::v1::CORRECTION_METHOD_DRC:
      return core::CorrectionMethod::kDrc;
    case drc::v1::CORRECTION_METHOD_ABSOLUTE:
      return core::CorrectionMethod::kAbsolute;
    case drc::v1::CORRECTION_METHOD_TELEOP:
      return core::CorrectionMethod::kTeleop;
    default:
      return std::nullopt;
  }
}

core::OperatorSample FromProto(const drc::v1::OperatorInput& input) {
  core::OperatorSample sample;
  sample.input_seq = input.input_seq();
  sample.pedal = input.pedal();
  sample.handle_displacement = FromProto(input.handle_displacement());
  sample.has_gripper = input.has_gripper();
  sample.gripper_opening = input.gripper_opening();
  sample.indexing = input.indexing();
  sample.method = FromProto(input.method());
  sample.decay_rate = input.decay_rate();
  sample.motion_scale = input.motion_scale();
  return sample;
}

bool IsFinite(const drc::v1::Pose& pose) {
  return std::isfinite(pose.x_m()) && std::isfinite(pose.y_m()) && std::isfinite(pose.z_m()) &&
         std::isfinite(pose.qw()) && std::isfinite(pose.qx()) && std::isfinite(pose.qy()) &&
         std::isfinite(pose.qz());
}

bool IsFinite(const drc::v1::Offset6& offset) {
  return std::isfinite(offset.dx_m()) && std::isfinite(offset.dy_m()) &&
         std::isfinite(offset.dz_m()) && std::isfinite(offset.rx_rad()) &&
         std::isfinite(offset.ry_rad()) && std::isfinite(offset.rz_rad());
}

namespace {

// What each named selection takes: which steps, only fully successful episodes or all, and the
// methods whose episodes count.
struct NamedSelection {
  const char* name;
  bool whole_episodes;
  bool successful_only;
  bool drc;
  bool absolute;
};

constexpr NamedSelection kNamedSelections[] = {
    {"interventions", false, false, true, false},
    {"whole", true, false, true, false},
    {"successful", true, true, true, false},
    {"all-successful", true, true, true, true},
    {"successful-interventions", false, true, true, true},
    {"absolute", false, false, false, true},
    {"drc+absolute", false, false, true, true},
};

}  // namespace

const std::vector<std::string>& CorrectionSelectionNames() {
  static const std::vector<std::string>* names = [] {
    auto* list = new std::vector<std::string>;
    for (const NamedSelection& named : kNamedSelections) list->push_back(named.name);
    return list;
  }();
  return *names;
}

std::string CorrectionSelectionChoices() {
  const std::vector<std::string>& names = CorrectionSelectionNames();
  std::string choices;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) choices += i + 1 == names.size() ? " or " : ", ";
    choices += names[i];
  }
  return choices;
}

std::string CorrectionModeFor(const std::string& mode, const std::string& task) {
  if (mode != kPerTaskCorrections) return mode;
  return task == "wipe" ? "absolute" : "all-successful";
}

absl::StatusOr<drc::v1::CorrectionSelection> CorrectionSelectionNamed(const std::string& name) {
  for (const NamedSelection& named : kNamedSelections) {
    if (name != named.name) continue;
    drc::v1::CorrectionSelection selection;
    selection.set_steps(named.whole_episodes ? drc::v1::CorrectionSelection::STEPS_WHOLE_EPISODE
                                             : drc::v1::CorrectionSelection::STEPS_INTERVENTIONS);
    if (named.successful_only) selection.set_min_outcome_score(1.0);
    if (named.drc) selection.add_methods(drc::v1::CORRECTION_METHOD_DRC);
    if (named.absolute) selection.add_methods(drc::v1::CORRECTION_METHOD_ABSOLUTE);
    return selection;
  }
  return absl::InvalidArgumentError("corrections '" + name.substr(0, 32) + "' is not " +
                                    CorrectionSelectionChoices());
}

absl::StatusOr<drc::v1::TrainingConfig::Mixing> MixingNamed(const std::string& name) {
  if (name == "equal") return drc::v1::TrainingConfig::MIXING_EQUAL;
  if (name == "proportional") return drc::v1::TrainingConfig::MIXING_PROPORTIONAL;
  return absl::InvalidArgumentError("mixing '" + name.substr(0, 32) +
                                    "' is not equal or proportional");
}

}  // namespace drc::convert
