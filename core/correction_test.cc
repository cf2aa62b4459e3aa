#include "core/correction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/intervention.h"

namespace drc::core {
namespace {

GripperAction PolicyAt(double x) {
  GripperAction a;
  a.pose.translation_m = Eigen::Vector3d(x, 0.0, 0.2);
  a.gripper_opening = 0.8;
  return a;
}

HandleSample Held(const Offset& displacement) {
  HandleSample h;
  h.pedal = true;
  h.handle_displacement = displacement;
  return h;
}

Offset Translation(double x, double y, double z) {
  return Offset{Eigen::Vector3d(x, y, z), Eigen::Vector3d::Zero()};
}

class CorrectionTest : public ::testing::Test {
 protected:
  SafetyLimiter limiter_{SafetyLimits{}};
  CorrectionLaw law_{limiter_};
  CorrectionParams drc_{CorrectionMethod::kDrc, 0.1, 1.0};
};

TEST_F(CorrectionTest, WithoutInputThePolicyPassesThrough) {
  const CorrectionOutput out = law_.Step(0, PolicyAt(0.1), HandleSample{}, PolicyAt(0.1), drc_);
  EXPECT_DOUBLE_EQ(out.target.pose.translation_m.x(), 0.1);
  EXPECT_TRUE(out.offset.IsZero());
  EXPECT_FALSE(out.pedal_held);
}

TEST_F(CorrectionTest, DrcOffsetFollowsHandleWhileHeld) {
  const Offset d = Translation(0.0, 0.02, 0.0);
  const CorrectionOutput out = law_.Step(0, PolicyAt(0.1), Held(d), PolicyAt(0.1), drc_);
  EXPECT_NEAR(out.target.pose.translation_m.y(), 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(out.decay_factor, 1.0);
  EXPECT_TRUE(out.pedal_held);
  // The offset is added to whatever the policy asks next.
  const CorrectionOutput next = law_.Step(1, PolicyAt(0.15), Held(d), PolicyAt(0.1), drc_);
  EXPECT_NEAR(next.target.pose.translation_m.x(), 0.15, 1e-12);
  EXPECT_NEAR(next.target.pose.translation_m.y(), 0.02, 1e-12);
}

TEST_F(CorrectionTest, DrcDecaysAsTheLawSaysAfterRelease) {
  const Offset d = Translation(0.03, 0.0, 0.0);
  law_.Step(0, PolicyAt(0.0), Held(d), PolicyAt(0.0), drc_);
  law_.Step(1, PolicyAt(0.0), Held(d), PolicyAt(0.0), drc_);  // t_DRC = 1
  for (int t = 2; t < 40; ++t) {
    const CorrectionOutput out = law_.Step(t, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), drc_);
    const double s = std::pow(0.9, t - 1);
    EXPECT_NEAR(out.decay_factor, s, 1e-12) << t;
    EXPECT_NEAR(out.offset.translation_m.x(), 0.03 * s, 1e-12) << t;
    EXPECT_NEAR(out.target.pose.translation_m.x(), 0.03 * s, 1e-12) << t;
    EXPECT_FALSE(out.pedal_held);
  }
}

TEST_F(CorrectionTest, MotionScaleMultipliesTheHandle) {
  CorrectionParams scaled = drc_;
  scaled.motion_scale = 0.5;
  const CorrectionOutput out =
      law_.Step(0, PolicyAt(0.0), Held(Translation(0.04, 0, 0)), PolicyAt(0.0), scaled);
  EXPECT_NEAR(out.offset.translation_m.x(), 0.02, 1e-12);
}

TEST_F(CorrectionTest, OffsetIsCappedAndTheCapPersistsThroughDecay) {
  law_.Step(0, PolicyAt(0.0), Held(Translation(0.5, 0, 0)), PolicyAt(0.0), drc_);
  const CorrectionOutput out = law_.Step(1, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), drc_);
  EXPECT_NEAR(out.offset.translation_m.x(), 0.05 * 0.9, 1e-12);
}

TEST_F(CorrectionTest, RotationDecaysAlongTheGeodesicKeepingTheAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
  Offset d{Eigen::Vector3d::Zero(), 0.3 * axis};
  law_.Step(0, PolicyAt(0.0), Held(d), PolicyAt(0.0), drc_);
  for (int t = 1; t < 20; ++t) {
    const CorrectionOutput out = law_.Step(t, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), drc_);
    const Eigen::Vector3d r = LogSO3(out.target.pose.rotation);
    EXPECT_NEAR(r.norm(), 0.3 * std::pow(0.9, t), 1e-9);
    EXPECT_GT(r.normalized().dot(axis), 1.0 - 1e-9);
  }
}

