#ifndef DRC_ARM_AGENT_SIM_TEST_STEERING_H_
#define DRC_ARM_AGENT_SIM_TEST_STEERING_H_

// Test helper: steers the ACTUAL TCP of a SimWorld onto a point the way an ideal expert with a
// perfect view would, by correcting the command with the observed actual-minus-wanted error.

#include <Eigen/Core>

#include "arm_agent/sim/sim_world.h"

namespace drc::arm::sim::testing {

inline void SteerActualTo(SimWorld& world, const Eigen::Vector3d& wanted, double opening,
                          int corrections = 12) {
  core::GripperAction command;
  command.pose.translation_m = wanted;
  command.gripper_opening = opening;
  for (int i = 0; i < corrections; ++i) {
    world.Step(command, i == 0 ? 3.0 : 0.4);
    command.pose.translation_m += wanted - world.actual_pose().translation_m;
  }
  world.Step(command, 0.4);
}

inline void HoldFor(SimWorld& world, double opening, double seconds) {
  core::GripperAction command;
  command.pose = world.measured_pose();
  command.gripper_opening = opening;
  world.Step(command, seconds);
}

}  // namespace drc::arm::sim::testing

#endif  // DRC_ARM_AGENT_SIM_TEST_STEERING_H_
