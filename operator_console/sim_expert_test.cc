#include "operator_console/sim_expert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace drc::console {
namespace {

struct FakeArm {
  std::string arm_id = "a1";
  std::string task = "harvest";
  std::string episode_id = "a1-ep-1";
  std::string phase = "grasp";
  bool failing = true;
  Eigen::Vector3d error_m = Eigen::Vector3d(0.02, 0.0, 0.0);
  double needs_attention = 0.9;
  // Measured jaw opening (1 = open).
  double gripper_opening = 1.0;
  // Backlash: measured (motor) minus actual.
  Eigen::Vector3d pose_error_m = Eigen::Vector3d::Zero();
  // The executed target minus the measured pose (where the arm is heading); none = no
  // executed target in the telemetry.
  std::optional<Eigen::Vector3d> heading_ahead_m;
  // The arm's last step clamped the correction offset at its cap.
  bool offset_capped = false;
  // The executed gripper command (with an executed target at the measured pose plus
  // heading_ahead_m); negative = none.
  double executed_gripper = -1.0;
};

v1::ArmState MakeArm(const FakeArm& f) {
  v1::ArmState arm;
  arm.set_arm_id(f.arm_id);
  arm.set_task(f.task);
  arm.set_connected(true);
  arm.set_needs_attention(f.needs_attention);
  arm.mutable_parameters()->set_motion_scale(1.0);
  v1::Telemetry* t = arm.mutable_telemetry();
  t->set_episode_id(f.episode_id);
  t->set_mode(v1::ARM_MODE_AUTONOMOUS);
  t->set_gripper_opening(f.gripper_opening);
  const Eigen::Vector3d measured(0.1, 0.3, 0.3);
  t->mutable_pose()->set_x_m(measured.x());
  t->mutable_pose()->set_y_m(measured.y());
  t->mutable_pose()->set_z_m(measured.z());
  t->mutable_pose()->set_qw(1.0);
  if (f.heading_ahead_m || f.executed_gripper >= 0.0) {
    const Eigen::Vector3d executed = measured + f.heading_ahead_m.value_or(Eigen::Vector3d::Zero());
    t->mutable_executed_action()->set_gripper_opening(std::max(f.executed_gripper, 0.0));
    v1::Pose* pose = t->mutable_executed_action()->mutable_pose();
    pose->set_x_m(executed.x());
    pose->set_y_m(executed.y());
    pose->set_z_m(executed.z());
    pose->set_qw(1.0);
  }
  t->mutable_last_safety()->set_offset_translation_clamped(f.offset_capped);
  v1::SimGroundTruth* g = t->mutable_ground_truth();
  g->set_phase(f.phase);
  g->set_failing(f.failing);
  g->set_task_error_m(f.error_m.norm());
  const Eigen::Vector3d actual = measured - f.pose_error_m;
  const Eigen::Vector3d desired = actual + f.error_m;
  g->mutable_desired_pose()->set_x_m(desired.x());
  g->mutable_desired_pose()->set_y_m(desired.y());
  g->mutable_desired_pose()->set_z_m(desired.z());
  g->mutable_desired_pose()->set_qw(1.0);
  g->mutable_pose_error()->set_dx_m(f.pose_error_m.x());
  g->mutable_pose_error()->set_dy_m(f.pose_error_m.y());
  g->mutable_pose_error()->set_dz_m(f.pose_error_m.z());
  return arm;
}

v1::ArmsView View(std::initializer_list<FakeArm> arms) {
  v1::ArmsView view;
  for (const FakeArm& arm : arms) *view.add_arms() = MakeArm(arm);
  return view;
}

ExpertConfig Noiseless() {
  ExpertConfig config;
  config.hand_noise_m = 0.0;
  config.perception_noise_m = 0.0;
  return config;
}

// Runs Act every 10 ms from `from` to `to`; returns the last action.
ExpertAction RunUntil(SimExpert& expert, double from, double to) {
  ExpertAction action;
  for (double t = from; t <= to + 1e-9; t += 0.01) action = expert.Act(t);
  return action;
}

TEST(SimExpertTest, PressesOnlyAfterItsReactionDelay) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  expert.See(0.0, View({FakeArm()}));
  EXPECT_FALSE(RunUntil(expert, 0.0, 0.29).handle.pedal);
  EXPECT_TRUE(RunUntil(expert, 0.30, 0.31).handle.pedal);
  EXPECT_EQ(expert.attended_arm(), "a1");
}

