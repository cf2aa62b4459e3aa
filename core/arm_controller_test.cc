#include "core/arm_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace drc::core {
namespace {

constexpr int64_t kPeriodNs = 100'000'000;

// A policy that asks for a slow line along x, so every step has a known target.
ActionChunk LineChunk(int64_t first_step) {
  ActionChunk chunk;
  chunk.first_step = first_step;
  chunk.length = 16;
  for (int i = 0; i < 16; ++i) {
    chunk.actions[i].pose.translation_m = Eigen::Vector3d(0.001 * (first_step + i), 0.0, 0.2);
    chunk.actions[i].gripper_opening = 1.0;
  }
  return chunk;
}

class ArmControllerTest : public ::testing::Test {
 protected:
  ArmControllerTest() : controller_(Config()) {
    GripperAction start;
    start.pose.translation_m = Eigen::Vector3d(0.0, 0.0, 0.2);
    EXPECT_TRUE(controller_.StartEpisode(start, 0).ok());
  }

  static ControllerConfig Config() {
    ControllerConfig config;
    config.initial_params.decay_rate = 0.1;
    return config;
  }

  // Runs one step at step * period, feeding chunks whenever the executor asks.
  ControlStep Run() {
    const int64_t step = controller_.step_index();
    if (controller_.chunks().WantsRequest()) {
      controller_.chunks().MarkRequested();
      EXPECT_TRUE(controller_.chunks().Offer(LineChunk(step)).ok());
    }
    now_ns_ = step * kPeriodNs;
    return controller_.Step(now_ns_);
  }

  void Send(bool pedal, double dy_m, CorrectionMethod method = CorrectionMethod::kDrc) {
    OperatorSample sample;
    sample.input_seq = ++seq_;
    sample.pedal = pedal;
    sample.handle_displacement.translation_m = Eigen::Vector3d(0.0, dy_m, 0.0);
    sample.method = method;
    EXPECT_FALSE(
        IsRejected(controller_.OnOperatorSample(sample, controller_.step_index() * kPeriodNs)));
  }

  ArmController controller_;
  uint64_t seq_ = 0;
  int64_t now_ns_ = 0;
};

TEST_F(ArmControllerTest, PolicyDrivesWhenNobodyTouches) {
  for (int i = 0; i < 30; ++i) {
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kAutonomous);
    EXPECT_TRUE(step.policy_action_valid);
    EXPECT_NEAR(step.executed.pose.translation_m.x(), 0.001 * i, 1e-12);
    EXPECT_FALSE(step.pedal_held);
  }
  EXPECT_EQ(controller_.interventions().intervention_steps(), 0);
}

TEST_F(ArmControllerTest, DrcShiftsExecutedTargetsAndDecaysAfterRelease) {
  for (int i = 0; i < 5; ++i) Run();
  // Press and move 2 cm to the left over four steps (each step within the speed limit).
  for (int i = 1; i <= 4; ++i) {
    Send(true, 0.005 * i);
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kCorrecting);
    EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.005 * i, 1e-12);
  }
  const int64_t t_drc = controller_.step_index() - 1;
  Send(false, 0.0);
  for (int i = 0; i < 30; ++i) {
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kAutonomous);
    const double s = std::pow(0.9, step.step - t_drc);
    EXPECT_NEAR(step.decay_factor, s, 1e-12);
    EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.02 * s, 1e-12);
    // The policy's own motion goes on underneath.
    EXPECT_NEAR(step.executed.pose.translation_m.x(), 0.001 * step.step, 1e-12);
  }
  EXPECT_EQ(controller_.interventions().intervention_steps(), 4);
  EXPECT_EQ(controller_.interventions().steps(), 39);
}

