// libFuzzer target: every message drc-server decodes from a client, through the validation
// layer (server/convert.h) and, where it is accepted, the conversion to what the store keeps.
//
// Input: one byte choosing the message type, then the message's wire bytes. Beyond "no crash,
// no sanitizer report", it checks what the server relies on:
//   - a step that passes ValidateStep is stored as a row that, read back and sent to a client,
//     passes ValidateStep again and does not change on a second round trip;
//   - an accepted operator input becomes a finite core::OperatorSample;
//   - a filter that passes ValidateFilter converts without surprise.

#include <google/protobuf/util/message_differencer.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "proto/convert.h"
#include "server/convert.h"
#include "tests/fuzz/fuzz_support.h"

namespace drc::fuzz {
namespace {

namespace v1 = drc::v1;

enum Kind : uint8_t {
  kArmToServer = 0,
  kConsoleToServer = 1,
  kCommandArm = 2,
  kArmParameters = 3,
  kEpisodeFilter = 4,
  kKindCount = 5,
};

void CheckStep(const v1::StepRecord& step) {
  if (!server::ValidateStep(step).ok()) return;
  const v1::StepRecord stored = server::ToProto(server::ToRow(step));
  if (absl::Status again = server::ValidateStep(stored); !again.ok()) {
    Violated("an accepted step is refused as it reads back from the store: " + again.ToString() +
             "\n" + step.DebugString());
  }
  const v1::StepRecord twice = server::ToProto(server::ToRow(stored));
  if (!google::protobuf::util::MessageDifferencer::Equals(stored, twice)) {
    Violated("a stored step changes on its second round trip:\n" + stored.DebugString());
  }
}

void CheckArmToServer(const v1::ArmToServer& message) {
  switch (message.body_case()) {
    case v1::ArmToServer::kHello:
      (void)server::ValidateHello(message.hello());
      break;
    case v1::ArmToServer::kTelemetry:
      (void)server::ValidateTelemetry(message.telemetry());
      break;
    case v1::ArmToServer::kSteps:
      for (const v1::StepRecord& step : message.steps().steps()) CheckStep(step);
      break;
    case v1::ArmToServer::kEpisode: {
      const v1::EpisodeEvent& event = message.episode();
      if (!server::ValidateEpisodeEvent(event).ok()) break;
      if (event.has_start()) (void)server::ToRow(event.episode_id(), "arm-1", event.start());
      if (event.has_end()) (void)server::ToRow(event.episode_id(), event.end());
      break;
    }
    case v1::ArmToServer::kPolicyAck:
      (void)server::ValidateId("policy version", message.policy_ack().version());
      break;
    case v1::ArmToServer::kPong:
    case v1::ArmToServer::BODY_NOT_SET:
      break;
  }
}

void CheckOperatorInput(const v1::OperatorInput& input) {
  if (!server::ValidateOperatorInput(input).ok()) return;
  const core::OperatorSample sample = convert::FromProto(input);
  const core::Offset& d = sample.handle_displacement;
  const bool finite = d.translation_m.allFinite() && d.rotation_rad.allFinite() &&
                      std::isfinite(sample.gripper_opening) && std::isfinite(sample.decay_rate) &&
                      std::isfinite(sample.motion_scale);
  if (!finite)
    Violated("an accepted operator input has a non-finite value:\n" + input.DebugString());
}

template <typename Message>
bool Parse(const uint8_t* data, size_t size, Message* message) {
  return message->ParseFromArray(data, static_cast<int>(size));
}

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds;
  auto add = [&seeds](Kind kind, const google::protobuf::Message& message) {
    seeds.push_back(std::string(1, static_cast<char>(kind)) + message.SerializeAsString());
  };
  v1::ArmToServer hello;
  hello.mutable_hello()->set_arm_id("arm-1");
  hello.mutable_hello()->set_task("harvest");
  hello.mutable_hello()->set_object("raspberry");
  hello.mutable_hello()->set_control_period_s(0.1);
  hello.mutable_hello()->set_protocol_revision(1);
  add(kArmToServer, hello);
  v1::ArmToServer steps;
  v1::StepRecord* step = steps.mutable_steps()->add_steps();
  step->set_episode_id("arm-1-00ab-1");
  step->set_step_index(3);
  step->set_stamp_ns(1'700'000'000'000'000'000);
  step->mutable_observation()->add_image_features(0.5f);
  step->mutable_observation()->mutable_gripper_pose()->set_qw(1);
  step->mutable_observation()->mutable_gripper_pose()->set_z_m(0.2);
  step->mutable_policy_action()->mutable_pose()->set_qw(1);
  step->mutable_executed_action()->mutable_pose()->set_qw(1);
  step->mutable_offset()->set_dz_m(0.01);
  step->set_decay_factor(0.9);
  step->set_mode(v1::ARM_MODE_CORRECTING);
  step->set_method(v1::CORRECTION_METHOD_DRC);
  step->set_policy_version("v1");
  v1::CameraFrame* frame = step->mutable_observation()->add_frames();
  frame->set_camera("top");
  frame->set_width_px(2);
  frame->set_height_px(2);
  frame->set_jpeg(std::string("\xff\xd8\xff\xd9", 4));
  add(kArmToServer, steps);
  v1::ArmToServer start;
  start.mutable_episode()->set_episode_id("arm-1-00ab-1");
  start.mutable_episode()->mutable_start()->set_task("harvest");
  start.mutable_episode()->mutable_start()->set_method(v1::CORRECTION_METHOD_DRC);
  start.mutable_episode()->mutable_start()->set_decay_rate(0.1);
  add(kArmToServer, start);
  v1::ArmToServer end;
  end.mutable_episode()->set_episode_id("arm-1-00ab-1");
  end.mutable_episode()->mutable_end()->set_score(1);
  end.mutable_episode()->mutable_end()->set_outcome("success");
  add(kArmToServer, end);
  v1::ConsoleToServer input;
  input.mutable_input()->set_arm_id("arm-1");
  input.mutable_input()->set_input_seq(7);
  input.mutable_input()->set_pedal(true);
  input.mutable_input()->mutable_handle_displacement()->set_dx_m(0.02);
  input.mutable_input()->set_method(v1::CORRECTION_METHOD_DRC);
  input.mutable_input()->set_decay_rate(0.1);
  input.mutable_input()->set_motion_scale(1);
  add(kConsoleToServer, input);
  v1::CommandArmRequest command;
  command.set_arm_id("arm-1");
  command.mutable_episode()->set_command(v1::EpisodeCommand::COMMAND_START);
  command.mutable_episode()->set_method(v1::CORRECTION_METHOD_DRC);
  command.mutable_episode()->set_decay_rate(0.1);
  add(kCommandArm, command);
  v1::ArmParameters parameters;
  parameters.set_arm_id("arm-1");
  parameters.set_method(v1::CORRECTION_METHOD_ABSOLUTE);
  parameters.set_decay_rate(0.05);
  parameters.set_motion_scale(2);
  add(kArmParameters, parameters);
  v1::EpisodeFilter filter;
  filter.set_task("wipe");
  filter.set_round(2);
  filter.set_min_score(0.5);
  filter.add_episode_ids("arm-1-00ab-1");
  add(kEpisodeFilter, filter);
  return seeds;
}

}  // namespace
}  // namespace drc::fuzz

