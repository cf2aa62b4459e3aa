#include "arm_agent/sim/sim_world.h"

#include <gtest/gtest.h>

#include "arm_agent/sim/test_steering.h"

namespace drc::arm::sim {
namespace {

using testing::HoldFor;
using testing::SteerActualTo;

EpisodeSetup MakeSetup(uint64_t seed, const std::string& object = "") {
  EpisodeSetup setup;
  setup.seed = seed;
  setup.object = object;
  return setup;
}

// Reaches the fruit (plus an offset) from 40 mm in front of it, then closes the jaws.
void GraspAt(SimWorld& world, const Eigen::Vector3d& offset) {
  const Eigen::Vector3d fruit = world.fruit_center_m();
  SteerActualTo(world, fruit + offset + Eigen::Vector3d(0.0, -0.04, 0.0), 1.0);
  SteerActualTo(world, fruit + offset, 1.0);
  HoldFor(world, 0.0, 1.0);
}

TEST(GraspRuleTest, ThreeMillimetresGraspsTwelveDoesNot) {
  const GripperParams gripper;
  const double r = 0.008;
  const double open = gripper.max_aperture_m;
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.003, 0.0, 0.0}, open), GraspResult::kCaptured);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.0, 0.003}, open), GraspResult::kCaptured);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.003, 0.003, -0.003}, open), GraspResult::kCaptured);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.012, 0.0, 0.0}, open), GraspResult::kSlipped);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.0, 0.012}, open), GraspResult::kSlipped);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.0, -0.012}, open), GraspResult::kSlipped);
  // The documented limits: lateral a/2 = 10 mm, vertical w/2 + r sin(atan 0.5) = 9.58 mm.
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0099, 0.0, 0.0}, open), GraspResult::kCaptured);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0101, 0.0, 0.0}, open), GraspResult::kSlipped);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.0, 0.0095}, open), GraspResult::kCaptured);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.0, 0.0097}, open), GraspResult::kSlipped);
  EXPECT_EQ(EvaluateGrasp(gripper, r, {0.0, 0.05, 0.0}, open), GraspResult::kNoContact);
}

TEST(SimWorldTest, GraspInTheWorldSucceedsAtThreeAndFailsAtTwelveMillimetres) {
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(0.003, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, -0.003)}) {
    SimWorld world(Task::kHarvest);
    ASSERT_TRUE(world.Reset(MakeSetup(7)).ok());
    GraspAt(world, offset);
    EXPECT_EQ(world.fruit_state(), FruitState::kGraspedHooked) << offset.transpose();
    EXPECT_GT(world.measured_opening(), 0.5);
  }
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(0.012, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.012)}) {
    SimWorld world(Task::kHarvest);
    ASSERT_TRUE(world.Reset(MakeSetup(7)).ok());
    GraspAt(world, offset);
    EXPECT_EQ(world.fruit_state(), FruitState::kHanging) << offset.transpose();
    EXPECT_EQ(world.failed_grasps(), 1);
    EXPECT_LT(world.measured_opening(), 0.05);
  }
}

TEST(SimWorldTest, FullHarvestScoresOne) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(3, "orange_tomato")).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  ASSERT_EQ(world.fruit_state(), FruitState::kGraspedHooked);
  EXPECT_EQ(world.Status().phase, "lift");
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, 0.025), 0.0);
  ASSERT_EQ(world.fruit_state(), FruitState::kCarried);
  EXPECT_EQ(world.Status().phase, "retreat");
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.06, 0.025), 0.0);
  EXPECT_EQ(world.Status().phase, "place");
  const HarvestParams h;
  SteerActualTo(world, Eigen::Vector3d(h.box_center_xy_m.x(), h.box_center_xy_m.y(), 0.27), 0.0);
  EXPECT_FALSE(world.Status().done);
  HoldFor(world, 1.0, 1.0);
  const TaskStatus status = world.Status();
  EXPECT_TRUE(status.done);
  EXPECT_EQ(status.outcome, "success");
  EXPECT_DOUBLE_EQ(status.score, 1.0);
  EXPECT_EQ(world.fruit_state(), FruitState::kInBox);
}

TEST(SimWorldTest, DropOutsideTheBoxScoresHalf) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(4)).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, 0.025), 0.0);
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.08, 0.025), 0.0);
  HoldFor(world, 1.0, 1.0);
  const TaskStatus status = world.Status();
  EXPECT_TRUE(status.done);
  EXPECT_EQ(status.outcome, "partial");
  EXPECT_DOUBLE_EQ(status.score, 0.5);
}