TEST(SimExpertTest, HandSpeedIsLimitedAndItDoesNotOvershootDespiteTheDelay) {
  // (Absolute: it keeps holding while the view says failing, so the hand's path is all there.)
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  FakeArm arm;
  arm.phase = "retreat";
  arm.error_m = Eigen::Vector3d(0.03, -0.01, 0.0);
  expert.See(0.0, View({arm}));
  double previous = 0.0;
  double t = 0.3;
  for (; t < 0.6; t += 0.01) {
    const ExpertAction action = expert.Act(t);
    const double moved = action.handle.displacement.translation_m.norm();
    EXPECT_LE(moved - previous, 0.1 * 0.01 + 1e-9);
    previous = moved;
  }
  // No new view: the expert knows what its hand has done and stops at the error it saw.
  ExpertAction action = RunUntil(expert, t, 5.0);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_NEAR(action.handle.displacement.translation_m.x(), 0.03, 1e-4);
  EXPECT_NEAR(action.handle.displacement.translation_m.y(), -0.01, 1e-4);
  EXPECT_LE(action.handle.displacement.translation_m.x(), 0.03 + 1e-9);
}

TEST(SimExpertTest, UsesTheActualGripperNotTheMotorPose) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  FakeArm arm;
  arm.error_m = Eigen::Vector3d(0.0, 0.0, 0.01);
  arm.pose_error_m = Eigen::Vector3d(0.0, 0.0, 0.004);
  expert.See(0.0, View({arm}));
  const ExpertAction action = RunUntil(expert, 0.3, 5.0);
  EXPECT_NEAR(action.handle.displacement.translation_m.z(), 0.01, 1e-4);
}

TEST(SimExpertTest, DrcLetsGoAsSoonAsTheCorrectionIsDelivered) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  // 20 mm to the side, failing; no newer view comes: the expert does not wait to see the arm
  // arrive (the offset carries it). Its hand closes the error as 20 mm e^(-2.5 t) from 0.3 s,
  // within the 3 mm tolerance at 1.06 s, and it lets go settle_s later.
  expert.See(0.0, View({FakeArm()}));
  EXPECT_TRUE(RunUntil(expert, 0.0, 1.5).handle.pedal);
  const ExpertAction last_held = expert.Act(1.5);
  EXPECT_NEAR(last_held.handle.displacement.translation_m.x(), 0.02, 0.003);
  EXPECT_FALSE(RunUntil(expert, 1.51, 1.65).handle.pedal);
  EXPECT_EQ(expert.load().at("a1").presses, 1);
  // The same (old) view, still failing, does not make it press again.
  EXPECT_FALSE(RunUntil(expert, 1.66, 3.0).handle.pedal);
  // A newer view that still predicts the failure does.
  expert.See(3.0, View({FakeArm()}));
  EXPECT_TRUE(RunUntil(expert, 3.01, 3.4).handle.pedal);
  EXPECT_EQ(expert.load().at("a1").presses, 2);
}

TEST(SimExpertTest, DoesNotPressOnAnOrdinaryApproach) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm approaching;
  approaching.failing = false;
  approaching.needs_attention = 0.4;
  approaching.error_m = Eigen::Vector3d(0.002, 0.03, 0.001);
  expert.See(0.0, View({approaching}));
  EXPECT_FALSE(RunUntil(expert, 0.0, 3.0).handle.pedal);
  EXPECT_EQ(expert.load().count("a1") == 0 ? 0 : expert.load().at("a1").presses, 0);
}

// The engage rule reads what the expert sees of the arm: the server's score makes it look, not
// press; an arm seen standing still for engage_still_s makes it press (after its reaction delay).
TEST(SimExpertTest, PressesOnAnArmSeenStandingStillNotOnTheServersScore) {
  ExpertConfig config = Noiseless();
  config.engage_still_s = 2.0;
  FakeArm arm;
  arm.failing = false;
  arm.needs_attention = 1.0;
  arm.error_m = Eigen::Vector3d(0.002, 0.03, 0.001);
  // Views every 0.1 s; the arm moves 5 mm per view while `moving`.
  auto run = [&](bool moving) {
    SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
    double first_press_s = -1.0;
    for (int i = 0; i <= 40 && first_press_s < 0.0; ++i) {
      const double t = 0.1 * i;
      v1::ArmsView view = View({arm});
      if (moving)
        view.mutable_arms(0)->mutable_telemetry()->mutable_pose()->set_x_m(0.1 + 0.005 * i);
      expert.See(t, view);
      for (int k = 0; k < 10 && first_press_s < 0.0; ++k) {
        if (expert.Act(t + 0.01 * k).handle.pedal) first_press_s = t + 0.01 * k;
      }
    }
    return first_press_s;
  };
  EXPECT_EQ(run(/*moving=*/true), -1.0);
  // Still from the first view (t = 0): 2 s, then the 0.3 s reaction delay.
  EXPECT_NEAR(run(/*moving=*/false), 2.3, 0.02);
}