TEST_F(CorrectionTest, RepressStartsFromTheDecayedOffsetWithoutJump) {
  law_.Step(0, PolicyAt(0.0), Held(Translation(0.04, 0, 0)), PolicyAt(0.0), drc_);
  CorrectionOutput before{};
  for (int t = 1; t <= 5; ++t) {
    before = law_.Step(t, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), drc_);
  }
  // A new press with the handle at its clutch origin (zero displacement).
  const CorrectionOutput at_press =
      law_.Step(6, PolicyAt(0.0), Held(Offset::Zero()), PolicyAt(0.0), drc_);
  const double decayed_at_6 = 0.04 * std::pow(0.9, 6);
  EXPECT_NEAR(at_press.offset.translation_m.x(), decayed_at_6, 1e-12);
  EXPECT_LT(std::abs(at_press.target.pose.translation_m.x() - before.target.pose.translation_m.x()),
            0.04 * 0.1 + 1e-12);  // at most one step of decay, never a jump back to 0.04 or 0
  // Moving the handle now adds to the decayed offset.
  const CorrectionOutput moved =
      law_.Step(7, PolicyAt(0.0), Held(Translation(0.01, 0, 0)), PolicyAt(0.0), drc_);
  EXPECT_NEAR(moved.offset.translation_m.x(), decayed_at_6 + 0.01, 1e-12);
}

// A release and a new press between two steps arrive as one held sample with new_press: the
// displacement restarts at zero, and the offset the first press made stays.
TEST_F(CorrectionTest, APressThatEndsAndRestartsWithinAStepKeepsTheOffset) {
  law_.Step(0, PolicyAt(0.0), Held(Translation(0.02, 0, 0)), PolicyAt(0.0), drc_);
  HandleSample repressed = Held(Offset::Zero());
  repressed.new_press = true;
  const CorrectionOutput at_repress = law_.Step(1, PolicyAt(0.0), repressed, PolicyAt(0.0), drc_);
  EXPECT_TRUE(at_repress.pedal_held);
  EXPECT_NEAR(at_repress.offset.translation_m.x(), 0.02 * 0.9, 1e-12);  // one step of decay
  const CorrectionOutput moved =
      law_.Step(2, PolicyAt(0.0), Held(Translation(0.01, 0, 0)), PolicyAt(0.0), drc_);
  EXPECT_NEAR(moved.offset.translation_m.x(), 0.02 * 0.9 + 0.01, 1e-12);

  // Absolute: the new clutch starts from where the arm is, not from the first press's origin.
  CorrectionLaw absolute_law(limiter_);
  const CorrectionParams absolute{CorrectionMethod::kAbsolute, 0.1, 1.0};
  absolute_law.Step(0, PolicyAt(0.0), Held(Translation(0.02, 0, 0)), PolicyAt(0.0), absolute);
  const CorrectionOutput driven =
      absolute_law.Step(1, PolicyAt(0.0), repressed, PolicyAt(0.02), absolute);
  EXPECT_NEAR(driven.target.pose.translation_m.x(), 0.02, 1e-12);
}

TEST_F(CorrectionTest, AbsoluteIgnoresThePolicyWhileHeld) {
  CorrectionParams absolute{CorrectionMethod::kAbsolute, 0.1, 1.0};
  const GripperAction origin = PolicyAt(0.05);
  const Offset d = Translation(0.0, 0.01, 0.0);
  for (int t = 0; t < 10; ++t) {
    // The policy wanders; the target does not follow it.
    const CorrectionOutput out = law_.Step(t, PolicyAt(0.05 + 0.01 * t), Held(d), origin, absolute);
    EXPECT_NEAR(out.target.pose.translation_m.x(), 0.05, 1e-12);
    EXPECT_NEAR(out.target.pose.translation_m.y(), 0.01, 1e-12);
    EXPECT_TRUE(out.pedal_held);
    EXPECT_TRUE(out.offset.IsZero());
  }
  // On release the policy's target applies again at once (and nothing decays).
  const CorrectionOutput released = law_.Step(10, PolicyAt(0.2), HandleSample{}, origin, absolute);
  EXPECT_NEAR(released.target.pose.translation_m.x(), 0.2, 1e-12);
  EXPECT_NEAR(released.target.pose.translation_m.y(), 0.0, 1e-12);
}

