#include "core/safety_limiter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace drc::core {
namespace {

constexpr double kPeriodS = 0.1;

GripperAction At(double x, double y, double z) {
  GripperAction a;
  a.pose.translation_m = Eigen::Vector3d(x, y, z);
  return a;
}

bool InsideBox(const SafetyLimits& limits, const Eigen::Vector3d& p) {
  return (p.array() >= limits.workspace_min_m.array()).all() &&
         (p.array() <= limits.workspace_max_m.array()).all();
}

TEST(SafetyLimitsTest, DefaultsAreValidAndBadOnesAreNamed) {
  EXPECT_TRUE(SafetyLimits{}.Validate().ok());
  SafetyLimits bad;
  bad.max_speed_mps = -1;
  const absl::Status status = bad.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("max_speed_mps"), std::string::npos);
  SafetyLimits empty_box;
  empty_box.workspace_max_m.x() = empty_box.workspace_min_m.x();
  EXPECT_FALSE(empty_box.Validate().ok());
}

TEST(SafetyLimiterTest, OffsetIsCappedKeepingDirection) {
  SafetyLimiter limiter{SafetyLimits{}};
  Offset big{Eigen::Vector3d(0.3, 0.4, 0.0), Eigen::Vector3d(0.0, 0.0, 2.0)};
  const Limited<Offset> out = limiter.LimitOffset(big);
  EXPECT_NEAR(out.value.translation_m.norm(), 0.05, 1e-12);
  EXPECT_NEAR(out.value.translation_m.x() / out.value.translation_m.y(), 0.75, 1e-12);
  EXPECT_NEAR(out.value.rotation_rad.norm(), 0.4, 1e-12);
  EXPECT_TRUE(out.report.offset_translation_clamped);
  EXPECT_TRUE(out.report.offset_rotation_clamped);
}

TEST(SafetyLimiterTest, SmallOffsetPassesUntouched) {
  SafetyLimiter limiter{SafetyLimits{}};
  Offset small{Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0.1, 0)};
  const Limited<Offset> out = limiter.LimitOffset(small);
  EXPECT_EQ(out.value.translation_m, small.translation_m);
  EXPECT_FALSE(out.report.any());
}

TEST(SafetyLimiterTest, NonFiniteOffsetBecomesZero) {
  SafetyLimiter limiter{SafetyLimits{}};
  Offset nan_offset;
  nan_offset.translation_m.y() = std::numeric_limits<double>::quiet_NaN();
  const Limited<Offset> out = limiter.LimitOffset(nan_offset);
  EXPECT_TRUE(out.value.IsZero());
  EXPECT_TRUE(out.report.rejected_non_finite);
}

TEST(SafetyLimiterTest, SpeedIsCappedPerStep) {
  SafetyLimiter limiter{SafetyLimits{}};
  const Limited<GripperAction> out = limiter.LimitTarget(At(0, 0, 0.2), At(0.2, 0, 0.2), kPeriodS);
  EXPECT_NEAR(out.value.pose.translation_m.x(), 0.025, 1e-12);  // 0.25 m/s * 0.1 s
  EXPECT_TRUE(out.report.speed_clamped);
}

TEST(SafetyLimiterTest, RotationChangeIsCappedPerStep) {
  SafetyLimiter limiter{SafetyLimits{}};
  GripperAction desired = At(0, 0, 0.2);
  desired.pose.rotation = ExpSO3(Eigen::Vector3d(0, 0, 1.0));
  const Limited<GripperAction> out = limiter.LimitTarget(At(0, 0, 0.2), desired, kPeriodS);
  EXPECT_NEAR(AngleBetween(out.value.pose.rotation, Eigen::Quaterniond::Identity()), 0.1, 1e-9);
  EXPECT_TRUE(out.report.speed_clamped);
}

TEST(SafetyLimiterTest, WorkspaceIsEnforced) {
  SafetyLimiter limiter{SafetyLimits{}};
  const Limited<GripperAction> out =
      limiter.LimitTarget(At(0.29, 0, 0.2), At(0.31, 0, 0.2), kPeriodS);
  EXPECT_DOUBLE_EQ(out.value.pose.translation_m.x(), 0.30);
  EXPECT_TRUE(out.report.workspace_clamped);
}

TEST(SafetyLimiterTest, NonFiniteTargetKeepsPrevious) {
  SafetyLimiter limiter{SafetyLimits{}};
  GripperAction desired = At(0, 0, 0.2);
  desired.pose.rotation.w() = std::numeric_limits<double>::infinity();
  const Limited<GripperAction> out = limiter.LimitTarget(At(0.1, 0, 0.2), desired, kPeriodS);
  EXPECT_DOUBLE_EQ(out.value.pose.translation_m.x(), 0.1);
  EXPECT_TRUE(out.report.rejected_non_finite);
}

TEST(SafetyLimiterTest, GripperIsClampedToUnitRange) {
  SafetyLimiter limiter{SafetyLimits{}};
  GripperAction desired = At(0, 0, 0.2);
  desired.gripper_opening = 3.0;
  EXPECT_DOUBLE_EQ(limiter.LimitTarget(At(0, 0, 0.2), desired, kPeriodS).value.gripper_opening,
                   1.0);
}

// Property: whatever comes in (huge, tiny, NaN, inf), what goes out is finite, inside the box
// and at most one speed step away from the previous target.
TEST(SafetyLimiterTest, PropertyOutputsAreAlwaysFiniteAndInBounds) {
  const SafetyLimits limits;
  SafetyLimiter limiter{limits};
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> wide(-10.0, 10.0);
  std::uniform_int_distribution<int> pick(0, 9);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             1e300,
                             -1e300,
                             0.0};
  auto value = [&]() { return pick(rng) == 0 ? specials[pick(rng) % 6] : wide(rng); };
  GripperAction previous = At(0, 0, 0.2);
  for (int i = 0; i < 20000; ++i) {
    GripperAction desired;
    desired.pose.translation_m = Eigen::Vector3d(value(), value(), value());
    desired.pose.rotation = Eigen::Quaterniond(value(), value(), value(), value());
    desired.gripper_opening = value();
    const Limited<GripperAction> out = limiter.LimitTarget(previous, desired, kPeriodS);
    ASSERT_TRUE(IsFinite(out.value.pose));
    ASSERT_TRUE(std::isfinite(out.value.gripper_opening));
    ASSERT_TRUE(InsideBox(limits, out.value.pose.translation_m));
    ASSERT_NEAR(out.value.pose.rotation.norm(), 1.0, 1e-9);
    ASSERT_GE(out.value.gripper_opening, 0.0);
    ASSERT_LE(out.value.gripper_opening, 1.0);
    ASSERT_LE((out.value.pose.translation_m - previous.pose.translation_m).norm(),
              limits.max_speed_mps * kPeriodS + 1e-9);
    ASSERT_LE(AngleBetween(out.value.pose.rotation, previous.pose.rotation),
              limits.max_angular_speed_radps * kPeriodS + 1e-9);

    Offset offset{Eigen::Vector3d(value(), value(), value()),
                  Eigen::Vector3d(value(), value(), value())};
    const Limited<Offset> capped = limiter.LimitOffset(offset);
    ASSERT_TRUE(IsFinite(capped.value));
    ASSERT_LE(capped.value.translation_m.norm(), limits.max_offset_translation_m + 1e-12);
    ASSERT_LE(capped.value.rotation_rad.norm(), limits.max_offset_rotation_rad + 1e-12);
    previous = out.value;
  }
}

}  // namespace
}  // namespace drc::core
