#include "server/convert.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proto/fill_every_field.h"

namespace drc::server {
namespace {

v1::StepRecord GoodStep() {
  v1::StepRecord s;
  s.set_episode_id("arm-1-00ab-3");
  s.set_step_index(4);
  s.set_stamp_ns(123);
  s.mutable_observation()->add_image_features(0.25f);
  s.mutable_observation()->mutable_gripper_pose()->set_qw(1);
  s.mutable_observation()->mutable_gripper_pose()->set_x_m(0.4);
  s.mutable_policy_action()->mutable_pose()->set_qw(1);
  s.mutable_executed_action()->mutable_pose()->set_qz(1);
  s.mutable_executed_action()->set_gripper_opening(0.3);
  s.mutable_offset()->set_dx_m(0.01);
  s.set_decay_factor(0.8);
  s.set_pedal_held(true);
  s.set_mode(v1::ARM_MODE_CORRECTING);
  s.set_method(v1::CORRECTION_METHOD_DRC);
  s.set_policy_version("v2");
  s.mutable_safety()->set_speed_clamped(true);
  return s;
}

TEST(ValidateTest, IdsAreBounded) {
  EXPECT_TRUE(ValidateArmId("arm-1.left_2").ok());
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateArmId("")));
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateArmId("arm 1")));
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateArmId(std::string(65, 'a'))));
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateId("episode_id", "a/b")));
}

TEST(ValidateTest, StepsNeedFiniteValuesAndUnitQuaternions) {
  EXPECT_TRUE(ValidateStep(GoodStep()).ok());
  v1::StepRecord nan = GoodStep();
  nan.mutable_offset()->set_ry_rad(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateStep(nan)));
  v1::StepRecord inf = GoodStep();
  inf.mutable_observation()->set_image_features(0, std::numeric_limits<float>::infinity());
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateStep(inf)));
  v1::StepRecord quat = GoodStep();
  quat.mutable_executed_action()->mutable_pose()->set_qz(3);
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateStep(quat)));
  v1::StepRecord decay = GoodStep();
  decay.set_decay_factor(1.5);
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateStep(decay)));
  v1::StepRecord mode = GoodStep();
  mode.set_mode(static_cast<v1::ArmMode>(42));
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateStep(mode)));
  v1::StepRecord negative = GoodStep();
  negative.set_step_index(static_cast<uint32_t>(-1));  // what -1 becomes on the wire
  const absl::Status refused = ValidateStep(negative);
  EXPECT_TRUE(absl::IsInvalidArgument(refused));
  EXPECT_NE(refused.message().find("4294967295 is beyond any episode"), std::string::npos)
      << refused;
  v1::StepRecord last = GoodStep();
  last.set_step_index(kMaxStepIndex);
  EXPECT_TRUE(ValidateStep(last).ok());
}

TEST(ValidateTest, OperatorInputAndParameters) {
  v1::OperatorInput in;
  in.set_arm_id("arm-1");
  in.mutable_handle_displacement()->set_dx_m(0.02);
  EXPECT_TRUE(ValidateOperatorInput(in).ok());
  in.mutable_handle_displacement()->set_dx_m(std::nan(""));
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateOperatorInput(in)));
  in.mutable_handle_displacement()->set_dx_m(0);
  in.set_decay_rate(1.0);
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateOperatorInput(in)));

  v1::ArmParameters p;
  p.set_arm_id("arm-1");
  p.set_method(v1::CORRECTION_METHOD_DRC);
  p.set_decay_rate(0.1);
  p.set_motion_scale(1.0);
  EXPECT_TRUE(ValidateArmParameters(p).ok());
  p.set_motion_scale(0);
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateArmParameters(p)));
}