// An operator who re-grips the handle quicker than a control period (or whose release and next
// press the network delivers together) keeps the correction made: the step after both starts a
// new press from the offset, where reading the new press's displacement (zero) as the old
// one's would take the arm back by the whole correction.
TEST_F(ArmControllerTest, AReleaseAndPressBetweenTwoStepsStartANewPress) {
  for (int i = 0; i < 5; ++i) Run();
  for (int i = 1; i <= 4; ++i) {
    Send(true, 0.005 * i);
    Run();
  }
  Send(false, 0.0);
  Send(true, 0.0);  // the handle back at its clutch origin, the pedal down again
  const ControlStep repressed = Run();
  EXPECT_TRUE(repressed.pedal_held);
  EXPECT_NEAR(repressed.offset.translation_m.y(), 0.02 * 0.9, 1e-12);
  EXPECT_NEAR(repressed.executed.pose.translation_m.y(), 0.02 * 0.9, 1e-12);
  Send(true, 0.005);
  EXPECT_NEAR(Run().executed.pose.translation_m.y(), 0.02 * 0.9 + 0.005, 1e-12);
  // Held samples alone, however many arrive between steps, are one press.
  Send(true, 0.006);
  Send(true, 0.007);
  EXPECT_NEAR(Run().executed.pose.translation_m.y(), 0.02 * 0.9 + 0.007, 1e-12);
  EXPECT_EQ(controller_.interventions().intervention_steps(), 7);
}

// A re-grip with the indexing button quicker than a control period still holds the correction
// for a step: the displacement that restarts at zero after it is not read as the old clutch's.
TEST_F(ArmControllerTest, AnIndexingReGripBetweenTwoStepsKeepsTheCorrection) {
  for (int i = 0; i < 5; ++i) Run();
  for (int i = 1; i <= 4; ++i) {
    Send(true, 0.005 * i);
    Run();
  }
  OperatorSample regrip;
  regrip.input_seq = ++seq_;
  regrip.pedal = true;
  regrip.indexing = true;
  ASSERT_FALSE(IsRejected(controller_.OnOperatorSample(regrip, now_ns_)));
  Send(true, 0.0);  // let go of the button: the new clutch starts at zero
  const ControlStep held = Run();
  EXPECT_TRUE(held.pedal_held);
  EXPECT_NEAR(held.offset.translation_m.y(), 0.02, 1e-12);  // no decay: the pedal is down
  EXPECT_NEAR(held.executed.pose.translation_m.y(), 0.02, 1e-12);
  Send(true, 0.005);
  EXPECT_NEAR(Run().executed.pose.translation_m.y(), 0.025, 1e-12);
  EXPECT_EQ(controller_.interventions().intervention_steps(), 6);
}

// The start pose is the reference every later target is limited against: one that names no
// pose (a backend's bad reading) is refused and changes nothing; a slightly off-unit rotation
// and an opening past 1 are brought into range.
TEST_F(ArmControllerTest, AnEpisodeStartsOnlyFromAPose) {
  const GripperAction before = controller_.last_executed();
  GripperAction nan;
  nan.pose.translation_m.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(controller_.StartEpisode(nan, now_ns_).code(), absl::StatusCode::kInvalidArgument);
  GripperAction zero;
  zero.pose.rotation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_EQ(controller_.StartEpisode(zero, now_ns_).code(), absl::StatusCode::kInvalidArgument);
  GripperAction huge;
  huge.pose.rotation = Eigen::Quaterniond(1e300, 1e300, 0, 0);  // its norm overflows
  EXPECT_EQ(controller_.StartEpisode(huge, now_ns_).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(controller_.last_executed().pose.translation_m, before.pose.translation_m);

  GripperAction rough;
  rough.pose.translation_m = Eigen::Vector3d(0.0, 0.0, 0.2);
  rough.pose.rotation = Eigen::Quaterniond(2, 0, 0, 0);
  rough.gripper_opening = 1.5;
  ASSERT_TRUE(controller_.StartEpisode(rough, now_ns_).ok());
  EXPECT_DOUBLE_EQ(controller_.last_executed().pose.rotation.norm(), 1.0);
  EXPECT_DOUBLE_EQ(controller_.last_executed().gripper_opening, 1.0);
}

// A pedal held through the end of one episode and the start of the next carries the old
// handle displacement: it must not move the new episode until released and pressed again.
TEST_F(ArmControllerTest, APedalHeldAcrossAnEpisodeStartWaitsForARelease) {
  Send(true, 0.03);
  EXPECT_EQ(Run().mode, ArmMode::kCorrecting);
  GripperAction start;
  start.pose.translation_m = Eigen::Vector3d(0.0, 0.0, 0.2);
  ASSERT_TRUE(controller_.StartEpisode(start, now_ns_).ok());
  for (int i = 0; i < 5; ++i) {
    Send(true, 0.03);
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kAutonomous) << i;
    EXPECT_FALSE(step.pedal_held);
    EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.0, 1e-12) << i;
  }
  Send(false, 0.0);
  Run();
  Send(true, 0.005);  // a fresh press, from the handle's new origin
  const ControlStep pressed = Run();
  EXPECT_EQ(pressed.mode, ArmMode::kCorrecting);
  EXPECT_NEAR(pressed.executed.pose.translation_m.y(), 0.005, 1e-12);
  EXPECT_EQ(controller_.interventions().intervention_steps(), 1);
}