TEST(SimWorldTest, CarriedFruitRehooksWithoutTheRetreat) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(5)).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, 0.02), 0.0);
  ASSERT_EQ(world.fruit_state(), FruitState::kCarried);
  // Straight down towards the box's height while still over the rope: the hook catches it.
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, -0.01), 0.0);
  EXPECT_NE(world.fruit_state(), FruitState::kCarried);
}

TEST(SimWorldTest, PullingAHookedFruitBackTearsItOut) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(6)).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  ASSERT_EQ(world.fruit_state(), FruitState::kGraspedHooked);
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.05, 0.0), 0.0);
  EXPECT_EQ(world.fruit_state(), FruitState::kHanging);
}

TEST(SimWorldTest, TimesOutAfterSixtySeconds) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(1)).ok());
  core::GripperAction hold;
  hold.pose = world.measured_pose();
  world.Step(hold, 59.9);
  EXPECT_FALSE(world.Status().done);
  world.Step(hold, 0.1);
  const TaskStatus status = world.Status();
  EXPECT_TRUE(status.done);
  EXPECT_EQ(status.outcome, "timeout");
  EXPECT_DOUBLE_EQ(status.score, 0.0);
  EXPECT_NEAR(world.time_s(), 60.0, 1e-9);
}

TEST(SimWorldTest, TimeoutWhileCarryingScoresHalf) {
  SimWorld world(Task::kHarvest);
  EpisodeSetup setup = MakeSetup(8);
  setup.time_limit_s = 30.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, 0.025), 0.0);
  ASSERT_EQ(world.fruit_state(), FruitState::kCarried);
  HoldFor(world, 0.0, 30.0);
  EXPECT_EQ(world.Status().outcome, "timeout");
  EXPECT_DOUBLE_EQ(world.Status().score, 0.5);
}

// Strokes the cloth up the board at x, from below to above the stain.
void Stroke(SimWorld& world, double x) {
  const WipeParams w;
  const Stain& stain = world.stain();
  const double bottom = stain.center_xz_m.y() - 0.5 * stain.diameter_m - 0.01;
  const double top = stain.center_xz_m.y() + 0.5 * stain.diameter_m + 0.01;
  SteerActualTo(world, Eigen::Vector3d(x, w.board_y_m - 0.02, bottom), 0.0);
  core::GripperAction press;
  press.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0, 0.024, 0);
  world.Step(press, 1.0);
  press.pose.translation_m.z() += top - bottom;
  world.Step(press, 2.0);
  press.pose.translation_m.y() -= 0.04;
  world.Step(press, 1.0);
}

TEST(SimWorldTest, WipeScoresOneHalfAndZero) {
  // A stain wider than the cloth: one central stroke leaves the sides.
  uint64_t seed = 0;
  SimWorld probe(Task::kWipe);
  for (;; ++seed) {
    ASSERT_TRUE(probe.Reset(MakeSetup(seed)).ok());
    if (probe.stain().diameter_m > 0.030) break;
  }
  {
    SimWorld world(Task::kWipe);
    ASSERT_TRUE(world.Reset(MakeSetup(seed)).ok());
    const double x = world.stain().center_xz_m.x();
    Stroke(world, x);
    EXPECT_FALSE(world.Status().done);
    EXPECT_GT(world.stain().ErasedFraction(), 0.5);
    EXPECT_EQ(world.Status().phase, "check");
    Stroke(world, x - 0.012);
    Stroke(world, x + 0.012);
    EXPECT_TRUE(world.Status().done);
    EXPECT_EQ(world.Status().outcome, "success");
    EXPECT_DOUBLE_EQ(world.Status().score, 1.0);
  }
  {
    SimWorld world(Task::kWipe);
    ASSERT_TRUE(world.Reset(MakeSetup(seed)).ok());
    Stroke(world, world.stain().center_xz_m.x());
    HoldFor(world, 0.0, 60.0);
    EXPECT_EQ(world.Status().outcome, "timeout");
    EXPECT_DOUBLE_EQ(world.Status().score, 0.5);
  }
  {
    SimWorld world(Task::kWipe);
    ASSERT_TRUE(world.Reset(MakeSetup(seed)).ok());
    // Aligned but never pressed: nothing is erased.
    SteerActualTo(world, Eigen::Vector3d(world.stain().center_xz_m.x(), 0.30, 0.3), 0.0);
    HoldFor(world, 0.0, 60.0);
    EXPECT_DOUBLE_EQ(world.stain().ErasedFraction(), 0.0);
    EXPECT_DOUBLE_EQ(world.Status().score, 0.0);
  }
}