TEST_F(CorrectionTest, AbsoluteClutchOriginIsTheExecutedTargetAtPress) {
  CorrectionParams absolute{CorrectionMethod::kAbsolute, 0.1, 1.0};
  law_.Step(0, PolicyAt(0.0), Held(Offset::Zero()), PolicyAt(0.07), absolute);
  // Later calls pass other last-executed targets; the origin stays the one at the press.
  const CorrectionOutput out =
      law_.Step(1, PolicyAt(0.0), Held(Translation(0.01, 0, 0)), PolicyAt(0.2), absolute);
  EXPECT_NEAR(out.target.pose.translation_m.x(), 0.08, 1e-12);
}

// A re-grip with the indexing button, the pedal held: the correction stands (DRC's offset
// without decay, absolute's target where the arm is), the press goes on, and the next clutch's
// displacement adds to it. Each clutch is capped as a press is, the whole DRC offset too.
TEST_F(CorrectionTest, IndexingHoldsTheCorrectionAndTheNextClutchMovesFromIt) {
  HandleSample indexing = Held(Translation(0.04, 0, 0));  // the old clutch's, to be ignored
  indexing.indexing = true;

  law_.Step(0, PolicyAt(0.0), Held(Translation(0.03, 0, 0)), PolicyAt(0.0), drc_);
  for (int t = 1; t <= 3; ++t) {
    const CorrectionOutput held = law_.Step(t, PolicyAt(0.001 * t), indexing, PolicyAt(0.0), drc_);
    EXPECT_TRUE(held.pedal_held);
    EXPECT_DOUBLE_EQ(held.decay_factor, 1.0);
    EXPECT_NEAR(held.offset.translation_m.x(), 0.03, 1e-12);
    EXPECT_NEAR(held.target.pose.translation_m.x(), 0.001 * t + 0.03, 1e-12);
  }
  const CorrectionOutput moved =
      law_.Step(4, PolicyAt(0.0), Held(Translation(0.01, 0, 0)), PolicyAt(0.0), drc_);
  EXPECT_NEAR(moved.offset.translation_m.x(), 0.04, 1e-12);
  const CorrectionOutput capped =
      law_.Step(5, PolicyAt(0.0), Held(Translation(0.04, 0, 0)), PolicyAt(0.0), drc_);
  EXPECT_NEAR(capped.offset.translation_m.x(), SafetyLimits{}.max_offset_translation_m, 1e-12);
  EXPECT_TRUE(capped.report.offset_translation_clamped);

  // Absolute: the policy never gets the arm back during the re-grip.
  CorrectionLaw absolute_law(limiter_);
  const CorrectionParams absolute{CorrectionMethod::kAbsolute, 0.1, 1.0};
  absolute_law.Step(0, PolicyAt(0.3), Held(Translation(0.02, 0, 0)), PolicyAt(0.0), absolute);
  for (int t = 1; t <= 3; ++t) {
    const CorrectionOutput held =
        absolute_law.Step(t, PolicyAt(0.3), indexing, PolicyAt(0.02), absolute);
    EXPECT_TRUE(held.pedal_held);
    EXPECT_NEAR(held.target.pose.translation_m.x(), 0.02, 1e-12);
  }
  const CorrectionOutput driven =
      absolute_law.Step(4, PolicyAt(0.3), Held(Translation(0.01, 0, 0)), PolicyAt(0.02), absolute);
  EXPECT_NEAR(driven.target.pose.translation_m.x(), 0.03, 1e-12);
  // Method and parameters stay the press's: the re-grip is no new press.
  EXPECT_TRUE(absolute_law.pressed());
}

TEST_F(CorrectionTest, TeleopHasNoPolicyAndHoldsOnRelease) {
  CorrectionParams teleop{CorrectionMethod::kTeleop, 0.1, 1.0};
  const GripperAction here = PolicyAt(0.1);
  HandleSample with_gripper = Held(Translation(0, 0, 0.02));
  with_gripper.has_gripper = true;
  with_gripper.gripper_opening = 0.1;
  const CorrectionOutput driven = law_.Step(0, PolicyAt(0.3), with_gripper, here, teleop);
  EXPECT_NEAR(driven.target.pose.translation_m.x(), 0.1, 1e-12);
  EXPECT_NEAR(driven.target.pose.translation_m.z(), 0.22, 1e-12);
  EXPECT_DOUBLE_EQ(driven.target.gripper_opening, 0.1);
  const CorrectionOutput released =
      law_.Step(1, PolicyAt(0.3), HandleSample{}, driven.target, teleop);
  EXPECT_NEAR(released.target.pose.translation_m.z(), 0.22, 1e-12);
  EXPECT_NEAR(released.target.pose.translation_m.x(), 0.1, 1e-12);
}

