#include "operator_console/evdev_input.h"

#include <gtest/gtest.h>
#include <linux/input.h>

namespace drc::console {
namespace {

constexpr int64_t kMs = 1'000'000;

EvdevConfig IdentityConfig() {
  EvdevConfig config;
  config.axis_codes = {0, 1, 2, 3, 4, 5};
  config.axis_signs = {1, 1, 1, 1, 1, 1};
  config.rel_full_scale = 100.0;
  config.deadzone = 0.0;
  config.max_speed_mps = 0.1;
  config.max_rate_radps = 1.0;
  config.rel_hold_s = 0.1;
  config.pedal_code = BTN_0;
  config.gripper_code = BTN_1;
  return config;
}

TEST(EvdevMapperTest, DeflectionIntegratesIntoDisplacementWhilePedalHeld) {
  EvdevMapper mapper(IdentityConfig());
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  // Half deflection on X for 50 ms, reported every 10 ms (as a SpaceMouse does).
  for (int ms = 0; ms < 50; ms += 10) mapper.OnEvent(EV_REL, REL_X, 50, ms * kMs);
  const HandleState state = mapper.State(50 * kMs);
  EXPECT_TRUE(state.pedal);
  EXPECT_NEAR(state.displacement.translation_m.x(), 0.5 * 0.1 * 0.050, 1e-9);
  EXPECT_NEAR(state.displacement.translation_m.y(), 0.0, 1e-12);
}

TEST(EvdevMapperTest, NothingMovesWithThePedalUpAndPressStartsFromZero) {
  EvdevMapper mapper(IdentityConfig());
  mapper.OnEvent(EV_REL, REL_Y, 100, 0);
  EXPECT_FALSE(mapper.State(50 * kMs).pedal);
  EXPECT_TRUE(mapper.State(50 * kMs).displacement.IsZero());
  mapper.OnEvent(EV_KEY, BTN_0, 1, 50 * kMs);
  mapper.OnEvent(EV_REL, REL_Y, 100, 50 * kMs);
  EXPECT_NEAR(mapper.State(100 * kMs).displacement.translation_m.y(), 0.1 * 0.05, 1e-9);
  mapper.OnEvent(EV_KEY, BTN_0, 0, 100 * kMs);
  EXPECT_TRUE(mapper.State(120 * kMs).displacement.IsZero());
}

TEST(EvdevMapperTest, RelativeAxisNotReportedCountsAsCentred) {
  EvdevMapper mapper(IdentityConfig());
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  mapper.OnEvent(EV_REL, REL_Z, 100, 0);
  // Only the 100 ms the report holds are integrated, not the whole second.
  EXPECT_NEAR(mapper.State(1000 * kMs).displacement.translation_m.z(), 0.1 * 0.1, 1e-9);
}

TEST(EvdevMapperTest, AbsoluteAxesAreNormalisedAroundTheirCentre) {
  EvdevMapper mapper(IdentityConfig());
  mapper.SetAbsRange(ABS_RX, 0, 255);
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  mapper.OnEvent(EV_ABS, ABS_RX, 255, 0);
  // Absolute axes hold their value: a full second at full rate.
  EXPECT_NEAR(mapper.State(1000 * kMs).displacement.rotation_rad.x(), 1.0, 1e-9);
}

TEST(EvdevMapperTest, DeadzoneSuppressesSmallDeflections) {
  EvdevConfig config = IdentityConfig();
  config.deadzone = 0.1;
  EvdevMapper mapper(config);
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  for (int ms = 0; ms < 100; ms += 10) mapper.OnEvent(EV_REL, REL_X, 8, ms * kMs);
  EXPECT_TRUE(mapper.State(100 * kMs).displacement.IsZero());
}

TEST(EvdevMapperTest, AxisSignsAndMappingApply) {
  EvdevConfig config = IdentityConfig();
  ASSERT_TRUE(ParseAxisMap("x=-Y, y=+X", config).ok());
  EvdevMapper mapper(config);
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  mapper.OnEvent(EV_REL, REL_Y, 100, 0);
  mapper.OnEvent(EV_REL, REL_X, -100, 0);
  const HandleState state = mapper.State(100 * kMs);
  EXPECT_NEAR(state.displacement.translation_m.x(), -0.01, 1e-9);
  EXPECT_NEAR(state.displacement.translation_m.y(), -0.01, 1e-9);
}

TEST(EvdevMapperTest, ForceReleaseNeedsTheNextPress) {
  EvdevMapper mapper(IdentityConfig());
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  EXPECT_TRUE(mapper.State(0).pedal);
  mapper.ForceRelease();
  EXPECT_FALSE(mapper.State(10 * kMs).pedal);
  // Autorepeat of the held pedal does not re-engage.
  mapper.OnEvent(EV_KEY, BTN_0, 2, 20 * kMs);
  EXPECT_FALSE(mapper.State(20 * kMs).pedal);
  mapper.OnEvent(EV_KEY, BTN_0, 0, 30 * kMs);
  mapper.OnEvent(EV_KEY, BTN_0, 1, 40 * kMs);
  EXPECT_TRUE(mapper.State(40 * kMs).pedal);
}

TEST(EvdevMapperTest, GripperButtonTogglesWhileHeld) {
  EvdevMapper mapper(IdentityConfig());
  mapper.OnEvent(EV_KEY, BTN_1, 1, 0);
  EXPECT_FALSE(mapper.State(0).has_gripper);
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  mapper.OnEvent(EV_KEY, BTN_1, 1, 0);
  EXPECT_TRUE(mapper.State(0).has_gripper);
  EXPECT_EQ(mapper.State(0).gripper_opening, 0.0);
  mapper.OnEvent(EV_KEY, BTN_1, 0, 0);
  mapper.OnEvent(EV_KEY, BTN_1, 1, 0);
  EXPECT_EQ(mapper.State(0).gripper_opening, 1.0);
}

TEST(EvdevConfigTest, ParsesKeyNamesAndRejectsUnknownOnes) {
  EXPECT_EQ(*ParseKeyCode("BTN_0"), BTN_0);
  EXPECT_EQ(*ParseKeyCode("KEY_B"), KEY_B);
  EXPECT_EQ(*ParseKeyCode("288"), 288);
  EXPECT_FALSE(ParseKeyCode("NOT_A_KEY").ok());
}

TEST(EvdevConfigTest, RejectsBadAxisMaps) {
  EvdevConfig config;
  EXPECT_FALSE(ParseAxisMap("q=X", config).ok());
  EXPECT_FALSE(ParseAxisMap("x=W", config).ok());
  EXPECT_TRUE(ParseAxisMap("rz=-RX", config).ok());
  EXPECT_EQ(config.axis_codes[5], 3);
  EXPECT_EQ(config.axis_signs[5], -1.0);
}

TEST(EvdevSourceTest, OpeningAMissingDeviceSaysNotFound) {
  absl::StatusOr<std::unique_ptr<EvdevSource>> source =
      EvdevSource::Open("/nonexistent/event99", EvdevConfig());
  EXPECT_EQ(source.status().code(), absl::StatusCode::kNotFound);
}

TEST(EvdevSourceTest, ANonInputFileIsRefused) {
  absl::StatusOr<std::unique_ptr<EvdevSource>> source =
      EvdevSource::Open("/dev/null", EvdevConfig());
  EXPECT_FALSE(source.ok());
}

}  // namespace
}  // namespace drc::console