TEST(SimWorldTest, SameSeedSameEpisode) {
  for (Task task : {Task::kHarvest, Task::kWipe}) {
    SimWorld a(task);
    SimWorld b(task);
    SimWorld c(task);
    ASSERT_TRUE(a.Reset(MakeSetup(42)).ok());
    ASSERT_TRUE(b.Reset(MakeSetup(42)).ok());
    ASSERT_TRUE(c.Reset(MakeSetup(43)).ok());
    core::GripperAction target;
    target.pose.translation_m = Eigen::Vector3d(0.05, 0.25, 0.33);
    for (int i = 0; i < 50; ++i) {
      a.Step(target, 0.1);
      b.Step(target, 0.1);
    }
    EXPECT_EQ(a.actual_pose().translation_m, b.actual_pose().translation_m);
    if (task == Task::kHarvest) {
      EXPECT_EQ(a.fruit_center_m(), b.fruit_center_m());
      EXPECT_NE(a.fruit_center_m(), c.fruit_center_m());
    } else {
      EXPECT_EQ(a.stain().center_xz_m, b.stain().center_xz_m);
      EXPECT_EQ(a.stain().diameter_m, b.stain().diameter_m);
      EXPECT_NE(a.stain().center_xz_m, c.stain().center_xz_m);
    }
  }
}

TEST(SimWorldTest, EpisodesSpanTheDocumentedRanges) {
  const SimParams params;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    SimWorld harvest(Task::kHarvest);
    ASSERT_TRUE(harvest.Reset(MakeSetup(seed)).ok());
    EXPECT_GE(harvest.fruit_center_m().x(), params.harvest.area_min_x_m);
    EXPECT_LE(harvest.fruit_center_m().x(), params.harvest.area_max_x_m);
    SimWorld wipe(Task::kWipe);
    ASSERT_TRUE(wipe.Reset(MakeSetup(seed)).ok());
    EXPECT_GE(wipe.stain().diameter_m, 0.020);
    EXPECT_LE(wipe.stain().diameter_m, 0.035);
  }
}

TEST(SimWorldTest, RejectsUnknownObjects) {
  SimWorld harvest(Task::kHarvest);
  EXPECT_EQ(harvest.Reset(MakeSetup(1, "banana")).code(), absl::StatusCode::kNotFound);
  SimWorld wipe(Task::kWipe);
  EXPECT_EQ(wipe.Reset(MakeSetup(1, "raspberry")).code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(wipe.Reset(MakeSetup(1, "stain")).ok());
}

TEST(SimWorldTest, GroundTruthPoseErrorIsBacklashPlusDeflection) {
  SimParams params;
  params.arm.rail_settle_max_m.setZero();  // (the settle has its own test)
  SimWorld world(Task::kHarvest, params);
  ASSERT_TRUE(world.Reset(MakeSetup(2)).ok());
  core::GripperAction target;
  target.pose.translation_m = Eigen::Vector3d(0.0, 0.30, 0.35);
  world.Step(target, 5.0);
  const SimGroundTruth truth = world.GroundTruth();
  const Eigen::Vector3d expected =
      world.measured_pose().translation_m - world.actual_pose().translation_m;
  EXPECT_NEAR((truth.pose_error.translation_m - expected).norm(), 0.0, 1e-12);
  // At the rail's middle, the output 1 mm behind the motor at 0.30 m reach:
  // 4 mm + 2 (0.299/0.35)^3 mm + 0.5 mm backlash.
  EXPECT_NEAR(expected.z(), 0.004 + 0.002 * std::pow(0.299 / 0.35, 3) + 0.0005, 1e-7);
  EXPECT_NEAR(expected.y(), 0.001, 1e-6);
}

TEST(SimWorldTest, RailSettleIsDrawnPerEpisodeWithinItsBoundsAndLeavesTheSceneAsItWas) {
  SimParams rigid;
  rigid.arm.rail_settle_max_m.setZero();
  const Eigen::Vector3d bound = SimParams().arm.rail_settle_max_m;
  Eigen::Vector3d largest = Eigen::Vector3d::Zero();
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SimWorld world(Task::kHarvest);
    SimWorld without(Task::kHarvest, rigid);
    ASSERT_TRUE(world.Reset(MakeSetup(seed)).ok());
    ASSERT_TRUE(without.Reset(MakeSetup(seed)).ok());
    // The same fruit as without the settle; the arm itself is displaced, unseen by encoders.
    EXPECT_EQ(world.fruit_center_m(), without.fruit_center_m());
    EXPECT_EQ(world.measured_pose().translation_m, without.measured_pose().translation_m);
    const Eigen::Vector3d settle =
        world.actual_pose().translation_m - without.actual_pose().translation_m;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(settle[i]), bound[i] + 1e-12);
      largest[i] = std::max(largest[i], std::abs(settle[i]));
    }
    // Constant through the episode, and part of the pose error the ground truth reports.
    core::GripperAction hold;
    hold.pose = world.measured_pose();
    world.Step(hold, 1.0);
    without.Step(hold, 1.0);
    EXPECT_NEAR(
        (world.actual_pose().translation_m - without.actual_pose().translation_m - settle).norm(),
        0.0, 1e-12);
    EXPECT_NEAR((world.GroundTruth().pose_error.translation_m -
                 without.GroundTruth().pose_error.translation_m + settle)
                    .norm(),
                0.0, 1e-12);
  }
  // Uniform in the bounds: over 40 episodes some come near them.
  for (int i = 0; i < 3; ++i) EXPECT_GT(largest[i], 0.7 * bound[i]);
}