TEST(SimExpertTest, DrcNearAHangingFruitCorrectsLateralAndVerticalAndLeavesDepth) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm arm;
  arm.error_m = Eigen::Vector3d(0.008, 0.025, -0.006);
  expert.See(0.0, View({arm}));
  const ExpertAction action = RunUntil(expert, 0.0, 1.2);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_NEAR(action.handle.displacement.translation_m.x(), 0.008, 0.002);
  EXPECT_NEAR(action.handle.displacement.translation_m.z(), -0.006, 0.002);
  EXPECT_DOUBLE_EQ(action.handle.displacement.translation_m.y(), 0.0);
  // Past the fruit (lifting) it corrects all three axes.
  SimExpert lifting(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  arm.phase = "lift";
  lifting.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(lifting, 0.0, 1.2).handle.displacement.translation_m.y(), 0.025, 0.004);
}

TEST(SimExpertTest, DrcCountingThePolicysMotionCorrectsOnlyTheMissAtTheFruitsDepth) {
  ExpertConfig config = Noiseless();
  config.drc_counts_policy_motion = true;
  // 30 mm short in depth, 15 mm to the side; the arm heads a third of the way along a line
  // aimed at the fruit: 10 mm aside now, on the fruit at its depth.
  FakeArm arm;
  arm.error_m = Eigen::Vector3d(0.015, 0.03, 0.0);
  arm.heading_ahead_m = arm.error_m / 3.0;
  arm.executed_gripper = 1.0;  // the policy keeps the jaws open
  SimExpert counting(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  counting.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(counting, 0.0, 1.2).handle.displacement.translation_m.norm(), 0.0, 0.001);
  // The default corrects where it is heading now.
  SimExpert heading(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  heading.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(heading, 0.0, 1.2).handle.displacement.translation_m.x(), 0.010, 0.002);
  // Straight in, not closing the 15 mm: the whole miss.
  arm.heading_ahead_m = Eigen::Vector3d(0.0, 0.01, 0.0);
  SimExpert straight(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  straight.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(straight, 0.0, 1.2).handle.displacement.translation_m.x(), 0.015, 0.002);
  // Closing too slowly for the depth left (1.5 mm across per 10 mm in): 10.5 mm at depth.
  arm.heading_ahead_m = Eigen::Vector3d(0.0015, 0.01, 0.0);
  SimExpert slow(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  slow.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(slow, 0.0, 1.2).handle.displacement.translation_m.x(), 0.0105, 0.002);
  // Absolute drives the arm itself: where it is heading now, as before.
  arm.heading_ahead_m = arm.error_m / 3.0;
  SimExpert absolute(config, v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  absolute.See(0.0, View({arm}));
  EXPECT_GT(RunUntil(absolute, 0.0, 1.2).handle.displacement.translation_m.x(), 0.008);
}

TEST(SimExpertTest, CorrectsWhereTheArmIsHeadingNotWhereItIs) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  FakeArm arm;
  arm.error_m = Eigen::Vector3d(0.01, 0.0, 0.0);
  // The arm is already on its way 6 mm towards the goal: 4 mm are left to correct.
  arm.heading_ahead_m = Eigen::Vector3d(0.006, 0.0, 0.0);
  expert.See(0.0, View({arm}));
  EXPECT_NEAR(RunUntil(expert, 0.0, 4.0).handle.displacement.translation_m.x(), 0.004, 1e-4);
}

TEST(SimExpertTest, TimeAtTheCapAddsUpAcrossReGrips) {
  ExpertConfig config = Noiseless();
  config.handle_range_m = 0.02;  // re-grips every 0.2 s of hand motion, before 1 s at the cap
  SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm capped;
  capped.phase = "retreat";
  capped.error_m = Eigen::Vector3d(0.2, 0.0, 0.0);
  capped.offset_capped = true;
  expert.See(0.0, View({capped}));
  double first_absolute_t = -1.0;
  int releases = 0;
  bool was_pressed = false;
  for (double t = 0.0; t < 4.0 && first_absolute_t < 0.0; t += 0.01) {
    const ExpertAction action = expert.Act(t);
    if (was_pressed && !action.handle.pedal) ++releases;
    was_pressed = action.handle.pedal;
    if (action.handle.pedal && action.handle.method == v1::CORRECTION_METHOD_ABSOLUTE) {
      first_absolute_t = t;
    }
  }
  EXPECT_GE(releases, 3);  // several re-grips before it
  // 1 s of pressing at the cap plus the re-grips' 0.2 s each.
  EXPECT_GT(first_absolute_t, 1.3);
  EXPECT_LT(first_absolute_t, 3.0);
}

