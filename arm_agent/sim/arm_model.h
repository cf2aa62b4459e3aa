#ifndef DRC_ARM_AGENT_SIM_ARM_MODEL_H_
#define DRC_ARM_AGENT_SIM_ARM_MODEL_H_

// The Cartesian gripper's kinematic model with the paper's non-idealities (docs/simulation.md,
// "Arm model"): first-order tracking with a speed limit on the motor side, a backlash dead band
// per axis between motor and output, the downward deflection of the rail and the arm, and the
// rail's unmeasured settle, constant through an episode.
//
// Thread-safety: a plain value; not safe for concurrent mutation.

#include <limits>

#include "arm_agent/sim/sim_params.h"
#include "core/pose.h"

namespace drc::arm::sim {

// Downward deflection of the rail (beam formula) and of the arm (cantilever) at an output
// position, in metres (>= 0).
double RailDeflection(const ArmParams& params, double x_m);
double ArmDeflection(const ArmParams& params, double y_m);

class ArmModel {
 public:
  explicit ArmModel(const ArmParams& params) : params_(params) {}

  // Puts motor and output at `pose` (backlash centred, no motion) with the arm as a whole
  // displaced by `settle_m` (the rail's unmeasured deformation this episode; constant until the
  // next Reset).
  void Reset(const core::Pose& pose, const Eigen::Vector3d& settle_m = Eigen::Vector3d::Zero());

  // Advances by dt_s towards `commanded`. `stop_y_m`, when finite, is a rigid wall the output
  // cannot pass in +y (the whiteboard); the motor side is not stopped by it.
  void Step(const core::Pose& commanded, double dt_s,
            double stop_y_m = std::numeric_limits<double>::infinity());

  // What the encoders see (motor side): the measured pose.
  const core::Pose& motor_pose() const { return motor_; }
  // Where the TCP really is: output side of the backlash, deflected, stopped by the wall.
  core::Pose actual_pose() const;
  // Actual position without the wall (the arm's unconstrained position; > wall = pressing).
  Eigen::Vector3d free_position() const;
  // Measured minus actual position from backlash, deflection and settle (without the wall).
  Eigen::Vector3d static_error() const;
  const Eigen::Vector3d& settle() const { return settle_m_; }

 private:
  ArmParams params_;
  core::Pose motor_;
  Eigen::Vector3d output_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d settle_m_ = Eigen::Vector3d::Zero();
  double stop_y_m_ = std::numeric_limits<double>::infinity();
};

}  // namespace drc::arm::sim

#endif  // DRC_ARM_AGENT_SIM_ARM_MODEL_H_