TEST(SimWorldTest, FailingPredictsAMisalignedGraspNotAnOrdinaryApproach) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(7)).ok());
  const Eigen::Vector3d fruit = world.fruit_center_m();
  // Aligned, 30 mm short in depth inside the grasp zone: an ordinary approach.
  SteerActualTo(world, fruit + Eigen::Vector3d(0.0, -0.03, 0.0), 1.0);
  ASSERT_EQ(world.Status().phase, "grasp");
  EXPECT_FALSE(world.GroundTruth().failing);
  // Heading 14 mm to the side of the fruit: a grasp there would not hold.
  core::GripperAction aside;
  aside.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0.014, 0, 0);
  aside.gripper_opening = 1.0;
  world.Step(aside, 0.005);
  EXPECT_TRUE(world.GroundTruth().failing);
  // Heading back to the fruit: fine again.
  SteerActualTo(world, fruit + Eigen::Vector3d(0.0, -0.02, 0.0), 1.0);
  EXPECT_FALSE(world.GroundTruth().failing);
}

TEST(SimWorldTest, JawsShutOnNothingAreFailingAndEndAsAnEarlyClose) {
  SimWorld world(Task::kHarvest);
  EpisodeSetup setup = MakeSetup(9);
  setup.time_limit_s = 20.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  // Closed in mid-air, 80 mm in front of the fruit.
  SteerActualTo(world, world.fruit_center_m() + Eigen::Vector3d(0.0, -0.08, 0.0), 0.0);
  EXPECT_EQ(world.Status().phase, "approach");
  EXPECT_TRUE(world.GroundTruth().failing);
  HoldFor(world, 0.0, 20.0);
  ASSERT_TRUE(world.Status().done);
  EXPECT_EQ(world.Status().failure, "early_close");
}

TEST(SimWorldTest, ClosingOnAirBesideTheFruitIsAMissNotAnEarlyClose) {
  SimWorld world(Task::kHarvest);
  EpisodeSetup setup = MakeSetup(9);
  setup.time_limit_s = 20.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  GraspAt(world, Eigen::Vector3d(0.03, 0.0, 0.0));  // at its depth, 30 mm to the side
  HoldFor(world, 0.0, 20.0);
  ASSERT_TRUE(world.Status().done);
  EXPECT_EQ(world.Status().failure, "missed_fruit");
}

TEST(SimWorldTest, AnEpisodeEndsWithItsFirstFailureNotTheLast) {
  // Torn off its hook, then grasped at again beside it: the tear is the cause.
  SimWorld world(Task::kHarvest);
  EpisodeSetup setup = MakeSetup(6);
  setup.time_limit_s = 120.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  GraspAt(world, Eigen::Vector3d::Zero());
  const Eigen::Vector3d tcp = world.actual_pose().translation_m;
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.05, 0.0), 0.0);
  ASSERT_EQ(world.fruit_state(), FruitState::kHanging);
  SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.05, 0.0), 1.0);
  GraspAt(world, Eigen::Vector3d(0.03, 0.0, 0.0));
  ASSERT_FALSE(world.Status().done);
  HoldFor(world, 0.0, 120.0);
  ASSERT_TRUE(world.Status().done);
  EXPECT_EQ(world.Status().failure, "stem_tear");
}