TEST_F(CorrectionTest, ParamsAreLatchedAtPress) {
  law_.Step(0, PolicyAt(0.0), Held(Translation(0.02, 0, 0)), PolicyAt(0.0), drc_);
  CorrectionParams changed = drc_;
  changed.motion_scale = 2.0;
  changed.method = CorrectionMethod::kAbsolute;
  const CorrectionOutput out =
      law_.Step(1, PolicyAt(0.0), Held(Translation(0.02, 0, 0)), PolicyAt(0.0), changed);
  EXPECT_NEAR(out.offset.translation_m.x(), 0.02, 1e-12);  // still DRC at scale 1
}

// Property: after release the DRC offset's magnitude never grows and tends to zero, whatever
// the press; and consecutive targets under a constant policy never jump by more than one step
// of decay, including across re-presses with the handle at rest.
TEST_F(CorrectionTest, PropertyDrcDecaysMonotonicallyToZero) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  std::uniform_real_distribution<double> rate(0.01, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    law_.Reset();
    CorrectionParams params{CorrectionMethod::kDrc, rate(rng), 1.0};
    const Offset d{Eigen::Vector3d(u(rng), u(rng), u(rng)),
                   Eigen::Vector3d(5 * u(rng), 5 * u(rng), 5 * u(rng))};
    law_.Step(0, PolicyAt(0.0), Held(d), PolicyAt(0.0), params);
    double last_t = 1e9, last_r = 1e9;
    for (int t = 1; t < 400; ++t) {
      const CorrectionOutput out =
          law_.Step(t, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), params);
      const double nt = out.offset.translation_m.norm();
      const double nr = out.offset.rotation_rad.norm();
      ASSERT_LE(nt, last_t + 1e-15);
      ASSERT_LE(nr, last_r + 1e-15);
      last_t = nt;
      last_r = nr;
    }
    ASSERT_LT(last_t, 1e-3);
    ASSERT_LT(last_r, 1e-2);
  }
}

TEST_F(CorrectionTest, PropertyNoJumpOnRepress) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  std::bernoulli_distribution press(0.3);
  const double r = 0.1;
  CorrectionParams params{CorrectionMethod::kDrc, r, 1.0};
  Offset prev_offset = Offset::Zero();
  bool was_pressed = false;
  Offset held_displacement = Offset::Zero();
  for (int t = 0; t < 5000; ++t) {
    const bool pressed = press(rng) ? !was_pressed : was_pressed;
    HandleSample h;
    h.pedal = pressed;
    // The handle starts each press at zero displacement (clutch), then moves a little per step.
    if (pressed && !was_pressed) held_displacement = Offset::Zero();
    if (pressed && was_pressed) {
      held_displacement.translation_m += Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.05;
    }
    h.handle_displacement = held_displacement;
    const CorrectionOutput out = law_.Step(t, PolicyAt(0.0), h, PolicyAt(0.0), params);
    if (pressed && !was_pressed) {
      // At the press the offset equals the decayed one: change no larger than one decay step.
      ASSERT_LE((out.offset.translation_m - prev_offset.translation_m).norm(),
                r * prev_offset.translation_m.norm() + 1e-12)
          << t;
    }
    prev_offset = out.offset;
    was_pressed = pressed;
  }
}