TEST(SimExpertTest, DrcStuckAtTheOffsetCapGoesOnAsAbsoluteThenBackToDrc) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm capped;
  capped.phase = "retreat";
  capped.error_m = Eigen::Vector3d(0.04, 0.0, 0.0);
  capped.offset_capped = true;
  expert.See(0.0, View({capped}));
  ExpertAction action = RunUntil(expert, 0.0, 1.25);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.method, v1::CORRECTION_METHOD_DRC);
  // At the cap from 0.3 s: at 1.3 s it lets go, re-grips for clutch_s, and presses as absolute.
  EXPECT_FALSE(RunUntil(expert, 1.26, 1.45).handle.pedal);
  action = RunUntil(expert, 1.46, 2.0);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.method, v1::CORRECTION_METHOD_ABSOLUTE);
  EXPECT_EQ(expert.load().at("a1").presses, 1);
  // Done (aligned, no failure predicted): it lets go; its next correction is drc again.
  FakeArm fixed = capped;
  fixed.failing = false;
  fixed.needs_attention = 0.5;
  fixed.offset_capped = false;
  fixed.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  expert.See(2.0, View({fixed}));
  EXPECT_FALSE(RunUntil(expert, 2.01, 3.0).handle.pedal);
  FakeArm again = fixed;
  again.failing = true;
  again.error_m = Eigen::Vector3d(0.01, 0.0, 0.0);
  expert.See(3.0, View({again}));
  action = RunUntil(expert, 3.01, 3.4);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.method, v1::CORRECTION_METHOD_DRC);
}

TEST(SimExpertTest, DrcCorrectionThatIsNotTakingGoesOnAsAbsolute) {
  // The arm heads 20 mm beside the fruit whatever the offset does (a policy that follows the
  // arm's pose, or a gripper the expert holds open while it aligns): never delivered, never
  // at the cap, so only the patience rule ends the drc press.
  ExpertConfig config = Noiseless();
  config.handle_range_m = 1.0;  // no re-grip
  SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm chasing;
  chasing.phase = "retreat";
  chasing.heading_ahead_m = Eigen::Vector3d::Zero();
  expert.See(0.0, View({chasing}));
  double first_absolute_t = -1.0;
  ExpertAction action;
  for (double t = 0.0; t < 5.0 && first_absolute_t < 0.0; t += 0.01) {
    // Every view shows the same heading error: the hand's motion never reaches the arm.
    if (t > 0.0 && static_cast<int>(std::lround(t * 100)) % 5 == 0) {
      expert.See(t, View({chasing}));
    }
    action = expert.Act(t);
    if (action.handle.pedal) {
      if (action.handle.method == v1::CORRECTION_METHOD_ABSOLUTE) first_absolute_t = t;
    }
  }
  // Pressed as drc from the reaction delay (0.3 s) for drc_patience_s, then clutch_s.
  EXPECT_NEAR(first_absolute_t, 0.3 + 3.0 + 0.2, 0.05);
  EXPECT_EQ(expert.load().at("a1").presses, 1);
  // With more patience it would still be drc.
  config.drc_patience_s = 10.0;
  SimExpert patient(config, v1::CORRECTION_METHOD_DRC, {"a1"});
  for (double t = 0.0; t < 4.0; t += 0.01) {
    if (static_cast<int>(std::lround(t * 100)) % 5 == 0) patient.See(t, View({chasing}));
    action = patient.Act(t);
  }
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.method, v1::CORRECTION_METHOD_DRC);
}

// With drc_patience_excludes_gripper, a drc press that holds a gripper it has taken (jaws shut
// on nothing, so it takes and opens them) does not run into drc_patience_s while it holds it.
TEST(SimExpertTest, DrcPatienceExcludesTimeHoldingATakenGripperOnlyWhenConfigured) {
  FakeArm shut;  // 20 mm beside the fruit, the jaws shut on nothing, never getting closer
  shut.gripper_opening = 0.05;
  shut.heading_ahead_m = Eigen::Vector3d::Zero();
  for (const bool excludes : {false, true}) {
    ExpertConfig config = Noiseless();
    config.handle_range_m = 1.0;  // no re-grip
    config.drc_patience_excludes_gripper = excludes;
    SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
    ExpertAction action;
    bool went_absolute = false;
    for (double t = 0.0; t < 5.0; t += 0.01) {
      if (static_cast<int>(std::lround(t * 100)) % 5 == 0) expert.See(t, View({shut}));
      action = expert.Act(t);
      went_absolute = went_absolute || (action.handle.pedal &&
                                        action.handle.method == v1::CORRECTION_METHOD_ABSOLUTE);
    }
    // By default it goes on as absolute after drc_patience_s (3 s from 0.3 s); with the option
    // the whole press is drc, the gripper held open.
    EXPECT_EQ(went_absolute, !excludes);
    ASSERT_TRUE(action.handle.pedal);
    EXPECT_TRUE(action.handle.has_gripper);
    EXPECT_EQ(expert.load().at("a1").presses, 1);
  }
}

