#include "operator_console/live_view.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

namespace drc::console {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

v1::ArmState Arm() {
  v1::ArmState arm;
  arm.set_arm_id("a2");
  arm.set_task("harvest");
  arm.set_connected(true);
  arm.set_policy_version("v4");
  arm.set_round_trip_s(0.0021);
  arm.set_needs_attention(0.9);
  arm.add_attention_reasons("sim: failing in grasp");
  v1::Telemetry* t = arm.mutable_telemetry();
  t->set_mode(v1::ARM_MODE_CORRECTING);
  t->set_episode_id("a2-1-5");
  t->set_episode_step(120);
  t->set_episode_steps(121);
  t->set_episode_intervention_steps(30);
  t->set_last_score(1.0);
  t->set_pedal_held(true);
  t->mutable_offset()->set_dx_m(0.003);
  t->mutable_offset()->set_dy_m(0.004);
  t->set_decay_factor(0.61);
  t->mutable_ground_truth()->set_phase("grasp");
  t->mutable_ground_truth()->set_progress(0.2);
  return arm;
}

TEST(LiveViewTest, RowHasEveryColumn) {
  const std::vector<std::string> cells = ArmRowCells(Arm());
  ASSERT_EQ(cells.size(), ArmColumns().size());
  EXPECT_EQ(cells[1], "a2");
  EXPECT_EQ(cells[3], "correcting");
  EXPECT_EQ(cells[4], "v4");
  EXPECT_EQ(cells[6], "120");
  EXPECT_EQ(cells[7], "25% (30)");  // the running episode's intervention rate
  EXPECT_EQ(cells[8], "grasp 20%");
  EXPECT_EQ(cells[9], "5.0");
  EXPECT_EQ(cells[10], "0.61");
  EXPECT_EQ(cells[11], "held");
  EXPECT_EQ(cells[12], "2.1");
  EXPECT_EQ(cells[13], "0.90");
  EXPECT_EQ(cells[14], "1.00");  // the previous episode's score
  EXPECT_EQ(cells[15], "sim: failing in grasp");
}

TEST(LiveViewTest, NoInterventionRateBetweenEpisodes) {
  v1::ArmState arm = Arm();
  arm.mutable_telemetry()->clear_episode_id();
  EXPECT_EQ(ArmRowCells(arm)[7], "-");
}

TEST(LiveViewTest, OffsetAtTheCapSaysSo) {
  v1::ArmState arm = Arm();
  arm.mutable_telemetry()->mutable_last_safety()->set_offset_translation_clamped(true);
  EXPECT_EQ(ArmRowCells(arm)[9], "5.0 CAP");
}

TEST(LiveViewTest, OffsetIsShownAgainstTheArmsCap) {
  v1::ArmState arm = Arm();
  arm.mutable_telemetry()->set_offset_limit_m(0.05);
  EXPECT_EQ(ArmRowCells(arm)[9], "5.0/50");
  arm.mutable_telemetry()->mutable_last_safety()->set_offset_translation_clamped(true);
  EXPECT_EQ(ArmRowCells(arm)[9], "5.0/50 CAP");
}

TEST(LiveViewTest, OfflineArmSaysSo) {
  v1::ArmState arm = Arm();
  arm.set_connected(false);
  EXPECT_EQ(ArmRowCells(arm)[3], "offline");
}

TEST(LiveViewTest, PlainLines) {
  EXPECT_THAT(PlainArmLine(Arm(), true), HasSubstr("> ARM a2"));
  SessionStatus status;
  status.link_up = false;
  status.link_message = "UNAVAILABLE: connection refused";
  status.selected_arm = "a2";
  status.handle.pedal = true;
  status.handle.displacement.translation_m.x() = 0.012;
  status.input = "keyboard";
  EXPECT_THAT(PlainStatusLine(status), HasSubstr("parameters -"));
  status.parameters_known = true;
  status.method = v1::CORRECTION_METHOD_ABSOLUTE;
  status.decay_rate = 0.05;
  status.motion_scale = 1.25;
  const std::string line = PlainStatusLine(status);
  EXPECT_THAT(line, HasSubstr("LINK DOWN (UNAVAILABLE: connection refused)"));
  EXPECT_THAT(line, HasSubstr("pedal DOWN 12.0 mm"));
  EXPECT_THAT(line, HasSubstr("absolute r=0.050 (halves in 14 steps (1.4 s)) scale 1.25"));
  EXPECT_THAT(line, Not(HasSubstr("re-gripping")));
  status.handle.indexing = true;
  EXPECT_THAT(PlainStatusLine(status), HasSubstr("re-gripping (the arm holds the correction)"));
}

TEST(LiveViewTest, DecayHalfLifeInStepsAndSeconds) {
  EXPECT_EQ(DecayHalfLifeText(0.05, 0.1), "halves in 14 steps (1.4 s)");
  EXPECT_EQ(DecayHalfLifeText(0.5, 0.1), "halves in 1 step (0.1 s)");
  EXPECT_EQ(DecayHalfLifeText(0.0, 0.1), "never fades");
}

TEST(LiveViewTest, PlainScreenPrintsStatusAndArms) {
  std::ostringstream out;
  std::unique_ptr<Screen> screen = MakePlainScreen(out);
  v1::ArmsView view;
  *view.add_arms() = Arm();
  SessionStatus status;
  status.link_up = true;
  status.selected_arm = "a2";
  screen->Draw(view, status);
  screen->Draw(view, status);
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("link up | arm a2"));
  EXPECT_THAT(text, HasSubstr("> ARM a2"));
  // Unchanged status is not repeated within a second.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
  EXPECT_EQ(screen->ReadKey(), -1);
}

}  // namespace
}  // namespace drc::console