TEST(ValidateTest, ArmCommandsAreDefinedAndInRange) {
  v1::CommandArmRequest command;
  command.set_arm_id("arm-1");
  EXPECT_EQ(ValidateCommandArm(command).code(), absl::StatusCode::kInvalidArgument);  // neither
  command.mutable_mode()->set_command(v1::ModeCommand::COMMAND_HOLD);
  EXPECT_TRUE(ValidateCommandArm(command).ok());
  command.mutable_mode()->set_command(static_cast<v1::ModeCommand::Command>(99));
  const absl::Status undefined = ValidateCommandArm(command);
  EXPECT_EQ(undefined.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(undefined.message().find("not defined"), absl::string_view::npos) << undefined;
  command.mutable_episode()->set_command(v1::EpisodeCommand::COMMAND_START);
  EXPECT_TRUE(ValidateCommandArm(command).ok());
  command.mutable_episode()->set_decay_rate(1.0);
  EXPECT_EQ(ValidateCommandArm(command).code(), absl::StatusCode::kInvalidArgument);
  command.mutable_episode()->set_decay_rate(0.1);
  command.mutable_episode()->set_label(std::string(kMaxTextLength + 1, 'x'));
  EXPECT_EQ(ValidateCommandArm(command).code(), absl::StatusCode::kInvalidArgument);
  command.mutable_episode()->clear_label();
  command.set_arm_id("arm 1");
  EXPECT_EQ(ValidateCommandArm(command).code(), absl::StatusCode::kInvalidArgument);
}

TEST(ValidateTest, AnArmAndItsEpisodesNameATask) {
  v1::ArmHello hello;
  hello.set_arm_id("arm-1");
  hello.set_task("harvest");
  EXPECT_TRUE(ValidateHello(hello).ok());
  hello.set_task("");
  const absl::Status refused = ValidateHello(hello);
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("drc-arm --task"), std::string::npos) << refused;
  v1::EpisodeEvent event;
  event.set_episode_id("ep-1");
  event.mutable_start()->set_task("");
  EXPECT_EQ(ValidateEpisodeEvent(event).code(), absl::StatusCode::kInvalidArgument);
  event.mutable_start()->set_task("pick_place");  // a real cell's own task is free text
  EXPECT_TRUE(ValidateEpisodeEvent(event).ok());
}

TEST(ConvertTest, StepsRoundTripThroughStorageRows) {
  v1::StepRecord s = GoodStep();
  v1::StepRecord back = ToProto(ToRow(s));
  EXPECT_EQ(back.episode_id(), s.episode_id());
  EXPECT_EQ(back.step_index(), 4u);
  EXPECT_FLOAT_EQ(back.observation().image_features(0), 0.25f);
  EXPECT_DOUBLE_EQ(back.observation().gripper_pose().x_m(), 0.4);
  EXPECT_DOUBLE_EQ(back.executed_action().pose().qz(), 1);
  EXPECT_DOUBLE_EQ(back.executed_action().gripper_opening(), 0.3);
  EXPECT_DOUBLE_EQ(back.offset().dx_m(), 0.01);
  EXPECT_DOUBLE_EQ(back.decay_factor(), 0.8);
  EXPECT_TRUE(back.pedal_held());
  EXPECT_EQ(back.mode(), v1::ARM_MODE_CORRECTING);
  EXPECT_EQ(back.method(), v1::CORRECTION_METHOD_DRC);
  EXPECT_EQ(back.policy_version(), "v2");
  EXPECT_TRUE(back.safety().speed_clamped());
  EXPECT_FALSE(back.safety().workspace_clamped());
}

// The step record table (storage/step_fields.def) covers the wire message: a StepRecord with
// every field set survives StepRecord -> StepRow -> StepRecord unchanged. A field added to the
// proto without its line in the table is dropped here, and this fails naming it.
// storage/step_fields_test.cc checks the same table against the schema and the store.
TEST(ConvertTest, EveryStepRecordFieldHasALineInTheStepTable) {
  v1::StepRecord sent;
  int next = 1;
  testing::FillEveryField(&sent, &next);
  ASSERT_GT(sent.observation().frames_size(), 0);
  const v1::StepRecord back = ToProto(ToRow(sent));
  google::protobuf::util::MessageDifferencer differ;
  std::string differences;
  differ.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differ.Compare(sent, back)) << differences;
}

TEST(ConvertTest, JobsRoundTripIncludingDatasetAndConfig) {
  v1::TrainingJob j;
  j.set_job_id("job-3");
  j.set_state(v1::JOB_STATE_RUNNING);
  j.mutable_dataset()->add_demo_episode_ids("d1");
  j.mutable_dataset()->add_corrected_episode_ids("c1");
  j.mutable_config()->set_model("mlp");
  j.mutable_config()->set_epochs(7);
  j.mutable_progress()->set_loss(0.5);
  v1::TrainingJob back = ToProto(ToRow(j));
  EXPECT_EQ(back.job_id(), "job-3");
  EXPECT_EQ(back.state(), v1::JOB_STATE_RUNNING);
  EXPECT_EQ(back.dataset().corrected_episode_ids(0), "c1");
  EXPECT_EQ(back.config().model(), "mlp");
  EXPECT_EQ(back.config().epochs(), 7u);
  EXPECT_DOUBLE_EQ(back.progress().loss(), 0.5);
}

}  // namespace
}  // namespace drc::server