// With drc_gripper_takeover_as_absolute, taking the gripper from the policy under drc (jaws
// shut on nothing) continues the correction as absolute after the clutch, the gripper held
// open; by default the correction stays drc.
TEST(SimExpertTest, DrcTakingTheGripperGoesOnAsAbsoluteOnlyWhenConfigured) {
  FakeArm shut;
  shut.gripper_opening = 0.05;
  for (const bool as_absolute : {false, true}) {
    ExpertConfig config = Noiseless();
    config.drc_gripper_takeover_as_absolute = as_absolute;
    SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
    expert.See(0.0, View({shut}));
    // Pressed at the reaction delay (0.3 s), the gripper taken on that sample, clutch_s.
    const ExpertAction action = RunUntil(expert, 0.0, 0.6);
    ASSERT_TRUE(action.handle.pedal);
    EXPECT_EQ(action.handle.method,
              as_absolute ? v1::CORRECTION_METHOD_ABSOLUTE : v1::CORRECTION_METHOD_DRC);
    EXPECT_TRUE(action.handle.has_gripper);
    EXPECT_EQ(action.handle.gripper_opening, 1.0);
    EXPECT_EQ(expert.load().at("a1").presses, 1);
  }
}

// With confirm_failing_s, a predicted failure makes the expert press only once every view has
// predicted it for that long (plus the reaction delay); a view without it starts the wait
// again. By default it presses a reaction delay after the first such view.
TEST(SimExpertTest, PressesForAPredictedFailureOnlyOnceItHasLastedConfirmFailingS) {
  // Views every 0.1 s from 0 to 3 s, failing except at `clear_at_s`; the first pressed time.
  auto first_press = [](double confirm_s, double clear_at_s) {
    ExpertConfig config = Noiseless();
    config.confirm_failing_s = confirm_s;
    SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
    FakeArm arm;
    for (int i = 0; i <= 30; ++i) {
      const double t = 0.1 * i;
      arm.failing = std::abs(t - clear_at_s) > 1e-9;
      expert.See(t, View({arm}));
      for (double a = t; a < t + 0.1 - 1e-9; a += 0.01) {
        if (expert.Act(a).handle.pedal) return a;
      }
    }
    return -1.0;
  };
  EXPECT_NEAR(first_press(0.0, -1.0), 0.3, 0.011);
  EXPECT_NEAR(first_press(1.0, -1.0), 1.3, 0.011);
  // Cleared on the view at 0.8 s: the spell starts again at 0.9 s.
  EXPECT_NEAR(first_press(1.0, 0.8), 2.2, 0.011);
  ExpertConfig bad = Noiseless();
  bad.confirm_failing_s = -0.1;
  EXPECT_NE(bad.Validate().message().find("confirm_failing_s"), std::string::npos);
}

// Jaws the policy left partly closed, narrower than any fruit (0.55 of the stroke, 11 mm) but
// above the default jaws_shut_below (0.5): only with the narrowest fruit's 0.8 does the expert
// see them as shut on nothing and open them, whatever the method.
TEST(SimExpertTest, OpensJawsNarrowerThanJawsShutBelow) {
  FakeArm half_closed;
  half_closed.gripper_opening = 0.55;
  half_closed.executed_gripper = 0.55;
  for (const v1::CorrectionMethod method :
       {v1::CORRECTION_METHOD_DRC, v1::CORRECTION_METHOD_ABSOLUTE}) {
    for (const double shut_below : {0.5, 0.8}) {
      ExpertConfig config = Noiseless();
      config.jaws_shut_below = shut_below;
      SimExpert expert(config, method, {"a1"});
      expert.See(0.0, View({half_closed}));
      const ExpertAction action = RunUntil(expert, 0.0, 0.5);
      ASSERT_TRUE(action.handle.pedal);
      EXPECT_EQ(action.handle.has_gripper, shut_below > 0.55) << shut_below;
      if (action.handle.has_gripper) {
        EXPECT_EQ(action.handle.gripper_opening, 1.0);
      }
    }
  }
}

TEST(SimExpertTest, HoldsTheJawsOpenWhenThePolicyClosesThemBeforeTheFruit) {
  for (const v1::CorrectionMethod method :
       {v1::CORRECTION_METHOD_DRC, v1::CORRECTION_METHOD_ABSOLUTE}) {
    SimExpert expert(Noiseless(), method, {"a1"});
    FakeArm closing;  // 20 mm to the side, failing, the jaws still open but commanded shut
    closing.gripper_opening = 0.8;
    closing.executed_gripper = 0.0;
    expert.See(0.0, View({closing}));
    const ExpertAction action = RunUntil(expert, 0.0, 0.5);
    ASSERT_TRUE(action.handle.pedal);
    EXPECT_TRUE(action.handle.has_gripper);
    EXPECT_EQ(action.handle.gripper_opening, 1.0);
  }
  // Closing where the grasp will hold is the policy's business.
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm lateral;
  lateral.executed_gripper = 1.0;
  expert.See(0.0, View({lateral}));
  EXPECT_FALSE(RunUntil(expert, 0.0, 0.5).handle.has_gripper);
}

TEST(SimExpertTest, DrcLeavesOpenJawsToThePolicy) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm arm;
  arm.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  expert.See(0.0, View({arm}));
  const ExpertAction action = RunUntil(expert, 0.0, 0.5);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_FALSE(action.handle.has_gripper);
}

