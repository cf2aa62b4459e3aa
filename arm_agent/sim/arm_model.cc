#include "arm_agent/sim/arm_model.h"

#include <algorithm>
#include <cmath>

namespace drc::arm::sim {

double RailDeflection(const ArmParams& params, double x_m) {
  const double span = params.rail_span_m;
  const double a = std::clamp(x_m - params.rail_left_support_x_m, 0.0, span);
  const double b = span - a;
  // P a^2 b^2 / (3 E I L), normalised by its mid-span value P L^3 / (48 E I).
  return params.rail_mid_deflection_m * 16.0 * a * a * b * b / (span * span * span * span);
}

double ArmDeflection(const ArmParams& params, double y_m) {
  const double ratio = std::max(y_m, 0.0) / params.arm_deflection_ref_reach_m;
  return params.arm_deflection_ref_m * ratio * ratio * ratio;
}

void ArmModel::Reset(const core::Pose& pose, const Eigen::Vector3d& settle_m) {
  settle_m_ = settle_m;
  motor_ = pose;
  motor_.rotation.normalize();
  output_ = pose.translation_m;
  stop_y_m_ = std::numeric_limits<double>::infinity();
}

void ArmModel::Step(const core::Pose& commanded, double dt_s, double stop_y_m) {
  stop_y_m_ = stop_y_m;
  // Motor side: first-order lag, speed-limited.
  Eigen::Vector3d velocity =
      (commanded.translation_m - motor_.translation_m) / params_.tracking_time_constant_s;
  const double speed = velocity.norm();
  if (speed > params_.max_speed_m_s) velocity *= params_.max_speed_m_s / speed;
  Eigen::Vector3d step = velocity * dt_s;
  // Never overshoot the target within one sub-step.
  const Eigen::Vector3d to_go = commanded.translation_m - motor_.translation_m;
  if (step.norm() > to_go.norm()) step = to_go;
  motor_.translation_m += step;

  const Eigen::Vector3d rotation_error =
      core::LogSO3(commanded.rotation * motor_.rotation.inverse());
  Eigen::Vector3d angular = rotation_error / params_.tracking_time_constant_s;
  const double angular_speed = angular.norm();
  if (angular_speed > params_.max_angular_speed_rad_s) {
    angular *= params_.max_angular_speed_rad_s / angular_speed;
  }
  Eigen::Vector3d rotation_step = angular * dt_s;
  if (rotation_step.norm() > rotation_error.norm()) rotation_step = rotation_error;
  motor_.rotation = (core::ExpSO3(rotation_step) * motor_.rotation).normalized();

  // Backlash: the output moves only once the motor has crossed half the dead band.
  for (int i = 0; i < 3; ++i) {
    const double half_band = 0.5 * params_.backlash_m[i];
    const double gap = motor_.translation_m[i] - output_[i];
    if (gap > half_band) output_[i] = motor_.translation_m[i] - half_band;
    if (gap < -half_band) output_[i] = motor_.translation_m[i] + half_band;
  }
}

Eigen::Vector3d ArmModel::free_position() const {
  Eigen::Vector3d position = output_ + settle_m_;
  position.z() -= RailDeflection(params_, output_.x()) + ArmDeflection(params_, output_.y());
  return position;
}

core::Pose ArmModel::actual_pose() const {
  core::Pose pose = motor_;
  pose.translation_m = free_position();
  pose.translation_m.y() = std::min(pose.translation_m.y(), stop_y_m_);
  return pose;
}

Eigen::Vector3d ArmModel::static_error() const { return motor_.translation_m - free_position(); }

}  // namespace drc::arm::sim
