#include "arm_agent/sim/arm_model.h"

#include <gtest/gtest.h>

namespace drc::arm::sim {
namespace {

core::Pose At(double x, double y, double z) {
  core::Pose pose;
  pose.translation_m = Eigen::Vector3d(x, y, z);
  return pose;
}

void Settle(ArmModel& arm, const core::Pose& target, double seconds = 3.0) {
  const ArmParams params;
  for (int i = 0; i < static_cast<int>(seconds / params.internal_step_s); ++i) {
    arm.Step(target, params.internal_step_s);
  }
}

TEST(ArmModelTest, BacklashLagsHalfTheDeadBandBehindTheMotion) {
  const ArmParams params;
  ArmModel arm(params);
  arm.Reset(At(0.0, 0.2, 0.3));
  Settle(arm, At(0.05, 0.25, 0.35));
  // After moving +x, +y, +z the output trails the motor by half the dead band on each axis.
  const Eigen::Vector3d deflection(0.0, 0.0,
                                   RailDeflection(params, arm.free_position().x()) +
                                       ArmDeflection(params, arm.free_position().y()));
  const Eigen::Vector3d backlash = arm.static_error() - deflection;
  EXPECT_NEAR(backlash.x(), 0.5 * params.backlash_m.x(), 1e-6);
  EXPECT_NEAR(backlash.y(), 0.5 * params.backlash_m.y(), 1e-6);
  EXPECT_NEAR(backlash.z(), 0.5 * params.backlash_m.z(), 1e-4);
  EXPECT_NEAR(backlash.x(), 0.001, 1e-6);  // the documented 1 mm

  Settle(arm, At(0.0, 0.25, 0.35));  // reverse in x only
  const Eigen::Vector3d reversed = arm.static_error();
  EXPECT_NEAR(reversed.x(), -0.001, 1e-6);
  EXPECT_NEAR(reversed.y(), 0.001, 1e-6);
}

TEST(ArmModelTest, ReversalSmallerThanTheDeadBandDoesNotMoveTheOutput) {
  const ArmParams params;
  ArmModel arm(params);
  arm.Reset(At(0.0, 0.2, 0.3));
  Settle(arm, At(0.02, 0.2, 0.3));
  const double output_x = arm.free_position().x();
  Settle(arm, At(0.0185, 0.2, 0.3));  // back 1.5 mm < 2 mm dead band
  EXPECT_NEAR(arm.free_position().x(), output_x, 1e-9);
  EXPECT_NEAR(arm.motor_pose().translation_m.x(), 0.0185, 1e-6);
}

TEST(ArmModelTest, RailDeflectionFollowsTheBeamFormula) {
  const ArmParams params;
  EXPECT_NEAR(RailDeflection(params, 0.0), 0.004, 1e-12);
  EXPECT_NEAR(RailDeflection(params, -0.6), 0.0, 1e-12);
  EXPECT_NEAR(RailDeflection(params, 0.6), 0.0, 1e-12);
  // a = 0.9, b = 0.3: 4 mm * 16 * 0.81 * 0.09 / 1.2^4 = 2.25 mm.
  EXPECT_NEAR(RailDeflection(params, 0.3), 0.00225, 1e-9);
  EXPECT_NEAR(RailDeflection(params, -0.3), 0.00225, 1e-9);
  EXPECT_NEAR(ArmDeflection(params, 0.35), 0.002, 1e-12);
  EXPECT_NEAR(ArmDeflection(params, 0.175), 0.00025, 1e-12);
}

TEST(ArmModelTest, ActualIsDeflectedDownwardByRailAndArm) {
  const ArmParams params;
  ArmModel arm(params);
  arm.Reset(At(0.1, 0.3, 0.3));
  const Eigen::Vector3d actual = arm.actual_pose().translation_m;
  EXPECT_NEAR(0.3 - actual.z(), RailDeflection(params, 0.1) + ArmDeflection(params, 0.3), 1e-12);
  EXPECT_NEAR(actual.x(), 0.1, 1e-12);
}

TEST(ArmModelTest, MotorSpeedIsLimited) {
  const ArmParams params;
  ArmModel arm(params);
  arm.Reset(At(0.0, 0.1, 0.3));
  arm.Step(At(0.3, 0.1, 0.3), 0.1);
  EXPECT_NEAR(arm.motor_pose().translation_m.x(), params.max_speed_m_s * 0.1, 1e-9);
}

TEST(ArmModelTest, WallStopsTheOutputButNotTheMotor) {
  const ArmParams params;
  ArmModel arm(params);
  arm.Reset(At(0.0, 0.30, 0.3));
  for (int i = 0; i < 400; ++i) arm.Step(At(0.0, 0.33, 0.3), params.internal_step_s, 0.32);
  EXPECT_DOUBLE_EQ(arm.actual_pose().translation_m.y(), 0.32);
  EXPECT_GT(arm.free_position().y(), 0.325);
  EXPECT_NEAR(arm.motor_pose().translation_m.y(), 0.33, 1e-6);
}

}  // namespace
}  // namespace drc::arm::sim