TEST(SimExpertTest, DrcOpensJawsClosedOnNothingGraspsAndHoldsUntilThePhaseIsOver) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1"});
  FakeArm closed;
  closed.gripper_opening = 0.05;
  expert.See(0.0, View({closed}));
  // The policy closed the jaws before reaching the fruit: the expert opens them.
  ExpertAction action = RunUntil(expert, 0.0, 0.5);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_TRUE(action.handle.has_gripper);
  EXPECT_EQ(action.handle.gripper_opening, 1.0);
  // Open (as commanded) and aligned: it closes them itself and keeps the pedal down until the
  // grasp has held (a missed one it would see and retry).
  FakeArm aligned;
  aligned.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  aligned.failing = false;
  aligned.needs_attention = 0.5;
  expert.See(1.0, View({aligned}));
  action = RunUntil(expert, 0.51, 2.0);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.method, v1::CORRECTION_METHOD_DRC);
  EXPECT_EQ(action.handle.gripper_opening, 0.0);
  // Grasped but still hooked (phase lift): it finishes the pick before handing back.
  FakeArm lifted = aligned;
  lifted.phase = "lift";
  lifted.gripper_opening = 0.6;
  expert.See(2.0, View({lifted}));
  EXPECT_TRUE(RunUntil(expert, 2.01, 2.39).handle.pedal);
  // Off the hook (phase retreat): lets go after the settle time (seen at 2.7, + 0.5 s), inside
  // drc_patience_s (3 s of pedal from 0.3 s), so the whole correction stays drc. (Had it let
  // go in lift, seen at 2.3, the pedal would be up from 2.8.)
  FakeArm unhooked = lifted;
  unhooked.phase = "retreat";
  expert.See(2.4, View({unhooked}));
  EXPECT_TRUE(RunUntil(expert, 2.40, 3.15).handle.pedal);
  EXPECT_FALSE(RunUntil(expert, 3.16, 3.25).handle.pedal);
  EXPECT_EQ(expert.load().at("a1").presses, 1);
  EXPECT_NEAR(expert.load().at("a1").pressed_s_by_phase.at("grasp"), 2.0 - 0.3, 0.05);
  EXPECT_NEAR(expert.load().at("a1").pressed_s_by_phase.at("lift"), 0.4, 0.06);
}

TEST(SimExpertTest, AbsoluteGraspsItselfAndHoldsUntilThePhaseIsOver) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  expert.See(0.0, View({FakeArm()}));
  RunUntil(expert, 0.0, 1.0);
  FakeArm aligned;
  aligned.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  aligned.failing = false;
  expert.See(1.0, View({aligned}));
  ExpertAction action = RunUntil(expert, 1.01, 3.0);
  // Aligned but the grasp phase is not over: it closes the gripper and keeps holding.
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_TRUE(action.handle.has_gripper);
  EXPECT_EQ(action.handle.gripper_opening, 0.0);
  FakeArm lifted = aligned;
  lifted.phase = "lift";
  lifted.error_m = Eigen::Vector3d(0.0, 0.0, 0.02);
  expert.See(3.0, View({lifted}));
  // Grasped but still on its hook: it lifts it off before handing back.
  EXPECT_TRUE(RunUntil(expert, 3.01, 5.0).handle.pedal);
  FakeArm unhooked = lifted;
  unhooked.phase = "retreat";
  expert.See(5.0, View({unhooked}));
  // Past the phase and not failing: lets go after the settle time (seen at 5.3, + 0.5 s).
  EXPECT_TRUE(RunUntil(expert, 5.01, 5.75).handle.pedal);
  EXPECT_FALSE(RunUntil(expert, 5.76, 5.85).handle.pedal);
}

TEST(SimExpertTest, AbsoluteDoesNotLetGoWhileFailing) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
  FakeArm arm;
  arm.phase = "retreat";
  arm.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  expert.See(0.0, View({arm}));
  EXPECT_TRUE(RunUntil(expert, 0.0, 5.0).handle.pedal);
  arm.failing = false;
  arm.needs_attention = 0.5;
  expert.See(5.0, View({arm}));
  EXPECT_FALSE(RunUntil(expert, 5.01, 6.0).handle.pedal);
}

TEST(SimExpertTest, TeleopDemonstratesWithTheGripperPhaseByPhase) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_TELEOP, {"a1"});
  FakeArm approach;
  approach.phase = "approach";
  approach.failing = false;
  approach.needs_attention = 0.0;
  approach.error_m = Eigen::Vector3d(0.0, 0.04, 0.0);
  expert.See(0.0, View({approach}));
  ExpertAction action = RunUntil(expert, 0.0, 0.5);
  ASSERT_TRUE(action.handle.pedal);
  EXPECT_TRUE(action.handle.has_gripper);
  EXPECT_EQ(action.handle.gripper_opening, 1.0);
  FakeArm grasp = approach;
  grasp.phase = "grasp";
  grasp.error_m = Eigen::Vector3d(0.001, 0.0, 0.0);
  expert.See(1.0, View({grasp}));
  action = RunUntil(expert, 0.51, 1.5);
  EXPECT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.gripper_opening, 0.0);
  FakeArm place = grasp;
  place.phase = "place";
  expert.See(2.0, View({place}));
  action = RunUntil(expert, 1.51, 2.5);
  EXPECT_TRUE(action.handle.pedal);
  EXPECT_EQ(action.handle.gripper_opening, 1.0);
  FakeArm done = place;
  done.phase = "done";
  expert.See(3.0, View({done}));
  EXPECT_FALSE(RunUntil(expert, 2.51, 3.5).handle.pedal);
}