DRC_FUZZ_SEEDS(drc::fuzz::Seeds)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = drc::fuzz;
  if (size < 1) return 0;
  const uint8_t kind = data[0] % fz::kKindCount;
  ++data;
  --size;
  switch (kind) {
    case fz::kArmToServer: {
      drc::v1::ArmToServer message;
      if (fz::Parse(data, size, &message)) fz::CheckArmToServer(message);
      break;
    }
    case fz::kConsoleToServer: {
      drc::v1::ConsoleToServer message;
      if (fz::Parse(data, size, &message) && message.has_input())
        fz::CheckOperatorInput(message.input());
      break;
    }
    case fz::kCommandArm: {
      drc::v1::CommandArmRequest message;
      if (fz::Parse(data, size, &message)) (void)drc::server::ValidateCommandArm(message);
      break;
    }
    case fz::kArmParameters: {
      drc::v1::ArmParameters message;
      if (fz::Parse(data, size, &message)) (void)drc::server::ValidateArmParameters(message);
      break;
    }
    case fz::kEpisodeFilter: {
      drc::v1::EpisodeFilter message;
      if (fz::Parse(data, size, &message) && drc::server::ValidateFilter(message).ok()) {
        (void)drc::server::ToFilter(message);
      }
      break;
    }
  }
  return 0;
}
