#include "core/adaptive_decay.h"

#include <gtest/gtest.h>

#include <random>

#include "core/correction.h"

namespace drc::core {
namespace {

Offset Translation(double x, double y, double z) {
  return Offset{Eigen::Vector3d(x, y, z), Eigen::Vector3d::Zero()};
}

// Half-life in steps of a rate.
double HalfLifeSteps(double rate) { return std::log(0.5) / std::log1p(-rate); }

TEST(AdaptiveDecayTest, PushingOnDoublesTheHalfLifeCounterCorrectingHalvesIt) {
  AdaptiveDecay decay(0.05);
  const double base = HalfLifeSteps(0.05);
  // 10 mm still decaying in +x; the press adds 5 mm more in +x.
  decay.OnPressEnded(Translation(0.01, 0, 0), Translation(0.015, 0, 0));
  EXPECT_NEAR(HalfLifeSteps(decay.rate()), 2.0 * base, 1e-9);
  decay.OnPressEnded(Translation(0.01, 0, 0), Translation(0.02, 0.001, 0));
  EXPECT_NEAR(HalfLifeSteps(decay.rate()), 4.0 * base, 1e-9);
  // Pulled back against the offset: halves.
  decay.OnPressEnded(Translation(0.01, 0, 0), Translation(0.004, 0, 0));
  EXPECT_NEAR(HalfLifeSteps(decay.rate()), 2.0 * base, 1e-9);
  // Across it, or with nothing left decaying, or a press that added nothing: unchanged.
  decay.OnPressEnded(Translation(0.01, 0, 0), Translation(0.01, 0.01, 0));
  decay.OnPressEnded(Translation(0.0005, 0, 0), Translation(0.02, 0, 0));
  decay.OnPressEnded(Translation(0.01, 0, 0), Translation(0.0102, 0, 0));
  EXPECT_NEAR(HalfLifeSteps(decay.rate()), 2.0 * base, 1e-9);
  decay.Reset(0.05);
  EXPECT_DOUBLE_EQ(decay.rate(), 0.05);
}

TEST(AdaptiveDecayTest, StaysWithinItsBoundsWhateverTheOperatorDoes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.05, 0.05);
  AdaptiveDecay decay(0.05);
  const double base = HalfLifeSteps(0.05);
  for (int i = 0; i < 5000; ++i) {
    decay.OnPressEnded(Translation(coordinate(rng), coordinate(rng), coordinate(rng)),
                       Translation(coordinate(rng), coordinate(rng), coordinate(rng)));
    const double half_life = HalfLifeSteps(decay.rate());
    ASSERT_GE(half_life, base / AdaptiveDecay::kShrinkLimit - 1e-9);
    ASSERT_LE(half_life, base * AdaptiveDecay::kGrowLimit + 1e-9);
    ASSERT_GT(decay.rate(), 0.0);
    ASSERT_LT(decay.rate(), 1.0);
  }
}

// The law with adaptive decay, driven by a random operator: the decay factor never rises while
// the pedal is up, and the target never jumps by more than the hand moved plus one step's decay.
TEST(AdaptiveDecayTest, InTheLawItIsMonotoneWhenIdleAndNeverJumps) {
  const SafetyLimiter limiter{SafetyLimits{}};
  CorrectionLaw law(limiter);
  CorrectionParams params{CorrectionMethod::kDrc, 0.05, 1.0, /*adaptive_decay=*/true};
  GripperAction policy;
  policy.pose.translation_m = Eigen::Vector3d(0.0, 0.2, 0.3);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> step_mm(-2.0, 2.0);
  std::bernoulli_distribution toggle(0.08);
  bool pedal = false;
  Offset handle = Offset::Zero();
  GripperAction last = policy;
  double last_factor = 0.0;
  bool changed = false;
  for (int64_t t = 0; t < 20000; ++t) {
    if (toggle(rng)) {
      pedal = !pedal;
      handle = Offset::Zero();  // the clutch: displacement since the pedal went down
    }
    Offset previous_handle = handle;
    HandleSample sample;
    sample.pedal = pedal;
    if (pedal) {
      // A hand that mostly keeps pushing one way, sometimes the other.
      handle.translation_m += 0.001 *
                              Eigen::Vector3d(std::abs(step_mm(rng)), step_mm(rng) * 0.2, 0.0) *
                              (t % 3000 < 2000 ? 1.0 : -1.0);
      sample.handle_displacement = handle;
    }
    const CorrectionOutput out = law.Step(t, policy, sample, last, params);
    const double hand_moved = (handle.translation_m - previous_handle.translation_m).norm();
    // One step's decay of the largest offset at the fastest rate the law allows.
    const double fastest = 1.0 - std::pow(0.95, AdaptiveDecay::kShrinkLimit);
    const double jump = (out.target.pose.translation_m - last.pose.translation_m).norm();
    ASSERT_LE(jump, hand_moved + fastest * 0.05 + 1e-9) << "step " << t;
    if (!pedal && !out.offset.IsZero() && last_factor > 0.0) {
      ASSERT_LE(out.decay_factor, last_factor + 1e-12) << "step " << t;
    }
    last_factor = pedal ? 1.0 : out.decay_factor;
    last = out.target;
    changed = changed || law.adaptive_decay().half_life_factor() != 1.0;
  }
  EXPECT_TRUE(changed);  // the random operator did move the rate
}

TEST(AdaptiveDecayTest, ARepeatedCorrectionLastsLongerThanUnderTheFixedLaw) {
  const SafetyLimiter limiter{SafetyLimits{}};
  GripperAction policy;
  policy.pose.translation_m = Eigen::Vector3d(0.0, 0.2, 0.3);
  auto run = [&](bool adaptive) {
    CorrectionLaw law(limiter);
    CorrectionParams params{CorrectionMethod::kDrc, 0.05, 1.0, adaptive};
    GripperAction last = policy;
    int64_t t = 0;
    // Two presses pushing +x 10 mm each, the second while the first still decays.
    for (int press = 0; press < 2; ++press) {
      for (int i = 0; i < 5; ++i, ++t) {
        HandleSample held;
        held.pedal = true;
        held.handle_displacement = Translation(0.002 * (i + 1), 0, 0);
        last = law.Step(t, policy, held, last, params).target;
      }
      for (int i = 0; i < 10; ++i, ++t) last = law.Step(t, policy, {}, last, params).target;
    }
    for (int i = 0; i < 30; ++i, ++t) last = law.Step(t, policy, {}, last, params).target;
    return last.pose.translation_m.x();
  };
  EXPECT_GT(run(true), 1.5 * run(false));
}

}  // namespace
}  // namespace drc::core
