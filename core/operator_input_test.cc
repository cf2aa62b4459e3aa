#include "core/operator_input.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/watchdog.h"

namespace drc::core {
namespace {

OperatorSample Sample(uint64_t seq) {
  OperatorSample s;
  s.input_seq = seq;
  s.pedal = true;
  s.handle_displacement.translation_m = Eigen::Vector3d(0.01, 0, 0);
  return s;
}

TEST(OperatorInputFilterTest, AcceptsOrderedSamples) {
  OperatorInputFilter filter;
  OperatorSample a = Sample(1), b = Sample(2);
  EXPECT_EQ(filter.Check(a), InputVerdict::kAccepted);
  EXPECT_EQ(filter.Check(b), InputVerdict::kAccepted);
}

TEST(OperatorInputFilterTest, RejectsOutOfOrderAndDuplicates) {
  OperatorInputFilter filter;
  OperatorSample a = Sample(5), dup = Sample(5), old = Sample(3);
  EXPECT_EQ(filter.Check(a), InputVerdict::kAccepted);
  EXPECT_EQ(filter.Check(dup), InputVerdict::kRejectedOutOfOrder);
  EXPECT_EQ(filter.Check(old), InputVerdict::kRejectedOutOfOrder);
  filter.ResetSequence();
  EXPECT_EQ(filter.Check(old), InputVerdict::kAccepted);
}

TEST(OperatorInputFilterTest, RejectsNonFiniteWithoutConsumingTheSequence) {
  OperatorInputFilter filter;
  OperatorSample bad = Sample(1);
  bad.handle_displacement.rotation_rad.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(filter.Check(bad), InputVerdict::kRejectedNonFinite);
  OperatorSample good = Sample(1);
  EXPECT_EQ(filter.Check(good), InputVerdict::kAccepted);
  OperatorSample bad_scale = Sample(2);
  bad_scale.motion_scale = std::numeric_limits<double>::infinity();
  EXPECT_EQ(filter.Check(bad_scale), InputVerdict::kRejectedNonFinite);
}

TEST(OperatorInputFilterTest, RejectsOversizedDisplacement) {
  OperatorInputFilter filter;
  OperatorSample big = Sample(1);
  big.handle_displacement.translation_m = Eigen::Vector3d(2.0, 0, 0);
  EXPECT_EQ(filter.Check(big), InputVerdict::kRejectedOversized);
}

TEST(OperatorInputFilterTest, ClampsParametersIntoRange) {
  OperatorInputFilter filter;
  OperatorSample s = Sample(1);
  s.decay_rate = 1.5;
  s.motion_scale = 50.0;
  s.gripper_opening = -1.0;
  EXPECT_EQ(filter.Check(s), InputVerdict::kClamped);
  EXPECT_DOUBLE_EQ(s.decay_rate, 0.99);
  EXPECT_DOUBLE_EQ(s.motion_scale, 10.0);
  EXPECT_DOUBLE_EQ(s.gripper_opening, 0.0);
}

TEST(StaleInputWatchdogTest, FreshUntilTimeoutThenStale) {
  StaleInputWatchdog watchdog(100'000'000);
  EXPECT_FALSE(watchdog.IsFresh(0));
  watchdog.Feed(1'000'000'000);
  EXPECT_TRUE(watchdog.IsFresh(1'000'000'000));
  EXPECT_TRUE(watchdog.IsFresh(1'100'000'000));
  EXPECT_FALSE(watchdog.IsFresh(1'100'000'001));
  watchdog.Feed(1'200'000'000);
  EXPECT_TRUE(watchdog.IsFresh(1'250'000'000));
  watchdog.Clear();
  EXPECT_FALSE(watchdog.IsFresh(1'250'000'000));
}

}  // namespace
}  // namespace drc::core
