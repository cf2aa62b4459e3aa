#include "server/convert.h"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <type_traits>

#include "absl/strings/str_cat.h"
#include "proto/limits.h"

namespace drc::server {
namespace {

absl::Status Invalid(const std::string& message) { return absl::InvalidArgumentError(message); }

bool IdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

absl::Status CheckIdChars(const std::string& what, const std::string& id, size_t max_length) {
  if (id.empty()) return Invalid(absl::StrCat(what, " is empty"));
  if (id.size() > max_length) {
    return Invalid(absl::StrCat(what, " is ", id.size(), " characters; the limit is ", max_length));
  }
  for (char c : id) {
    if (!IdChar(c)) {
      return Invalid(absl::StrCat(what, " '", id.substr(0, 64), "' has a character outside ",
                                  "[A-Za-z0-9_.-]"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckFinite(const std::string& what, double v) {
  if (!std::isfinite(v)) return Invalid(absl::StrCat(what, " is not finite"));
  return absl::OkStatus();
}

absl::Status CheckText(const std::string& what, const std::string& text) {
  if (text.size() > kMaxTextLength) {
    return Invalid(
        absl::StrCat(what, " is ", text.size(), " bytes; the limit is ", kMaxTextLength));
  }
  return absl::OkStatus();
}

absl::Status CheckPose(const std::string& what, const v1::Pose& p) {
  for (double v : {p.x_m(), p.y_m(), p.z_m(), p.qw(), p.qx(), p.qy(), p.qz()}) {
    if (!std::isfinite(v)) return Invalid(absl::StrCat(what, " has a non-finite value"));
  }
  double norm = std::sqrt(p.qw() * p.qw() + p.qx() * p.qx() + p.qy() * p.qy() + p.qz() * p.qz());
  if (std::abs(norm - 1.0) > 0.1) {
    return Invalid(absl::StrCat(what, " has a quaternion of norm ", norm, " (must be near 1)"));
  }
  return absl::OkStatus();
}

absl::Status CheckAction(const std::string& what, bool present, const v1::GripperAction& a) {
  if (!present) return absl::OkStatus();
  if (a.has_pose()) {
    absl::Status s = CheckPose(absl::StrCat(what, ".pose"), a.pose());
    if (!s.ok()) return s;
  }
  return CheckFinite(absl::StrCat(what, ".gripper_opening"), a.gripper_opening());
}

absl::Status CheckOffset(const std::string& what, const v1::Offset6& o) {
  for (double v : {o.dx_m(), o.dy_m(), o.dz_m(), o.rx_rad(), o.ry_rad(), o.rz_rad()}) {
    if (!std::isfinite(v)) return Invalid(absl::StrCat(what, " has a non-finite value"));
  }
  return absl::OkStatus();
}

absl::Status CheckEnum(const std::string& what, int value, int max) {
  if (value < 0 || value > max) return Invalid(absl::StrCat(what, " ", value, " is not defined"));
  return absl::OkStatus();
}

// A task names what an arm does and what its episodes are trained on (harvest, wipe, or a real
// cell's own task); free text, but never empty.
absl::Status CheckTask(const char* what, const std::string& task) {
  if (absl::Status text = CheckText(what, task); !text.ok()) return text;
  if (task.empty()) {
    return Invalid(
        absl::StrCat(what, " is empty: name the arm's task (drc-arm --task, e.g. harvest)"));
  }
  return absl::OkStatus();
}

storage::PoseValue ToValue(const v1::Pose& p) {
  if (p.qw() == 0 && p.qx() == 0 && p.qy() == 0 && p.qz() == 0) {
    storage::PoseValue identity;
    identity.x_m = p.x_m();
    identity.y_m = p.y_m();
    identity.z_m = p.z_m();
    return identity;
  }
  return {p.x_m(), p.y_m(), p.z_m(), p.qw(), p.qx(), p.qy(), p.qz()};
}

storage::ActionValue ToValue(const v1::GripperAction& a) {
  return {ToValue(a.pose()), a.gripper_opening()};
}

void ToProto(const storage::PoseValue& p, v1::Pose* out) {
  out->set_x_m(p.x_m);
  out->set_y_m(p.y_m);
  out->set_z_m(p.z_m);
  out->set_qw(p.qw);
  out->set_qx(p.qx);
  out->set_qy(p.qy);
  out->set_qz(p.qz);
}

void ToProto(const storage::ActionValue& a, v1::GripperAction* out) {
  ToProto(a.pose, out->mutable_pose());
  out->set_gripper_opening(a.gripper_opening);
}

storage::OffsetValue ToValue(const v1::Offset6& o) {
  return {o.dx_m(), o.dy_m(), o.dz_m(), o.rx_rad(), o.ry_rad(), o.rz_rad()};
}

void ToProto(const storage::OffsetValue& o, v1::Offset6* out) {
  out->set_dx_m(o.dx_m);
  out->set_dy_m(o.dy_m);
  out->set_dz_m(o.dz_m);
  out->set_rx_rad(o.rx_rad);
  out->set_ry_rad(o.ry_rad);
  out->set_rz_rad(o.rz_rad);
}

uint32_t SafetyFlagsOf(const v1::SafetyReport& r) {
  return (r.input_rejected_non_finite() ? storage::kSafetyInputRejectedNonFinite : 0) |
         (r.offset_translation_clamped() ? storage::kSafetyOffsetTranslationClamped : 0) |
         (r.offset_rotation_clamped() ? storage::kSafetyOffsetRotationClamped : 0) |
         (r.speed_clamped() ? storage::kSafetySpeedClamped : 0) |
         (r.workspace_clamped() ? storage::kSafetyWorkspaceClamped : 0);
}

void SafetyFlagsToProto(uint32_t flags, v1::SafetyReport* out) {
  out->set_input_rejected_non_finite(flags & storage::kSafetyInputRejectedNonFinite);
  out->set_offset_translation_clamped(flags & storage::kSafetyOffsetTranslationClamped);
  out->set_offset_rotation_clamped(flags & storage::kSafetyOffsetRotationClamped);
  out->set_speed_clamped(flags & storage::kSafetySpeedClamped);
  out->set_workspace_clamped(flags & storage::kSafetyWorkspaceClamped);
}

#define DRC_CHECK_OK(expr)                   \
  do {                                       \
    absl::Status drc_check_ = (expr);        \
    if (!drc_check_.ok()) return drc_check_; \
  } while (false)

}  // namespace

absl::Status ValidateArmId(const std::string& arm_id) { return CheckIdChars("arm_id", arm_id, 64); }

absl::Status ValidateId(const std::string& what, const std::string& id) {
  return CheckIdChars(what, id, kMaxIdLength);
}

absl::Status ValidateHello(const v1::ArmHello& hello) {
  DRC_CHECK_OK(ValidateArmId(hello.arm_id()));
  DRC_CHECK_OK(CheckText("backend", hello.backend()));
  DRC_CHECK_OK(CheckTask("task", hello.task()));
  DRC_CHECK_OK(CheckText("object", hello.object()));
  if (hello.capabilities_size() > 64) return Invalid("more than 64 capabilities");
  for (const std::string& c : hello.capabilities()) DRC_CHECK_OK(CheckText("capability", c));
  if (!hello.policy_version().empty())
    DRC_CHECK_OK(ValidateId("policy_version", hello.policy_version()));
  DRC_CHECK_OK(CheckFinite("control_period_s", hello.control_period_s()));
  if (hello.control_period_s() < 0 || hello.control_period_s() > 10) {
    return Invalid("control_period_s must be in [0, 10]");
  }
  DRC_CHECK_OK(CheckEnum("clock", hello.clock(), 2));
  if (hello.protocol_revision() > 1) {
    return Invalid(absl::StrCat("protocol revision ", hello.protocol_revision(),
                                " is newer than this server's (1)"));
  }
  return absl::OkStatus();
}

absl::Status ValidateTelemetry(const v1::Telemetry& t) {
  DRC_CHECK_OK(CheckEnum("mode", t.mode(), 5));
  DRC_CHECK_OK(CheckEnum("method", t.method(), 3));
  if (t.has_pose()) DRC_CHECK_OK(CheckPose("telemetry.pose", t.pose()));
  DRC_CHECK_OK(CheckFinite("gripper_opening", t.gripper_opening()));
  DRC_CHECK_OK(CheckOffset("telemetry.offset", t.offset()));
  DRC_CHECK_OK(CheckFinite("decay_factor", t.decay_factor()));
  DRC_CHECK_OK(CheckAction("policy_action", t.has_policy_action(), t.policy_action()));
  DRC_CHECK_OK(CheckAction("executed_action", t.has_executed_action(), t.executed_action()));
  if (!t.episode_id().empty()) DRC_CHECK_OK(ValidateId("episode_id", t.episode_id()));
  DRC_CHECK_OK(CheckText("policy_version", t.policy_version()));
  DRC_CHECK_OK(CheckFinite("link.round_trip_s", t.link().round_trip_s()));
  DRC_CHECK_OK(CheckFinite("last_score", t.last_score()));
  DRC_CHECK_OK(CheckFinite("arm_time_s", t.arm_time_s()));
  if (t.awaiting_input() && t.clock_step() == 0) {
    return Invalid("awaiting_input needs the clock_step it awaits (lockstep steps count from 1)");
  }
  if (t.has_ground_truth()) {
    const v1::SimGroundTruth& g = t.ground_truth();
    DRC_CHECK_OK(CheckFinite("ground_truth.task_error_m", g.task_error_m()));
    DRC_CHECK_OK(CheckFinite("ground_truth.progress", g.progress()));
    DRC_CHECK_OK(CheckText("ground_truth.phase", g.phase()));
  }
  if (t.frames_size() > limits::kMaxFramesPerStep) return Invalid("too many camera frames");
  for (const v1::CameraFrame& f : t.frames()) {
    if (f.jpeg().size() > limits::kMaxJpegBytes) return Invalid("a camera frame exceeds 4 MiB");
  }
  return absl::OkStatus();
}

absl::Status ValidateStep(const v1::StepRecord& s) {
  DRC_CHECK_OK(ValidateId("episode_id", s.episode_id()));
  if (s.step_index() > kMaxStepIndex) {
    return Invalid(absl::StrCat("step_index ", s.step_index(), " is beyond any episode (at most ",
                                kMaxStepIndex, "; a negative index sent as unsigned?)"));
  }
  const v1::Observation& o = s.observation();
  if (o.image_features_size() > kMaxImageFeatures) {
    return Invalid(absl::StrCat("step ", s.step_index(), ": ", o.image_features_size(),
                                " image features; the limit is ", kMaxImageFeatures));
  }
  for (float f : o.image_features()) {
    if (!std::isfinite(f)) {
      return Invalid(absl::StrCat("step ", s.step_index(), ": an image feature is not finite"));
    }
  }
  if (o.has_gripper_pose()) DRC_CHECK_OK(CheckPose("observation.gripper_pose", o.gripper_pose()));
  DRC_CHECK_OK(CheckFinite("observation.gripper_opening", o.gripper_opening()));
  if (o.frames_size() > limits::kMaxFramesPerStep)
    return Invalid("too many camera frames in a step");
  for (const v1::CameraFrame& f : o.frames()) {
    DRC_CHECK_OK(CheckIdChars("camera", f.camera(), 32));
    if (f.jpeg().size() > limits::kMaxJpegBytes) return Invalid("a camera frame exceeds 4 MiB");
  }
  DRC_CHECK_OK(CheckAction("policy_action", s.has_policy_action(), s.policy_action()));
  DRC_CHECK_OK(CheckOffset("offset", s.offset()));
  DRC_CHECK_OK(CheckFinite("decay_factor", s.decay_factor()));
  if (s.decay_factor() < 0 || s.decay_factor() > 1.0 + 1e-9) {
    return Invalid(absl::StrCat("step ", s.step_index(), ": decay_factor ", s.decay_factor(),
                                " is outside [0, 1]"));
  }
  DRC_CHECK_OK(CheckAction("executed_action", s.has_executed_action(), s.executed_action()));
  DRC_CHECK_OK(CheckEnum("mode", s.mode(), 5));
  DRC_CHECK_OK(CheckEnum("method", s.method(), 3));
  if (!s.policy_version().empty()) DRC_CHECK_OK(ValidateId("policy_version", s.policy_version()));
  return absl::OkStatus();
}

absl::Status ValidateEpisodeEvent(const v1::EpisodeEvent& e) {
  DRC_CHECK_OK(ValidateId("episode_id", e.episode_id()));
  if (e.has_start()) {
    const v1::EpisodeStart& s = e.start();
    DRC_CHECK_OK(CheckTask("episode start task", s.task()));
    DRC_CHECK_OK(CheckText("object", s.object()));
    DRC_CHECK_OK(CheckText("label", s.label()));
    if (!s.policy_version().empty()) DRC_CHECK_OK(ValidateId("policy_version", s.policy_version()));
    DRC_CHECK_OK(CheckEnum("method", s.method(), 3));
    DRC_CHECK_OK(CheckEnum("dataset_tag", s.dataset_tag(), 3));
    DRC_CHECK_OK(CheckFinite("decay_rate", s.decay_rate()));
    if (s.decay_rate() < 0 || s.decay_rate() >= 1) return Invalid("decay_rate must be in [0, 1)");
    if (s.round() < 0 || s.round() > 1000) return Invalid("round must be in [0, 1000]");
  } else if (e.has_end()) {
    const v1::EpisodeEnd& end = e.end();
    DRC_CHECK_OK(CheckFinite("score", end.score()));
    if (end.score() < 0 || end.score() > 1) return Invalid("score must be in [0, 1]");
    DRC_CHECK_OK(CheckText("outcome", end.outcome()));
    DRC_CHECK_OK(CheckText("failure", end.failure()));
  } else {
    return Invalid("episode event has neither start nor end");
  }
  return absl::OkStatus();
}

absl::Status ValidateOperatorInput(const v1::OperatorInput& in) {
  DRC_CHECK_OK(ValidateArmId(in.arm_id()));
  DRC_CHECK_OK(CheckOffset("handle_displacement", in.handle_displacement()));
  const v1::Offset6& d = in.handle_displacement();
  if (std::hypot(d.dx_m(), d.dy_m(), d.dz_m()) > 10.0) {
    return Invalid("handle_displacement translation exceeds 10 m");
  }
  if (std::hypot(d.rx_rad(), d.ry_rad(), d.rz_rad()) > 2 * M_PI) {
    return Invalid("handle_displacement rotation exceeds 2 pi rad");
  }
  DRC_CHECK_OK(CheckFinite("gripper_opening", in.gripper_opening()));
  if (in.has_gripper() && (in.gripper_opening() < 0 || in.gripper_opening() > 1)) {
    return Invalid("gripper_opening must be in [0, 1]");
  }
  DRC_CHECK_OK(CheckEnum("method", in.method(), 3));
  DRC_CHECK_OK(CheckFinite("decay_rate", in.decay_rate()));
  if (in.decay_rate() < 0 || in.decay_rate() >= 1) return Invalid("decay_rate must be in [0, 1)");
  DRC_CHECK_OK(CheckFinite("motion_scale", in.motion_scale()));
  if (in.motion_scale() < 0 || in.motion_scale() > 10) {
    return Invalid("motion_scale must be in [0, 10] (0 keeps the arm's)");
  }
  return absl::OkStatus();
}

absl::Status ValidateCommandArm(const v1::CommandArmRequest& request) {
  DRC_CHECK_OK(ValidateArmId(request.arm_id()));
  if (request.has_mode()) {
    const v1::ModeCommand& m = request.mode();
    if (m.command() == v1::ModeCommand::COMMAND_UNSPECIFIED) {
      return Invalid("mode command is UNSPECIFIED");
    }
    if (!v1::ModeCommand::Command_IsValid(m.command())) {
      return Invalid(absl::StrCat("mode command ", m.command(),
                                  " is not defined (HOLD, RESUME, ESTOP or RESET_ESTOP)"));
    }
    return CheckText("mode reason", m.reason());
  }
  if (request.has_episode()) {
    const v1::EpisodeCommand& e = request.episode();
    if (e.command() == v1::EpisodeCommand::COMMAND_UNSPECIFIED) {
      return Invalid("episode command is UNSPECIFIED");
    }
    if (!v1::EpisodeCommand::Command_IsValid(e.command())) {
      return Invalid(
          absl::StrCat("episode command ", e.command(), " is not defined (START or ABORT)"));
    }
    if (!v1::CorrectionMethod_IsValid(e.method())) {
      return Invalid(
          absl::StrCat("episode method ", e.method(), " is not a defined CorrectionMethod"));
    }
    if (!v1::DatasetTag_IsValid(e.dataset_tag())) {
      return Invalid(
          absl::StrCat("episode dataset_tag ", e.dataset_tag(), " is not a defined DatasetTag"));
    }
    if (!std::isfinite(e.decay_rate()) || e.decay_rate() < 0 || e.decay_rate() >= 1) {
      return Invalid("decay_rate must be in [0, 1)");
    }
    if (!std::isfinite(e.time_limit_s()) || e.time_limit_s() < 0 || e.time_limit_s() > 3600) {
      return Invalid("time_limit_s must be in [0, 3600]");
    }
    DRC_CHECK_OK(CheckText("episode object", e.object()));
    return CheckText("episode label", e.label());
  }
  return Invalid("CommandArmRequest needs a mode or an episode command");
}

absl::Status ValidateArmParameters(const v1::ArmParameters& p) {
  DRC_CHECK_OK(ValidateArmId(p.arm_id()));
  if (p.method() < v1::CORRECTION_METHOD_DRC || p.method() > v1::CORRECTION_METHOD_TELEOP) {
    return Invalid("method must be DRC, ABSOLUTE or TELEOP");
  }
  if (!std::isfinite(p.decay_rate()) || p.decay_rate() < 0 || p.decay_rate() >= 1) {
    return Invalid(absl::StrCat("decay_rate ", p.decay_rate(), " is outside [0, 1)"));
  }
  if (!std::isfinite(p.motion_scale()) || p.motion_scale() <= 0 || p.motion_scale() > 10) {
    return Invalid(absl::StrCat("motion_scale ", p.motion_scale(), " is outside (0, 10]"));
  }
  return absl::OkStatus();
}

// One conversion per kind of storage/step_fields.def, each way. `wire` is the StepRecord
// accessor (getter) or its setter / mutable accessor; `value` the StepRow member.
#define DRC_STEP_FROM_WIRE_Text(wire, value) value = wire;
#define DRC_STEP_FROM_WIRE_Int(wire, value) value = wire;
#define DRC_STEP_FROM_WIRE_Real(wire, value) value = wire;
#define DRC_STEP_FROM_WIRE_Bool(wire, value) value = wire;
#define DRC_STEP_FROM_WIRE_Enum(wire, value) value = wire;
#define DRC_STEP_FROM_WIRE_Floats(wire, value) value.assign(wire.begin(), wire.end());
#define DRC_STEP_FROM_WIRE_Pose(wire, value) value = ToValue(wire);
#define DRC_STEP_FROM_WIRE_Action(wire, value) value = ToValue(wire);
#define DRC_STEP_FROM_WIRE_Offset(wire, value) value = ToValue(wire);
#define DRC_STEP_FROM_WIRE_SafetyFlags(wire, value) value = SafetyFlagsOf(wire);
#define DRC_STEP_FROM_WIRE_Segment(wire, value)

#define DRC_STEP_TO_WIRE_Text(get, set, value) set(value);
#define DRC_STEP_TO_WIRE_Int(get, set, value) set(value);
#define DRC_STEP_TO_WIRE_Real(get, set, value) set(value);
#define DRC_STEP_TO_WIRE_Bool(get, set, value) set(value);
#define DRC_STEP_TO_WIRE_Enum(get, set, value) set(static_cast<std::decay_t<decltype(get)>>(value));
#define DRC_STEP_TO_WIRE_Floats(get, set, value) set->Add(value.begin(), value.end());
#define DRC_STEP_TO_WIRE_Pose(get, set, value) ToProto(value, set);
#define DRC_STEP_TO_WIRE_Action(get, set, value) ToProto(value, set);
#define DRC_STEP_TO_WIRE_Offset(get, set, value) ToProto(value, set);
#define DRC_STEP_TO_WIRE_SafetyFlags(get, set, value) SafetyFlagsToProto(value, set);
#define DRC_STEP_TO_WIRE_Segment(get, set, value)

storage::StepRow ToRow(const v1::StepRecord& s) {
  storage::StepRow row;
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) \
  DRC_STEP_FROM_WIRE_##kind(s.wire_get, row.member)
#include "storage/step_fields.def"
  for (const v1::CameraFrame& f : s.observation().frames()) {
    row.frames.push_back({f.camera(), f.width_px(), f.height_px(), f.jpeg()});
  }
  return row;
}

v1::StepRecord ToProto(const storage::StepRow& row) {
  v1::StepRecord s;
#define DRC_STEP_FIELD(member, column, kind, unit, wire_get, wire_set) \
  DRC_STEP_TO_WIRE_##kind(s.wire_get, s.wire_set, row.member)
#include "storage/step_fields.def"
  for (const storage::FrameValue& f : row.frames) {
    v1::CameraFrame* frame = s.mutable_observation()->add_frames();
    frame->set_camera(f.camera);
    frame->set_width_px(f.width_px);
    frame->set_height_px(f.height_px);
    frame->set_jpeg(f.jpeg);
  }
  return s;
}

storage::EpisodeStartRow ToRow(const std::string& episode_id, const std::string& arm_id,
                               const v1::EpisodeStart& s) {
  storage::EpisodeStartRow row;
  row.episode_id = episode_id;
  row.arm_id = arm_id;
  row.task = s.task();
  row.object = s.object();
  row.policy_version = s.policy_version();
  row.method = s.method();
  row.decay_rate = s.decay_rate();
  row.dataset_tag = s.dataset_tag();
  row.round = s.round();
  row.seed = s.seed();
  row.start_ns = s.start_ns();
  row.label = s.label();
  return row;
}

storage::EpisodeEndRow ToRow(const std::string& episode_id, const v1::EpisodeEnd& e) {
  storage::EpisodeEndRow row;
  row.episode_id = episode_id;
  row.score = e.score();
  row.reported_step_count = e.step_count();
  row.reported_intervention_steps = e.intervention_steps();
  row.end_ns = e.end_ns();
  row.outcome = e.outcome();
  row.failure = e.failure();
  return row;
}

v1::EpisodeSummary ToProto(const storage::EpisodeRow& e) {
  v1::EpisodeSummary s;
  s.set_episode_id(e.start.episode_id);
  s.set_arm_id(e.start.arm_id);
  s.set_task(e.start.task);
  s.set_object(e.start.object);
  s.set_policy_version(e.start.policy_version);
  s.set_method(static_cast<v1::CorrectionMethod>(e.start.method));
  s.set_decay_rate(e.start.decay_rate);
  s.set_dataset_tag(static_cast<v1::DatasetTag>(e.start.dataset_tag));
  s.set_round(e.start.round);
  s.set_seed(e.start.seed);
  s.set_label(e.start.label);
  s.set_score(e.ended ? e.score : -1);
  s.set_outcome(e.outcome);
  s.set_step_count(e.step_count);
  s.set_intervention_steps(e.intervention_steps);
  s.set_intervention_rate(e.intervention_rate());
  s.set_start_ns(e.start.start_ns);
  s.set_end_ns(e.end_ns);
  s.set_ended(e.ended);
  s.set_operator_outcome(e.operator_outcome);
  s.set_outcome_score(e.ended ? e.outcome_score : -1);
  s.set_held_steps(e.held_steps);
  s.set_decaying_steps(e.decaying_steps);
  s.set_takeover_steps(e.takeover_steps);
  s.set_failure(e.failure);
  return s;
}

absl::Status ValidateFilter(const v1::EpisodeFilter& f) {
  if (f.episode_ids_size() > 10000) return Invalid("more than 10000 episode ids in a filter");
  for (const std::string& id : f.episode_ids()) DRC_CHECK_OK(ValidateId("episode_id", id));
  if (!f.arm_id().empty()) DRC_CHECK_OK(ValidateArmId(f.arm_id()));
  DRC_CHECK_OK(CheckText("task", f.task()));
  DRC_CHECK_OK(CheckText("object", f.object()));
  DRC_CHECK_OK(CheckText("policy_version", f.policy_version()));
  DRC_CHECK_OK(CheckText("label", f.label()));
  DRC_CHECK_OK(CheckEnum("method", f.method(), 3));
  DRC_CHECK_OK(CheckEnum("dataset_tag", f.dataset_tag(), 3));
  if (f.has_min_score()) DRC_CHECK_OK(CheckFinite("min_score", f.min_score()));
  if (f.has_max_score()) DRC_CHECK_OK(CheckFinite("max_score", f.max_score()));
  if (f.has_min_outcome_score()) {
    DRC_CHECK_OK(CheckFinite("min_outcome_score", f.min_outcome_score()));
  }
  return absl::OkStatus();
}

storage::EpisodeFilter ToFilter(const v1::EpisodeFilter& f) {
  storage::EpisodeFilter out;
  out.episode_ids.assign(f.episode_ids().begin(), f.episode_ids().end());
  out.arm_id = f.arm_id();
  out.task = f.task();
  out.object = f.object();
  out.policy_version = f.policy_version();
  out.method = f.method();
  out.dataset_tag = f.dataset_tag();
  if (f.has_round()) out.round = f.round();
  if (f.has_min_score()) out.min_score = f.min_score();
  if (f.has_max_score()) out.max_score = f.max_score();
  if (f.has_min_outcome_score()) out.min_outcome_score = f.min_outcome_score();
  out.label = f.label();
  out.ended_only = f.ended_only();
  return out;
}

v1::PolicyInfo ToProto(const storage::PolicyRow& p) {
  v1::PolicyInfo info;
  info.set_version(p.version);
  info.set_parent_version(p.parent_version);
  info.set_training_job_id(p.training_job_id);
  info.set_sha256_hex(p.sha256_hex);
  info.set_size_bytes(p.size_bytes);
  info.set_model(p.model);
  info.set_task(p.task);
  info.set_created_ns(p.created_ns);
  for (const auto& [k, v] : p.metrics) (*info.mutable_metrics())[k] = v;
  return info;
}

storage::JobRow ToRow(const v1::TrainingJob& j) {
  storage::JobRow row;
  row.job_id = j.job_id();
  row.state = j.state();
  row.trigger = j.trigger();
  row.task = j.task();
  row.base_policy_version = j.base_policy_version();
  row.deploy_on_success = j.deploy_on_success();
  {
    auto ignored = google::protobuf::util::MessageToJsonString(j.dataset(), &row.dataset_json);
    (void)ignored;
  }
  {
    auto ignored = google::protobuf::util::MessageToJsonString(j.config(), &row.config_json);
    (void)ignored;
  }
  row.epoch = j.progress().epoch();
  row.total_epochs = j.progress().total_epochs();
  row.loss = j.progress().loss();
  row.eta_s = j.progress().eta_s();
  row.result_policy_version = j.result_policy_version();
  row.error = j.error();
  row.created_ns = j.created_ns();
  row.started_ns = j.started_ns();
  row.finished_ns = j.finished_ns();
  return row;
}

v1::TrainingJob ToProto(const storage::JobRow& row) {
  v1::TrainingJob j;
  j.set_job_id(row.job_id);
  j.set_state(static_cast<v1::JobState>(row.state));
  j.set_trigger(row.trigger);
  j.set_task(row.task);
  j.set_base_policy_version(row.base_policy_version);
  j.set_deploy_on_success(row.deploy_on_success);
  {
    auto ignored =
        google::protobuf::util::JsonStringToMessage(row.dataset_json, j.mutable_dataset());
    (void)ignored;
  }
  {
    auto ignored = google::protobuf::util::JsonStringToMessage(row.config_json, j.mutable_config());
    (void)ignored;
  }
  j.mutable_progress()->set_epoch(row.epoch);
  j.mutable_progress()->set_total_epochs(row.total_epochs);
  j.mutable_progress()->set_loss(row.loss);
  j.mutable_progress()->set_eta_s(row.eta_s);
  j.set_result_policy_version(row.result_policy_version);
  j.set_error(row.error);
  j.set_created_ns(row.created_ns);
  j.set_started_ns(row.started_ns);
  j.set_finished_ns(row.finished_ns);
  return j;
}

}  // namespace drc::server
