#include "operator_console/keyboard_input.h"

#include <gtest/gtest.h>

namespace drc::console {
namespace {

TEST(KeyboardSourceTest, SpaceTogglesThePedalAndTheClutchStartsFromZero) {
  KeyboardSource keys;
  EXPECT_FALSE(keys.Poll(0)->pedal);
  EXPECT_TRUE(keys.OnKey(' '));
  EXPECT_TRUE(keys.Poll(0)->pedal);
  keys.OnKey('w');
  EXPECT_NEAR(keys.Poll(0)->displacement.translation_m.x(), 0.005, 1e-12);
  keys.OnKey(' ');
  EXPECT_FALSE(keys.Poll(0)->pedal);
  EXPECT_TRUE(keys.Poll(0)->displacement.IsZero());
  keys.OnKey(' ');
  EXPECT_TRUE(keys.Poll(0)->displacement.IsZero());
}

TEST(KeyboardSourceTest, EachAxisKeyMovesItsAxisOneStep) {
  KeyboardConfig config;
  config.translation_step_m = 0.01;
  config.rotation_step_rad = 0.1;
  KeyboardSource keys(config);
  keys.OnKey(' ');
  for (int key : {'w', 'w', 's', 'a', 'd', 'd', 'r', 'r', 'r', 'f'}) keys.OnKey(key);
  const HandleState state = *keys.Poll(0);
  EXPECT_NEAR(state.displacement.translation_m.x(), 0.01, 1e-12);
  EXPECT_NEAR(state.displacement.translation_m.y(), -0.01, 1e-12);
  EXPECT_NEAR(state.displacement.translation_m.z(), 0.02, 1e-12);
  keys.OnKey('u');
  keys.OnKey('k');
  keys.OnKey('j');
  const Eigen::Vector3d rotation = keys.Poll(0)->displacement.rotation_rad;
  // Three small rotations composed: close to their sum, not exactly.
  EXPECT_NEAR(rotation.x(), 0.1, 0.01);
  EXPECT_NEAR(rotation.y(), -0.1, 0.01);
  EXPECT_NEAR(rotation.z(), 0.1, 0.01);
}

TEST(KeyboardSourceTest, AxisKeysDoNothingWithThePedalUp) {
  KeyboardSource keys;
  EXPECT_TRUE(keys.OnKey('w'));
  EXPECT_TRUE(keys.OnKey('g'));
  const HandleState state = *keys.Poll(0);
  EXPECT_FALSE(state.pedal);
  EXPECT_TRUE(state.displacement.IsZero());
  EXPECT_FALSE(state.has_gripper);
}

TEST(KeyboardSourceTest, GripperKeysCommandTheGripperWhileHeld) {
  KeyboardSource keys;
  keys.OnKey(' ');
  keys.OnKey('g');
  EXPECT_TRUE(keys.Poll(0)->has_gripper);
  EXPECT_EQ(keys.Poll(0)->gripper_opening, 0.0);
  keys.OnKey('h');
  EXPECT_EQ(keys.Poll(0)->gripper_opening, 1.0);
}

TEST(KeyboardSourceTest, OtherKeysAreLeftToTheView) {
  KeyboardSource keys;
  for (int key : {'m', 'q', 'n', 'p', '1', '[', ']', '-', '='}) EXPECT_FALSE(keys.OnKey(key));
}

TEST(KeyboardSourceTest, ForceReleaseLetsGo) {
  KeyboardSource keys;
  keys.OnKey(' ');
  keys.OnKey('w');
  keys.ForceRelease();
  EXPECT_FALSE(keys.Poll(0)->pedal);
  // The next SPACE presses again (a toggle from up).
  keys.OnKey(' ');
  EXPECT_TRUE(keys.Poll(0)->pedal);
}

}  // namespace
}  // namespace drc::console