// What the store and the trainer call each step, on the law's own output: held while the pedal is
// down, decaying while s >= 0.1 (21 steps at r = 0.1: 0.9^21 = 0.109, 0.9^22 = 0.098), then
// autonomous; absolute with the pedal down is a takeover and leaves no decay behind.
TEST_F(CorrectionTest, StepsAreClassifiedIntoHeldDecayingAndAutonomousSegments) {
  auto classify = [](const CorrectionOutput& out, CorrectionMethod method) {
    return ClassifyStep(out.pedal_held, method == CorrectionMethod::kDrc, out.decay_factor);
  };
  std::vector<StepSegment> segments;
  for (int t = 0; t < 40; ++t) {
    const HandleSample handle = t >= 5 && t < 10 ? Held(Translation(0.01, 0, 0)) : HandleSample{};
    segments.push_back(
        classify(law_.Step(t, PolicyAt(0.0), handle, PolicyAt(0.0), drc_), CorrectionMethod::kDrc));
  }
  for (int t = 0; t < 40; ++t) {
    const StepSegment expected = t < 5    ? StepSegment::kAutonomous
                                 : t < 10 ? StepSegment::kHeld
                                 : t < 31 ? StepSegment::kDecaying
                                          : StepSegment::kAutonomous;
    EXPECT_EQ(segments[t], expected) << t;
  }
  CorrectionLaw absolute_law(limiter_);
  const CorrectionParams absolute{CorrectionMethod::kAbsolute, 0.1, 1.0};
  EXPECT_EQ(classify(absolute_law.Step(0, PolicyAt(0.0), Held(Translation(0.01, 0, 0)),
                                       PolicyAt(0.0), absolute),
                     CorrectionMethod::kAbsolute),
            StepSegment::kTakeover);
  EXPECT_EQ(classify(absolute_law.Step(1, PolicyAt(0.0), HandleSample{}, PolicyAt(0.0), absolute),
                     CorrectionMethod::kAbsolute),
            StepSegment::kAutonomous);
}

GripperAction PolicyWithGripper(double opening) {
  GripperAction a = PolicyAt(0.0);
  a.gripper_opening = opening;
  return a;
}

HandleSample HeldWithGripper(double opening) {
  HandleSample h = Held(Offset::Zero());
  h.has_gripper = true;
  h.gripper_opening = opening;
  return h;
}

TEST_F(CorrectionTest, OperatorGripperStaysLatchedAfterReleaseUntilThePolicyAgrees) {
  for (const CorrectionMethod method : {CorrectionMethod::kDrc, CorrectionMethod::kAbsolute}) {
    SCOPED_TRACE(CorrectionMethodName(method));
    law_.Reset();
    const CorrectionParams params{method, 0.1, 1.0};
    const GripperAction open = PolicyWithGripper(1.0);
    // The operator closes the jaws while the policy still asks for them open.
    EXPECT_DOUBLE_EQ(law_.Step(0, open, HeldWithGripper(0.0), open, params).target.gripper_opening,
                     0.0);
    // Released: the jaws stay closed although the policy says open.
    EXPECT_DOUBLE_EQ(law_.Step(1, open, HandleSample{}, open, params).target.gripper_opening, 0.0);
    EXPECT_DOUBLE_EQ(
        law_.Step(2, PolicyWithGripper(0.6), HandleSample{}, open, params).target.gripper_opening,
        0.0);
    ASSERT_TRUE(law_.gripper_latch().has_value());
    // The policy closes too (below half open): it has the gripper back, and its later command
    // to open is obeyed.
    EXPECT_DOUBLE_EQ(
        law_.Step(3, PolicyWithGripper(0.2), HandleSample{}, open, params).target.gripper_opening,
        0.2);
    EXPECT_FALSE(law_.gripper_latch().has_value());
    EXPECT_DOUBLE_EQ(law_.Step(4, open, HandleSample{}, open, params).target.gripper_opening, 1.0);
  }
}

TEST_F(CorrectionTest, GripperLatchEndsWithTheEpisodeAndAPressWithoutGripperKeepsIt) {
  const GripperAction closed = PolicyWithGripper(0.0);
  law_.Step(0, closed, HeldWithGripper(1.0), closed, drc_);  // opens jaws closed too early
  // A press that moves only the handle keeps the operator's gripper command.
  EXPECT_DOUBLE_EQ(
      law_.Step(1, closed, Held(Translation(0.01, 0, 0)), closed, drc_).target.gripper_opening,
      1.0);
  EXPECT_DOUBLE_EQ(law_.Step(2, closed, HandleSample{}, closed, drc_).target.gripper_opening, 1.0);
  law_.Reset();
  EXPECT_FALSE(law_.gripper_latch().has_value());
  EXPECT_DOUBLE_EQ(law_.Step(0, closed, HandleSample{}, closed, drc_).target.gripper_opening, 0.0);
}

TEST_F(CorrectionTest, WithoutAnOperatorGripperCommandThePolicyKeepsTheGripper) {
  const GripperAction half = PolicyWithGripper(0.4);
  EXPECT_DOUBLE_EQ(
      law_.Step(0, half, Held(Translation(0.01, 0, 0)), half, drc_).target.gripper_opening, 0.4);
  EXPECT_DOUBLE_EQ(law_.Step(1, half, HandleSample{}, half, drc_).target.gripper_opening, 0.4);
  EXPECT_FALSE(law_.gripper_latch().has_value());
}

}  // namespace
}  // namespace drc::core