TEST(SimWorldTest, NoFailingTimerNearTheEnd) {
  SimWorld world(Task::kHarvest);
  ASSERT_TRUE(world.Reset(MakeSetup(1)).ok());
  core::GripperAction hold;
  hold.pose = world.measured_pose();
  hold.gripper_opening = 1.0;
  world.Step(hold, 58.0);
  EXPECT_FALSE(world.Status().done);
  EXPECT_FALSE(world.GroundTruth().failing);
}

TEST(SimWorldTest, FailureTaxonomy) {
  {
    SimWorld world(Task::kHarvest);
    ASSERT_TRUE(world.Reset(MakeSetup(7)).ok());
    GraspAt(world, Eigen::Vector3d(0.012, 0.0, 0.0));
    HoldFor(world, 0.0, 60.0);
    EXPECT_EQ(world.Status().failure, "misaligned_grasp");
  }
  {
    SimWorld world(Task::kHarvest);
    ASSERT_TRUE(world.Reset(MakeSetup(6)).ok());
    GraspAt(world, Eigen::Vector3d::Zero());
    const Eigen::Vector3d tcp = world.actual_pose().translation_m;
    // A pull back in y before the lift predicts the tear, then tears.
    core::GripperAction back;
    back.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0, -0.05, 0);
    back.gripper_opening = 0.0;
    world.Step(back, 0.005);
    EXPECT_TRUE(world.GroundTruth().failing);
    SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.05, 0.0), 0.0);
    HoldFor(world, 0.0, 60.0);
    EXPECT_EQ(world.Status().failure, "stem_tear");
  }
  {
    SimWorld world(Task::kHarvest);
    ASSERT_TRUE(world.Reset(MakeSetup(3)).ok());
    GraspAt(world, Eigen::Vector3d::Zero());
    const Eigen::Vector3d tcp = world.actual_pose().translation_m;
    SteerActualTo(world, tcp + Eigen::Vector3d(0.0, 0.0, 0.025), 0.0);
    SteerActualTo(world, tcp + Eigen::Vector3d(0.0, -0.06, 0.025), 0.0);
    const HarvestParams h;
    SteerActualTo(world, Eigen::Vector3d(h.box_center_xy_m.x(), h.box_center_xy_m.y(), 0.27), 0.0);
    HoldFor(world, 1.0, 1.0);
    ASSERT_EQ(world.Status().outcome, "success");
    EXPECT_EQ(world.Status().failure, "");
  }
  {
    SimWorld wipe(Task::kWipe);
    EpisodeSetup setup = MakeSetup(2);
    setup.time_limit_s = 10.0;
    ASSERT_TRUE(wipe.Reset(setup).ok());
    core::GripperAction hold;
    hold.pose = wipe.measured_pose();
    wipe.Step(hold, 10.0);
    EXPECT_EQ(wipe.Status().failure, "timeout");
  }
}

TEST(SimWorldTest, WipePressingThatErasesNothingIsFailingAndEndsAsAMiss) {
  SimWorld world(Task::kWipe);
  EpisodeSetup setup = MakeSetup(4);
  setup.time_limit_s = 30.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  const WipeParams w;
  const Stain& stain = world.stain();
  // Pressed 18 mm beside the stain's centre: the cloth's edge wipes the stain's edge, then sits.
  const Eigen::Vector3d beside(stain.center_xz_m.x() + 0.018, w.board_y_m - 0.02,
                               stain.center_xz_m.y());
  SteerActualTo(world, beside, 0.0);
  core::GripperAction press;
  press.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0, 0.024, 0);
  world.Step(press, 1.0);
  ASSERT_TRUE(world.in_contact());
  ASSERT_GT(world.stain().ErasedFraction(), 0.0);
  EXPECT_FALSE(world.GroundTruth().failing);  // ink under the cloth's band: it may move on
  world.Step(press, w.stalled_s - 0.5);
  EXPECT_FALSE(world.GroundTruth().failing);
  world.Step(press, 0.5);
  EXPECT_TRUE(world.GroundTruth().failing);  // nothing erased for stalled_s
  HoldFor(world, 0.0, 30.0);
  ASSERT_TRUE(world.Status().done);
  EXPECT_EQ(world.Status().failure, "miss");
}