TEST(SimExpertTest, LetsGoBetweenEpisodesBeforePressingAgain) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_TELEOP, {"a1"});
  expert.See(0.0, View({FakeArm()}));
  ASSERT_TRUE(RunUntil(expert, 0.0, 1.0).handle.pedal);
  FakeArm next;
  next.episode_id = "a1-ep-2";
  expert.See(1.0, View({next}));
  // Still the old episode in its eyes until 1.3; then one released sample, then a new press.
  EXPECT_TRUE(RunUntil(expert, 1.01, 1.29).handle.pedal);
  EXPECT_FALSE(expert.Act(1.30).handle.pedal);
  EXPECT_TRUE(expert.Act(1.31).handle.pedal);
}

TEST(SimExpertTest, ReGripsWhenTheHandleRangeIsUsedUp) {
  ExpertConfig config = Noiseless();
  config.handle_range_m = 0.02;
  config.clutch_s = 0.2;
  SimExpert expert(config, v1::CORRECTION_METHOD_TELEOP, {"a1"});
  FakeArm far;
  far.phase = "place";
  far.error_m = Eigen::Vector3d(0.1, 0.0, 0.0);
  expert.See(0.0, View({far}));
  bool released = false;
  bool pressed_again = false;
  for (double t = 0.0; t < 1.5; t += 0.01) {
    const ExpertAction action = expert.Act(t);
    EXPECT_LE(action.handle.displacement.translation_m.norm(), 0.02 + 0.001 + 1e-9);
    if (t > 0.35 && !action.handle.pedal) released = true;
    if (released && action.handle.pedal) pressed_again = true;
  }
  EXPECT_TRUE(released);
  EXPECT_TRUE(pressed_again);
  EXPECT_EQ(expert.load().at("a1").presses, 1);
}

// With regrip_by_indexing the hand re-grips a used-up handle with the indexing button and keeps
// the pedal down (under drc and absolute), so the arm holds the correction; the displacement it
// sends restarts at zero after each re-grip. In teleop it still lets go of the pedal.
TEST(SimExpertTest, ReGripsWithTheIndexingButtonOnlyWhenConfiguredAndNotInTeleop) {
  for (const v1::CorrectionMethod method :
       {v1::CORRECTION_METHOD_ABSOLUTE, v1::CORRECTION_METHOD_DRC, v1::CORRECTION_METHOD_TELEOP}) {
    SCOPED_TRACE(v1::CorrectionMethod_Name(method));
    ExpertConfig config = Noiseless();
    config.handle_range_m = 0.02;
    config.clutch_s = 0.2;
    config.regrip_by_indexing = true;
    SimExpert expert(config, method, {"a1"});
    FakeArm far;
    far.phase = "place";
    far.error_m = Eigen::Vector3d(0.1, 0.0, 0.0);
    expert.See(0.0, View({far}));
    bool released_after_press = false;
    bool pressed = false;
    int indexing_samples = 0;
    double max_sent_m = 0.0;
    for (double t = 0.0; t < 1.0; t += 0.01) {
      const ExpertAction action = expert.Act(t);
      pressed = pressed || action.handle.pedal;
      if (pressed && !action.handle.pedal) released_after_press = true;
      if (action.handle.indexing) {
        ++indexing_samples;
        EXPECT_TRUE(action.handle.pedal);
        EXPECT_TRUE(action.handle.displacement.translation_m.isZero());
      }
      max_sent_m = std::max(max_sent_m, action.handle.displacement.translation_m.norm());
    }
    EXPECT_LE(max_sent_m, 0.02 + 0.001 + 1e-9);
    EXPECT_EQ(expert.load().at("a1").presses, 1);
    if (method == v1::CORRECTION_METHOD_TELEOP) {
      EXPECT_TRUE(released_after_press);
      EXPECT_EQ(indexing_samples, 0);
    } else {
      EXPECT_FALSE(released_after_press);
      // At least one re-grip of clutch_s (20 samples) within the second.
      EXPECT_GE(indexing_samples, 20);
    }
  }
}