TEST_F(ArmControllerTest, StaleInputIsReleasedAfterTheTimeout) {
  Run();
  Send(true, 0.01);
  EXPECT_TRUE(Run().pedal_held);  // fed at step 1, now = step 1
  // No more messages: at step 2 the sample is exactly 100 ms old (fresh), at step 3 it is stale.
  EXPECT_TRUE(Run().pedal_held);
  const ControlStep stale = Run();
  EXPECT_FALSE(stale.pedal_held);
  EXPECT_EQ(stale.mode, ArmMode::kAutonomous);
  EXPECT_LT(stale.decay_factor, 1.0);  // DRC decays instead of holding the stale command
}

TEST_F(ArmControllerTest, AbsoluteStaleInputHoldsThePose) {
  Run();
  Send(true, 0.0, CorrectionMethod::kAbsolute);
  const ControlStep held = Run();
  EXPECT_TRUE(held.pedal_held);
  Run();
  const ControlStep stale = Run();
  EXPECT_FALSE(stale.pedal_held);
}

TEST_F(ArmControllerTest, NoTargetJumpAcrossPressAndRelease) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.002, 0.002);
  double dy = 0.0;
  GripperAction previous = controller_.last_executed();
  for (int i = 0; i < 400; ++i) {
    const bool pedal = (i / 20) % 2 == 1;
    if (pedal) {
      dy += u(rng);
    } else {
      dy = 0.0;
    }
    Send(pedal, dy);
    const ControlStep step = Run();
    // Policy step is 1 mm, handle steps at most 2 mm plus at most one decay step of ≤5 mm.
    const double jump = (step.executed.pose.translation_m - previous.pose.translation_m).norm();
    ASSERT_LT(jump, 0.001 + 0.002 * 20 * 0.1 + 0.005 + 1e-9) << i;
    previous = step.executed;
  }
}

TEST_F(ArmControllerTest, HugeInputCannotExceedTheLimits) {
  Run();
  OperatorSample sample;
  sample.input_seq = ++seq_;
  sample.pedal = true;
  sample.handle_displacement.translation_m =
      Eigen::Vector3d(0.6, 0.6, 0.0);  // within the handle's reach
  controller_.OnOperatorSample(sample, kPeriodNs);
  const GripperAction before = controller_.last_executed();
  const ControlStep step = Run();
  EXPECT_TRUE(step.safety.offset_translation_clamped);
  EXPECT_LE((step.executed.pose.translation_m - before.pose.translation_m).norm(), 0.025 + 1e-12);
}

TEST_F(ArmControllerTest, NonFiniteInputIsRejectedAndChangesNothing) {
  Run();
  OperatorSample sample;
  sample.input_seq = ++seq_;
  sample.pedal = true;
  sample.handle_displacement.translation_m.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(controller_.OnOperatorSample(sample, kPeriodNs), InputVerdict::kRejectedNonFinite);
  EXPECT_FALSE(Run().pedal_held);
}

TEST_F(ArmControllerTest, HoldIgnoresPolicyAndPedalUntilResume) {
  for (int i = 0; i < 3; ++i) Run();
  ASSERT_TRUE(controller_.ApplyModeEvent(ModeEvent::kHold).ok());
  const GripperAction held_at = controller_.last_executed();
  for (int i = 0; i < 10; ++i) {
    Send(true, 0.02);
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kHold);
    EXPECT_FALSE(step.pedal_held);
    EXPECT_EQ(step.executed.pose.translation_m, held_at.pose.translation_m);
  }
  Send(false, 0.0);
  ASSERT_TRUE(controller_.ApplyModeEvent(ModeEvent::kResume).ok());
  EXPECT_EQ(Run().mode, ArmMode::kAutonomous);
}

