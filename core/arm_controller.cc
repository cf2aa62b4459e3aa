#include "core/arm_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/status_macros.h"

namespace drc::core {

absl::Status ControllerConfig::Validate() const {
  if (!std::isfinite(period_s) || period_s <= 0.0 || period_s > 1.0) {
    return absl::InvalidArgumentError("control period must be in (0, 1] s");
  }
  if (stale_input_timeout_ns <= 0) {
    return absl::InvalidArgumentError("stale-input timeout must be positive");
  }
  if (!(initial_params.decay_rate >= 0.0 && initial_params.decay_rate < 1.0)) {
    return absl::InvalidArgumentError("decay rate must be in [0, 1)");
  }
  if (!(initial_params.motion_scale > 0.0 && initial_params.motion_scale <= 10.0)) {
    return absl::InvalidArgumentError("motion scale must be in (0, 10]");
  }
  DRC_RETURN_IF_ERROR(limits.Validate());
  return chunk.Validate();
}

namespace {
const ControllerConfig& Checked(const ControllerConfig& config) {
  if (const absl::Status status = config.Validate(); !status.ok()) {
    std::fprintf(stderr, "drc::core::ArmController: %s\n", std::string(status.message()).c_str());
    std::abort();
  }
  return config;
}
}  // namespace

ArmController::ArmController(const ControllerConfig& config)
    : config_(Checked(config)),
      limiter_(config_.limits),
      law_(limiter_),
      chunks_(config_.chunk),
      watchdog_(config_.stale_input_timeout_ns),
      input_filter_(config_.input),
      params_(config_.initial_params) {}

absl::Status ArmController::StartEpisode(const GripperAction& start, int64_t now_ns) {
  (void)now_ns;
  const double quaternion_norm = start.pose.rotation.norm();
  if (!IsFinite(start.pose) || !std::isfinite(start.gripper_opening) ||
      !std::isfinite(quaternion_norm) || quaternion_norm < 1e-6) {
    return absl::InvalidArgumentError(
        "the episode's start pose is not a pose (a non-finite value or a zero quaternion)");
  }
  step_ = 0;
  interventions_.Reset();
  law_.Reset();
  chunks_.Reset();
  pedal_needs_release_ = latest_input_.pedal;
  latest_input_ = HandleSample{};
  released_since_step_ = false;
  indexed_since_step_ = false;
  last_executed_ = start;
  // A rotation already unit to rounding is kept bit for bit, so that a run repeats exactly.
  if (std::abs(quaternion_norm - 1.0) > 1e-12) last_executed_.pose.rotation.normalize();
  last_executed_.pose = limiter_.ClampToWorkspace(last_executed_.pose, nullptr);
  last_executed_.gripper_opening = std::clamp(start.gripper_opening, 0.0, 1.0);
  policy_base_ = last_executed_;
  if (modes_.mode() == ArmMode::kEStop) return absl::OkStatus();
  modes_ = ModeMachine(params_.method == CorrectionMethod::kTeleop ? ArmMode::kTeleop
                                                                   : ArmMode::kAutonomous);
  return absl::OkStatus();
}

void ArmController::ApplyMethod(CorrectionMethod method) {
  if (method == params_.method) return;
  params_.method = method;
  // Teleop has no policy: the mode follows the method. Errors here are illegal transitions in
  // HOLD/ESTOP, where the method change simply waits for the next episode or resume.
  if (method == CorrectionMethod::kTeleop) {
    if (modes_.mode() != ArmMode::kHold && modes_.mode() != ArmMode::kEStop) {
      (void)modes_.Apply(ModeEvent::kEnterTeleop);
    }
  } else if (modes_.mode() == ArmMode::kTeleop) {
    (void)modes_.Apply(ModeEvent::kLeaveTeleop);
  }
}

InputVerdict ArmController::OnOperatorSample(OperatorSample sample, int64_t now_ns) {
  const InputVerdict verdict = input_filter_.Check(sample);
  if (IsRejected(verdict)) return verdict;
  watchdog_.Feed(now_ns);
  if (!sample.pedal) {
    pedal_needs_release_ = false;
    released_since_step_ = true;
  }
  latest_input_.pedal = sample.pedal && !pedal_needs_release_;
  latest_input_.handle_displacement = sample.handle_displacement;
  latest_input_.has_gripper = sample.has_gripper;
  latest_input_.indexing = latest_input_.pedal && sample.indexing;
  if (latest_input_.indexing) indexed_since_step_ = true;
  latest_input_.gripper_opening = sample.gripper_opening;
  if (sample.decay_rate != 0.0) params_.decay_rate = sample.decay_rate;
  if (sample.motion_scale != 0.0) params_.motion_scale = sample.motion_scale;
  // A method change takes effect while the pedal is up; the law latches it at each press.
  if (sample.method.has_value() && !law_.pressed()) ApplyMethod(*sample.method);
  return verdict;
}

absl::StatusOr<bool> ArmController::SetParams(const CorrectionParams& params) {
  if (!(params.decay_rate >= 0.0 && params.decay_rate < 1.0) ||
      !(params.motion_scale > 0.0 && params.motion_scale <= 10.0)) {
    return absl::InvalidArgumentError("decay rate must be in [0, 1) and motion scale in (0, 10]");
  }
  if (law_.pressed()) return false;
  params_.decay_rate = params.decay_rate;
  params_.motion_scale = params.motion_scale;
  ApplyMethod(params.method);
  return true;
}

void ArmController::ReleasePedal() {
  watchdog_.Clear();
  latest_input_ = HandleSample{};
  input_filter_.ResetSequence();
}

absl::Status ArmController::ApplyModeEvent(ModeEvent event) { return modes_.Apply(event); }

ControlStep ArmController::Step(int64_t now_ns) {
  ControlStep out;
  out.step = step_;
  out.now_ns = now_ns;
  out.method = params_.method;

  HandleSample handle = latest_input_;
  handle.new_press = handle.pedal && released_since_step_;
  handle.indexing = handle.pedal && (handle.indexing || indexed_since_step_);
  released_since_step_ = false;
  indexed_since_step_ = false;
  // A stale command is never kept applied; in HOLD and ESTOP the pedal moves nothing.
  const bool holding = modes_.mode() == ArmMode::kHold || modes_.mode() == ArmMode::kEStop;
  if (!watchdog_.IsFresh(now_ns) || holding) handle.pedal = false;
  if (modes_.mode() == ArmMode::kAutonomous || modes_.mode() == ArmMode::kCorrecting) {
    (void)modes_.Apply(handle.pedal ? ModeEvent::kPedalDown : ModeEvent::kPedalUp);
  }
  out.mode = modes_.mode();

  GripperAction desired = last_executed_;
  if (ModeMachine::PolicyDrives(out.mode)) {
    const ChunkStep chunk = chunks_.Next(step_);
    out.chunk_boundary = chunk.boundary;
    out.chunk_starved = chunk.starved;
    out.policy_action_valid = chunk.valid;
    // Without any chunk yet the arm holds the last uncorrected target (the start pose), and
    // corrections apply to that. The executed target would not do: it already holds the offset,
    // which would then be applied again every step.
    if (chunk.valid) policy_base_ = chunk.action;
    out.policy_action = policy_base_;
    CorrectionParams params = params_;
    const CorrectionOutput corrected =
        law_.Step(step_, out.policy_action, handle, last_executed_, params);
    desired = corrected.target;
    out.offset = corrected.offset;
    out.decay_factor = corrected.decay_factor;
    out.pedal_held = corrected.pedal_held;
    out.safety = corrected.report;
  } else if (out.mode == ArmMode::kTeleop) {
    CorrectionParams params = params_;
    params.method = CorrectionMethod::kTeleop;
    const CorrectionOutput driven =
        law_.Step(step_, last_executed_, handle, last_executed_, params);
    desired = driven.target;
    out.pedal_held = driven.pedal_held;
    out.safety = driven.report;
  }

  const Limited<GripperAction> limited =
      limiter_.LimitTarget(last_executed_, desired, config_.period_s);
  out.safety.Merge(limited.report);
  out.executed = limited.value;
  last_executed_ = limited.value;
  // Where the operator leaves the arm in teleop is what the policy side holds afterwards.
  if (out.mode == ArmMode::kTeleop) policy_base_ = last_executed_;
  interventions_.Record(out.pedal_held);
  ++step_;
  return out;
}

}  // namespace drc::core