// Absolute past its phase with the arm's next target far off (carrying a fruit to the box):
// the hand drives at full speed and uses up the handle's range (0.45 s) before settle_s (0.5 s).
// By default each re-grip starts the settle clock anew, so it never lets go; with
// regrip_keeps_settle the correction that stayed done through the re-grip is let go of.
TEST(SimExpertTest, ReGripKeepsTheSettleClockOnlyWhenConfigured) {
  for (const bool keeps : {false, true}) {
    SCOPED_TRACE(keeps ? "regrip_keeps_settle" : "default");
    ExpertConfig config = Noiseless();
    config.regrip_keeps_settle = keeps;
    SimExpert expert(config, v1::CORRECTION_METHOD_ABSOLUTE, {"a1"});
    expert.See(0.0, View({FakeArm()}));
    ASSERT_TRUE(RunUntil(expert, 0.0, 1.0).handle.pedal);
    FakeArm carrying;
    carrying.phase = "retreat";
    carrying.failing = false;
    carrying.needs_attention = 0.5;
    carrying.error_m = Eigen::Vector3d(0.3, 0.0, 0.0);
    expert.See(1.0, View({carrying}));
    bool pressed_late = false;
    for (double t = 1.01; t <= 4.0; t += 0.01) {
      if (expert.Act(t).handle.pedal && t > 2.5) pressed_late = true;
    }
    EXPECT_EQ(pressed_late, !keeps);
    EXPECT_EQ(expert.load().at("a1").presses, 1);
  }
}

TEST(SimExpertTest, IgnoresArmsWithoutARunningEpisode) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {});
  FakeArm idle;
  idle.episode_id = "";
  FakeArm done;
  done.arm_id = "a2";
  done.phase = "done";
  expert.See(0.0, View({idle, done}));
  EXPECT_FALSE(RunUntil(expert, 0.0, 2.0).handle.pedal);
}

TEST(SimExpertTest, AttendsTheArmThatNeedsItMostAndPaysToSwitch) {
  SimExpert expert(Noiseless(), v1::CORRECTION_METHOD_DRC, {"a1", "a2"});
  FakeArm a1;
  a1.failing = false;
  a1.needs_attention = 0.1;
  FakeArm a2;
  a2.arm_id = "a2";
  a2.episode_id = "a2-ep-1";
  expert.See(0.0, View({a1, a2}));
  ExpertAction action = RunUntil(expert, 0.0, 0.5);
  EXPECT_EQ(action.arm_id, "a2");
  EXPECT_TRUE(action.handle.pedal);
  // a2 is fixed and a1 now fails.
  FakeArm a2_fixed = a2;
  a2_fixed.failing = false;
  a2_fixed.needs_attention = 0.5;
  a2_fixed.error_m = Eigen::Vector3d(0.001, 0, 0);
  FakeArm a1_failing = a1;
  a1_failing.failing = true;
  a1_failing.needs_attention = 0.9;
  RunUntil(expert, 0.51, 0.99);
  expert.See(1.0, View({a1_failing, a2_fixed}));
  // Its 20 mm correction of a2 is delivered at 1.06 s (20 mm e^(-2.5 t) from 0.3 s, within
  // 3 mm), so it lets go at 1.56, turns to a1 (1 s) and presses at 2.56.
  action = RunUntil(expert, 1.0, 1.6);
  EXPECT_FALSE(action.handle.pedal);
  action = RunUntil(expert, 1.61, 2.5);
  EXPECT_EQ(action.arm_id, "a1");
  EXPECT_FALSE(action.handle.pedal);
  action = RunUntil(expert, 2.51, 2.7);
  EXPECT_EQ(action.arm_id, "a1");
  EXPECT_TRUE(action.handle.pedal);
  EXPECT_GT(expert.switching_s(), 0.9);
  // a1 waited from when it failed (1.0, latest view) until the press.
  EXPECT_NEAR(expert.load().at("a1").waiting_s, 1.56, 0.05);
}

TEST(SimExpertTest, SameSeedSameActionsDifferentSeedDifferentNoise) {
  auto run = [](uint64_t seed) {
    ExpertConfig config;
    config.seed = seed;
    SimExpert expert(config, v1::CORRECTION_METHOD_DRC, {"a1"});
    std::vector<double> xs;
    for (int i = 0; i < 200; ++i) {
      const double t = i * 0.01;
      if (i % 5 == 0) expert.See(t, View({FakeArm()}));
      xs.push_back(expert.Act(t).handle.displacement.translation_m.x());
    }
    return xs;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(SimExpertTest, ConfigValidation) {
  EXPECT_TRUE(ExpertConfig().Validate().ok());
  ExpertConfig bad;
  bad.max_hand_speed_mps = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = ExpertConfig();
  bad.reaction_delay_s = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = ExpertConfig();
  bad.drc_patience_s = 0.0;
  EXPECT_NE(bad.Validate().message().find("drc_patience_s"), std::string::npos);
  for (const double jaws : {0.0, 1.5}) {
    bad = ExpertConfig();
    bad.jaws_shut_below = jaws;
    EXPECT_NE(bad.Validate().message().find("jaws_shut_below"), std::string::npos) << jaws;
  }
}

}  // namespace
}  // namespace drc::console