TEST_F(ArmControllerTest, EStopLatchesAcrossEpisodes) {
  ASSERT_TRUE(controller_.ApplyModeEvent(ModeEvent::kEStop).ok());
  ASSERT_TRUE(controller_.StartEpisode(GripperAction{}, 0).ok());
  EXPECT_EQ(controller_.mode(), ArmMode::kEStop);
  EXPECT_FALSE(controller_.ApplyModeEvent(ModeEvent::kResume).ok());
}

TEST_F(ArmControllerTest, TeleopMethodDrivesWithoutPolicy) {
  Send(false, 0.0, CorrectionMethod::kTeleop);
  EXPECT_EQ(controller_.mode(), ArmMode::kTeleop);
  for (int i = 1; i <= 4; ++i) {
    Send(true, 0.005 * i, CorrectionMethod::kTeleop);
    const ControlStep step = Run();
    EXPECT_EQ(step.mode, ArmMode::kTeleop);
    EXPECT_FALSE(step.policy_action_valid);
    EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.005 * i, 1e-12);
    EXPECT_NEAR(step.executed.pose.translation_m.x(), 0.0, 1e-12);  // the policy's line is ignored
  }
  Send(false, 0.0, CorrectionMethod::kTeleop);
  const ControlStep released = Run();
  EXPECT_NEAR(released.executed.pose.translation_m.y(), 0.02, 1e-12);  // holds where it was left
  EXPECT_EQ(controller_.interventions().intervention_steps(), 4);
}

TEST_F(ArmControllerTest, ReleasePedalOnLinkLoss) {
  Run();
  Send(true, 0.01);
  EXPECT_TRUE(Run().pedal_held);
  controller_.ReleasePedal();
  EXPECT_FALSE(Run().pedal_held);
}

TEST_F(ArmControllerTest, SetParamsWaitsForPedalUpAndValidates) {
  Run();
  Send(true, 0.01);
  Run();
  EXPECT_FALSE(*controller_.SetParams({CorrectionMethod::kAbsolute, 0.2, 1.0}));
  EXPECT_EQ(controller_.params().method, CorrectionMethod::kDrc);
  Send(false, 0.0);
  Run();
  EXPECT_TRUE(*controller_.SetParams({CorrectionMethod::kAbsolute, 0.2, 1.0}));
  EXPECT_EQ(controller_.params().method, CorrectionMethod::kAbsolute);
  EXPECT_DOUBLE_EQ(controller_.params().decay_rate, 0.2);
  EXPECT_EQ(controller_.SetParams({CorrectionMethod::kDrc, 1.5, 1.0}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Regression: before the first chunk (or with no policy at all) a held DRC offset was applied on
// top of the already-corrected executed target every step, so the arm drifted by the offset per
// step instead of standing shifted by it, and kept drifting after release.
TEST(ArmControllerNoChunkTest, DrcWithoutAnyChunkShiftsOnceAndDecaysBack) {
  ControllerConfig config;
  config.initial_params.decay_rate = 0.1;
  ArmController controller(config);
  GripperAction start;
  start.pose.translation_m = Eigen::Vector3d(0.0, 0.0, 0.2);
  ASSERT_TRUE(controller.StartEpisode(start, 0).ok());
  uint64_t seq = 0;
  auto send = [&](bool pedal, double dy) {
    OperatorSample sample;
    sample.input_seq = ++seq;
    sample.pedal = pedal;
    sample.handle_displacement.translation_m = Eigen::Vector3d(0.0, dy, 0.0);
    controller.OnOperatorSample(sample, controller.step_index() * kPeriodNs);
  };
  ControlStep step;
  for (int i = 0; i < 10; ++i) {
    send(true, 0.015);
    step = controller.Step(controller.step_index() * kPeriodNs);
    EXPECT_FALSE(step.policy_action_valid);
  }
  EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.015, 1e-12);
  send(false, 0.0);
  for (int i = 0; i < 60; ++i) step = controller.Step(controller.step_index() * kPeriodNs);
  EXPECT_NEAR(step.executed.pose.translation_m.y(), 0.015 * std::pow(0.9, 60), 1e-9);
  EXPECT_NEAR(step.executed.pose.translation_m.z(), 0.2, 1e-12);
}

TEST(ControllerConfigTest, ValidationNamesTheProblem) {
  ControllerConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.initial_params.decay_rate = 1.0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = ControllerConfig{};
  config.period_s = 0.0;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace drc::core