// A stain wider than the cloth (the widest of the first seeds).
uint64_t WideStainSeed() {
  SimWorld probe(Task::kWipe);
  for (uint64_t seed = 0;; ++seed) {
    EXPECT_TRUE(probe.Reset(MakeSetup(seed)).ok());
    if (probe.stain().diameter_m > 0.033) return seed;
  }
}

TEST(SimWorldTest, WipePressingBetweenTwoRemnantsIsFailing) {
  SimParams params;
  params.wipe.stalled_s = 1e9;  // the steering below takes longer; the stall rule is not tested
  SimWorld world(Task::kWipe, params);
  ASSERT_TRUE(world.Reset(MakeSetup(WideStainSeed())).ok());
  const double x = world.stain().center_xz_m.x();
  Stroke(world, x);  // leaves the two sides
  ASSERT_FALSE(world.Status().done);
  const WipeParams w;
  SteerActualTo(world, Eigen::Vector3d(x, w.board_y_m - 0.02, world.stain().center_xz_m.y()), 0.0);
  core::GripperAction press;
  press.pose.translation_m = world.measured_pose().translation_m + Eigen::Vector3d(0, 0.024, 0);
  world.Step(press, 0.3);
  ASSERT_TRUE(world.in_contact());
  EXPECT_FALSE(world.GroundTruth().failing);  // not yet: a stroke's end may be lifting
  world.Step(press, w.clean_press_s - 0.3);
  EXPECT_TRUE(world.GroundTruth().failing);
  // The expert's next stroke is over one of the remnants, not between them.
  EXPECT_GT(std::abs(world.GroundTruth().desired_pose.translation_m.x() - x), 0.006);
}

// Follows the simulator's desired pose as an ideal expert with a perfect view would (commanding
// it plus the arm's static error, at the control period) until the episode ends.
void FollowGuidance(SimWorld& world) {
  core::GripperAction command;
  command.gripper_opening = 0.0;
  for (int step = 0; step < 600 && !world.Status().done; ++step) {
    const SimGroundTruth truth = world.GroundTruth();
    command.pose.translation_m = truth.desired_pose.translation_m + truth.pose_error.translation_m;
    world.Step(command, 0.1);
  }
}

TEST(SimWorldTest, FollowingTheWipeGuidanceErasesEveryStain) {
  // Every stain of the first 30 seeds, the widest included, is wiped clean by the guidance
  // (until 2026-12-16 it pressed between the two remnants a central stroke leaves).
  for (uint64_t seed = 0; seed < 30; ++seed) {
    SimWorld world(Task::kWipe);
    ASSERT_TRUE(world.Reset(MakeSetup(seed)).ok());
    FollowGuidance(world);
    EXPECT_EQ(world.Status().outcome, "success")
        << "seed " << seed << " diameter " << world.stain().diameter_m << " left "
        << world.stain().remaining_cells << " of " << world.stain().total_cells;
  }
}

TEST(SimWorldTest, WipePressingShortOfTheBoardIsAShallowContact) {
  // Without the rail's settle the arm's y error is the backlash's 1 mm at most; the stall rule
  // (nothing erased for stalled_s) is another test's.
  SimParams params;
  params.arm.rail_settle_max_m.setZero();
  params.wipe.stalled_s = 1e9;
  SimWorld world(Task::kWipe, params);
  EpisodeSetup setup = MakeSetup(5);
  setup.time_limit_s = 10.0;
  ASSERT_TRUE(world.Reset(setup).ok());
  const WipeParams w;
  const Stain& stain = world.stain();
  SteerActualTo(world,
                Eigen::Vector3d(stain.center_xz_m.x(), w.board_y_m - 0.02, stain.center_xz_m.y()),
                0.0);
  // Commanded 1.9 mm in front of the face (meant to press), so the cloth stays short of it.
  core::GripperAction press;
  press.pose.translation_m = world.measured_pose().translation_m;
  press.pose.translation_m.y() = w.board_y_m - 0.0019;
  world.Step(press, 0.3);
  EXPECT_FALSE(world.GroundTruth().failing);  // not yet: it may still be on its way
  world.Step(press, 0.3);
  ASSERT_FALSE(world.in_contact());
  EXPECT_TRUE(world.GroundTruth().failing);
  world.Step(press, 10.0);
  ASSERT_TRUE(world.Status().done);
  EXPECT_EQ(world.Status().failure, "shallow_contact");
}

}  // namespace
}  // namespace drc::arm::sim
