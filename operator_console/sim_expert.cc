#include "operator_console/sim_expert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "proto/convert.h"

namespace drc::console {
namespace {

// The gripper action a phase ends with, where the operator must do it (absolute, teleop).
std::optional<double> PhaseGripperGoal(const std::string& task, const std::string& phase) {
  if (task == "harvest" && phase == "grasp") return 0.0;
  if (task == "harvest" && phase == "place") return 1.0;
  return std::nullopt;
}

// The fruit still hangs on its hook: jaws shut now are shut on nothing.
bool FruitHanging(const ArmPercept& p) {
  return p.task == "harvest" && (p.phase == "approach" || p.phase == "grasp");
}

// The fruit is in the jaws but still on its hook (harvest `lift`): the pick is half done, and a
// wrong pull now tears the stem. A person who has taken the gripper to grasp finishes the pick
// (lifts the fruit off its hook) before handing back.
bool FruitInJawsOnHook(const ArmPercept& p) { return p.task == "harvest" && p.phase == "lift"; }

// What the expert says when it lets go of an arm.
std::string LetGoActivity(const std::string& arm_id, const ArmPercept& p) {
  return absl::StrFormat("let go of %s (%s, %.1f mm)", arm_id, p.phase, p.task_error_m * 1000.0);
}

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double limit) {
  const double norm = v.norm();
  return norm > limit && norm > 0.0 ? Eigen::Vector3d(v * (limit / norm)) : v;
}

// Motions shorter than this give no line to extrapolate: the arm's backlash band is 1-2 mm per
// axis, so a target nearer than 1 mm may not move the gripper at all.
constexpr double kLineOfMotionMinM = 0.001;

// Where, across the approach (gripper x and z), the fruit will be when the gripper reaches its
// depth (gripper y) if the arm goes on along its present line of motion: followed until it
// reaches the fruit's depth, or until it passes nearest the fruit across the approach if that
// comes first (a reach aimed at the fruit stops there rather than sweeping past it). An arm not
// moving along a line grasps where it is heading. `to_fruit` is the fruit minus where the arm
// is heading, `motion` where it is heading minus where it is, both in the gripper frame. Never
// farther off than `to_fruit` across the approach; y of the result is 0.
Eigen::Vector3d MissAtDepth(const Eigen::Vector3d& to_fruit, const Eigen::Vector3d& motion) {
  const Eigen::Vector2d across(to_fruit.x(), to_fruit.z());
  if (motion.norm() < kLineOfMotionMinM) return Eigen::Vector3d(across.x(), 0.0, across.y());
  const Eigen::Vector2d sideways(motion.x(), motion.z());
  // Lengths of `motion` still to go: to the fruit's depth, and to the nearest pass.
  const double to_depth =
      to_fruit.y() * motion.y() > 0.0
          ? to_fruit.y() / motion.y()
          : (to_fruit.y() == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
  const double to_nearest = sideways.squaredNorm() > 0.0
                                ? std::max(0.0, across.dot(sideways) / sideways.squaredNorm())
                                : 0.0;
  const Eigen::Vector2d miss = across - std::min(to_depth, to_nearest) * sideways;
  return Eigen::Vector3d(miss.x(), 0.0, miss.y());
}

// The arm's own clock when its telemetry carries one (lockstep, a time-scaled sim), else the
// expert's: "standing still" is timed in the time the arm runs on.
int64_t ArmClockNs(double t_s, const v1::Telemetry& telemetry) {
  const double clock_s =
      telemetry.arm_time_s() > 0.0 || telemetry.clock_step() > 0 ? telemetry.arm_time_s() : t_s;
  return static_cast<int64_t>(clock_s * 1e9);
}

}  // namespace

absl::Status ExpertConfig::Validate() const {
  auto positive = [](double value, const char* name) -> absl::Status {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat("expert: ", name, " must be > 0"));
    }
    return absl::OkStatus();
  };
  auto non_negative = [](double value, const char* name) -> absl::Status {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat("expert: ", name, " must be >= 0"));
    }
    return absl::OkStatus();
  };
  for (absl::Status status : {
           non_negative(reaction_delay_s, "reaction_delay_s"),
           positive(max_hand_speed_mps, "max_hand_speed_mps"),
           positive(max_hand_rate_radps, "max_hand_rate_radps"),
           positive(hand_gain_per_s, "hand_gain_per_s"),
           non_negative(hand_noise_m, "hand_noise_m"),
           non_negative(perception_noise_m, "perception_noise_m"),
           positive(tolerance_m, "tolerance_m"),
           non_negative(settle_s, "settle_s"),
           non_negative(switch_cost_s, "switch_cost_s"),
           non_negative(attention_threshold, "attention_threshold"),
           positive(engage_still_s, "engage_still_s"),
           positive(handle_range_m, "handle_range_m"),
           non_negative(clutch_s, "clutch_s"),
           non_negative(gripper_time_s, "gripper_time_s"),
           non_negative(escalate_after_s, "escalate_after_s"),
           positive(drc_patience_s, "drc_patience_s"),
           positive(jaws_shut_below, "jaws_shut_below"),
           non_negative(confirm_failing_s, "confirm_failing_s"),
       }) {
    if (!status.ok()) return status;
  }
  if (jaws_shut_below > 1.0) {
    return absl::InvalidArgumentError(
        "expert: jaws_shut_below must be <= 1 (a fraction of the jaws' stroke)");
  }
  return absl::OkStatus();
}

bool ArmPercept::Running() const {
  return connected && !episode_id.empty() && has_truth && phase != "done" &&
         mode != v1::ARM_MODE_HOLD && mode != v1::ARM_MODE_ESTOP;
}

SimExpert::SimExpert(const ExpertConfig& config, v1::CorrectionMethod method,
                     std::vector<std::string> arms)
    : config_(config), method_(method), arms_(std::move(arms)), rng_(config.seed) {
  if (absl::Status status = config_.Validate(); !status.ok()) {
    std::fprintf(stderr, "%s\n", status.ToString().c_str());
    std::abort();
  }
}

bool SimExpert::Supervised(const std::string& arm_id) const {
  return arms_.empty() || std::find(arms_.begin(), arms_.end(), arm_id) != arms_.end();
}

SimExpert::Percepts SimExpert::Perceive(double t_s, const v1::ArmsView& view, bool noisy) {
  Percepts percepts;
  for (const v1::ArmState& arm : view.arms()) {
    if (!Supervised(arm.arm_id())) continue;
    ArmPercept p;
    p.seen_t_s = t_s;
    p.connected = arm.connected();
    p.task = arm.task();
    const v1::Telemetry& telemetry = arm.telemetry();
    p.episode_id = telemetry.episode_id();
    p.mode = telemetry.mode();
    p.needs_attention = arm.needs_attention();
    const int64_t arm_now_ns = ArmClockNs(t_s, arm.telemetry());
    if (auto it = stillness_.find(arm.arm_id()); it != stillness_.end()) {
      p.still_s = it->second.StalledSeconds(arm_now_ns);
    }
    if (auto it = failing_spells_.find(arm.arm_id());
        it != failing_spells_.end() && it->second.since_ns >= 0) {
      p.failing_s = 1e-9 * static_cast<double>(arm_now_ns - it->second.since_ns);
    }
    p.motion_scale = arm.parameters().motion_scale() > 0.0 ? arm.parameters().motion_scale() : 1.0;
    p.gripper_opening = telemetry.gripper_opening();
    p.has_truth = telemetry.has_ground_truth();
    if (p.has_truth) {
      const v1::SimGroundTruth& truth = telemetry.ground_truth();
      p.phase = truth.phase();
      p.failing = truth.failing();
      const core::Pose measured = convert::FromProto(telemetry.pose());
      const core::Pose desired = convert::FromProto(truth.desired_pose());
      const core::Offset pose_error = convert::FromProto(truth.pose_error());
      // The eyes see the real gripper, not the motors' idea of it.
      const Eigen::Vector3d actual = measured.translation_m - pose_error.translation_m;
      p.error_m = desired.translation_m - actual;
      p.rotation_error_rad = core::LogSO3(desired.rotation * measured.rotation.inverse());
      p.gripper_rotation = measured.rotation;
      p.task_error_m = truth.task_error_m();
      // Where the arm is heading: a person sees the arm's motion as well as its position.
      const Eigen::Vector3d heading =
          telemetry.has_executed_action()
              ? Eigen::Vector3d(
                    convert::FromProto(telemetry.executed_action().pose()).translation_m -
                    pose_error.translation_m)
              : actual;
      p.heading_error_m = desired.translation_m - heading;
      p.offset_capped = telemetry.last_safety().offset_translation_clamped();
      p.jaws_commanded_closed =
          telemetry.has_executed_action() &&
          telemetry.executed_action().gripper_opening() < config_.jaws_shut_below;
      if (noisy && config_.perception_noise_m > 0.0) {
        const Eigen::Vector3d noise(unit_normal_(rng_), unit_normal_(rng_), unit_normal_(rng_));
        p.error_m += config_.perception_noise_m * noise;
        p.heading_error_m += config_.perception_noise_m * noise;
        p.task_error_m = std::abs(p.task_error_m + config_.perception_noise_m * unit_normal_(rng_));
      }
    }
    percepts[arm.arm_id()] = std::move(p);
  }
  return percepts;
}

void SimExpert::See(double t_s, const v1::ArmsView& view) {
  for (const v1::ArmState& arm : view.arms()) {
    if (!Supervised(arm.arm_id())) continue;
    const v1::Telemetry& telemetry = arm.telemetry();
    const v1::Pose& pose = telemetry.pose();
    stillness_[arm.arm_id()].Observe(
        ArmClockNs(t_s, telemetry), pose.x_m(), pose.y_m(), pose.z_m(),
        telemetry.has_ground_truth() ? telemetry.ground_truth().progress() : -1.0,
        telemetry.episode_id());
    const bool failing = telemetry.has_ground_truth() && telemetry.ground_truth().failing();
    FailingSpell& spell = failing_spells_[arm.arm_id()];
    if (!failing || spell.episode_id != telemetry.episode_id()) {
      spell = {telemetry.episode_id(), -1};
    }
    if (failing && spell.since_ns < 0) spell.since_ns = ArmClockNs(t_s, telemetry);
  }
  latest_ = Perceive(t_s, view, /*noisy=*/false);
  pending_.emplace_back(t_s, Perceive(t_s, view, /*noisy=*/true));
  // A person does not keep more than a few seconds of views in mind.
  while (pending_.size() > 2000) pending_.pop_front();
}

bool SimExpert::NeedsHelp(const ArmPercept& p) const {
  if (!p.Running()) return false;
  if (method_ == v1::CORRECTION_METHOD_TELEOP) return true;
  return (p.failing && p.failing_s >= config_.confirm_failing_s) ||
         p.still_s >= config_.engage_still_s;
}

std::string SimExpert::PickArm() const {
  if (method_ == v1::CORRECTION_METHOD_TELEOP) {
    // A demonstration is finished before turning to the next arm.
    if (auto it = current_.find(attended_); it != current_.end() && it->second.Running()) {
      return attended_;
    }
    for (const auto& [arm_id, percept] : current_) {
      if (percept.Running()) return arm_id;
    }
    return "";
  }
  if (auto it = current_.find(attended_); it != current_.end() && NeedsHelp(it->second)) {
    return attended_;
  }
  std::string best;
  double best_score = -1.0;
  for (const auto& [arm_id, p] : current_) {
    if (!p.Running()) continue;
    const double score = p.failing ? std::max(p.needs_attention, 0.9) : p.needs_attention;
    if (score > best_score) {
      best_score = score;
      best = arm_id;
    }
  }
  if (best_score >= config_.attention_threshold) return best;
  // Nothing is calling: keep watching the one in view (or the first that runs).
  if (attended_.empty()) {
    for (const auto& [arm_id, p] : current_) {
      if (p.Running()) return arm_id;
    }
  }
  return "";
}

void SimExpert::Press(double t_s, const ArmPercept& percept) {
  pressed_ = true;
  press_method_ = escalated_ ? v1::CORRECTION_METHOD_ABSOLUTE : method_;
  capped_s_ = 0.0;
  drc_pressed_s_ = 0.0;
  press_t_s_ = t_s;
  press_phase_ = percept.phase;
  displacement_ = core::Offset::Zero();
  history_.clear();
  history_.emplace_back(t_s, displacement_);
  settled_since_t_s_ = -1.0;
  indexing_ = false;
  index_pending_ = false;
  index_origin_ = core::Offset::Zero();
  load_[attended_].presses += 1;
}

void SimExpert::Release(double t_s) {
  if (pressed_) {
    release_t_s_ = t_s;
    released_arm_ = attended_;
  }
  pressed_ = false;
  displacement_ = core::Offset::Zero();
  history_.clear();
  settled_since_t_s_ = -1.0;
  indexing_ = false;
  index_pending_ = false;
  index_origin_ = core::Offset::Zero();
}

void SimExpert::ForceRelease(double t_s) {
  Release(t_s);
  clutching_ = false;
  escalated_ = false;
}

core::Offset SimExpert::DisplacementAt(double t_s) const {
  if (history_.empty() || t_s < history_.front().first) return core::Offset::Zero();
  core::Offset at = history_.front().second;
  for (const auto& [t, displacement] : history_) {
    if (t > t_s) break;
    at = displacement;
  }
  return at;
}

void SimExpert::Account(double t_s, double dt) {
  if (dt <= 0.0) return;
  bool anyone_needs_help = false;
  for (const auto& [arm_id, p] : latest_) {
    const bool helping = pressed_ && attended_ == arm_id;
    const bool needs = NeedsHelp(p);
    anyone_needs_help = anyone_needs_help || needs;
    ArmLoad& load = load_[arm_id];
    if (helping) {
      load.pressed_s += dt;
      load.pressed_s_by_phase[p.phase] += dt;
    }
    if (needs && !helping && !(clutching_ && attended_ == arm_id)) load.waiting_s += dt;
  }
  if (t_s < switch_done_t_s_) switching_s_ += dt;
  if (!pressed_ && !clutching_ && !anyone_needs_help) idle_s_ += dt;
}

ExpertAction SimExpert::Act(double t_s) {
  const double dt = started_ ? std::clamp(t_s - last_t_s_, 0.0, 1.0) : 0.0;
  started_ = true;
  last_t_s_ = t_s;
  while (!pending_.empty() && pending_.front().first + config_.reaction_delay_s <= t_s) {
    current_ = std::move(pending_.front().second);
    pending_.pop_front();
  }
  Account(t_s, dt);

  ExpertAction action;
  if (!pressed_ && !clutching_) {
    const std::string pick = PickArm();
    if (!pick.empty() && pick != attended_) {
      if (!attended_.empty()) switch_done_t_s_ = t_s + config_.switch_cost_s;
      attended_ = pick;
    }
  }
  action.arm_id = attended_;
  if (attended_.empty()) {
    action.activity = "watching";
    return action;
  }
  if (t_s < switch_done_t_s_) {
    action.activity = absl::StrCat("turning to ", attended_);
    return action;
  }
  const auto it = current_.find(attended_);
  if (it == current_.end() || !it->second.Running()) {
    ForceRelease(t_s);
    action.activity = absl::StrCat("watching ", attended_);
    return action;
  }
  const ArmPercept& p = it->second;
  if (p.episode_id != episode_id_) {
    // A new episode: the gripper starts open, and in a harvest demonstration the expert holds it.
    episode_id_ = p.episode_id;
    has_gripper_ =
        method_ == v1::CORRECTION_METHOD_TELEOP && PhaseGripperGoal(p.task, "grasp").has_value();
    gripper_opening_ = 1.0;
    gripper_busy_until_t_s_ = 0.0;
    gripper_acted_t_s_ = -1.0;
    clutching_ = false;
    escalated_ = false;
    if (pressed_) {
      // Let go for this sample: the arm ignores a pedal held across an episode start until it
      // has been released (core::ArmController::StartEpisode), and a person lets go between
      // episodes anyway.
      Release(t_s);
      action.activity = absl::StrCat("letting go for the new episode on ", attended_);
      return action;
    }
  }

  if (!pressed_) {
    if (clutching_) {
      if (t_s >= clutch_until_t_s_) {
        clutching_ = false;
        const double settled_since = config_.regrip_keeps_settle ? regrip_settled_since_t_s_ : -1.0;
        const bool still_done = settled_since >= 0.0 && LooksDone(t_s, p);
        if (still_done && t_s - settled_since >= config_.settle_s) {
          // Done through the re-grip: the hand lets go instead of pressing again.
          escalated_ = false;
          action.activity = LetGoActivity(attended_, p);
          return action;
        }
        const std::string phase = press_phase_;
        const double capped_s = capped_s_;
        const double drc_pressed_s = drc_pressed_s_;
        Press(t_s, p);
        // A re-grip continues the same correction (its phase, its time at the cap and its
        // time pressed; with regrip_keeps_settle, how long it has looked done).
        press_phase_ = phase;
        if (press_method_ == v1::CORRECTION_METHOD_DRC) {
          capped_s_ = capped_s;
          drc_pressed_s_ = drc_pressed_s;
        }
        if (still_done) settled_since_t_s_ = settled_since;
        load_[attended_].presses -= 1;
      }
    } else if (NeedsHelp(p) && (method_ == v1::CORRECTION_METHOD_TELEOP ||
                                attended_ != released_arm_ || p.seen_t_s > release_t_s_)) {
      // (After letting go of an arm, only a view newer than the release makes it press again.)
      if (method_ != v1::CORRECTION_METHOD_TELEOP) has_gripper_ = false;
      Press(t_s, p);
    }
  }
  if (!pressed_) {
    action.activity = absl::StrCat(clutching_ ? "re-gripping for " : "watching ", attended_);
    return action;
  }

  // Drive the correction the eyes report, minus what the hand has done since that view.
  const double scale = p.motion_scale;
  if (index_pending_) {
    index_pending_ = false;
    indexing_ = true;
    index_until_t_s_ = t_s + config_.clutch_s;
  } else if (indexing_ && t_s >= index_until_t_s_) {
    // Re-gripped: the handle's displacement counts from here.
    indexing_ = false;
    index_origin_ = displacement_;
  }
  const core::Offset seen_at = DisplacementAt(p.seen_t_s);
  const Eigen::Vector3d still_needed_m = StillNeeded(p);
  const Eigen::Vector3d still_needed_rad =
      p.rotation_error_rad - scale * (displacement_.rotation_rad - seen_at.rotation_rad);
  Eigen::Vector3d velocity =
      ClampNorm(config_.hand_gain_per_s * still_needed_m / scale, config_.max_hand_speed_mps);
  Eigen::Vector3d rate =
      ClampNorm(config_.hand_gain_per_s * still_needed_rad / scale, config_.max_hand_rate_radps);
  if (t_s < gripper_busy_until_t_s_ || indexing_) {
    velocity.setZero();
    rate.setZero();
  }
  displacement_.translation_m += velocity * dt;
  displacement_.rotation_rad += rate * dt;
  history_.emplace_back(t_s, displacement_);
  while (history_.size() > 2 && history_[1].first < t_s - config_.reaction_delay_s - 5.0) {
    history_.pop_front();
  }
  UpdateGripper(t_s, p);

  // Letting go.
  if (LooksDone(t_s, p)) {
    if (settled_since_t_s_ < 0.0) settled_since_t_s_ = t_s;
  } else {
    settled_since_t_s_ = -1.0;
  }
  const double error_mm = p.task_error_m * 1000.0;
  if (settled_since_t_s_ >= 0.0 && t_s - settled_since_t_s_ >= config_.settle_s) {
    Release(t_s);
    escalated_ = false;
    action.activity = LetGoActivity(attended_, p);
    return action;
  }
  // A drc offset stuck at the cap, a drc correction that is not taking, or (configured) a
  // gripper taken from the policy: let go and go on with this correction as absolute. The
  // times at the cap and pressed add up over the correction, across re-grips of the handle.
  if (press_method_ == v1::CORRECTION_METHOD_DRC) {
    if (!(config_.drc_patience_excludes_gripper && has_gripper_)) drc_pressed_s_ += dt;
    if (p.offset_capped) capped_s_ += dt;
  }
  const bool escalate =
      press_method_ == v1::CORRECTION_METHOD_DRC &&
      (capped_s_ >= config_.escalate_after_s || drc_pressed_s_ >= config_.drc_patience_s ||
       (config_.drc_gripper_takeover_as_absolute && has_gripper_));
  core::Offset on_handle = {displacement_.translation_m - index_origin_.translation_m,
                            displacement_.rotation_rad - index_origin_.rotation_rad};
  const bool out_of_range = !indexing_ && !index_pending_ &&
                            on_handle.translation_m.norm() * scale > config_.handle_range_m;
  if (!escalate && out_of_range && config_.regrip_by_indexing &&
      method_ != v1::CORRECTION_METHOD_TELEOP) {
    // Re-grip with the indexing button, the pedal held: the arm keeps the correction. This
    // sample still carries the hand's motion to the end of the range (the efference copy
    // counts it); the button goes down from the next, for clutch_s. The handle stops at the end
    // of its range.
    on_handle.translation_m *= config_.handle_range_m / (on_handle.translation_m.norm() * scale);
    displacement_.translation_m = index_origin_.translation_m + on_handle.translation_m;
    history_.back().second = displacement_;
    index_pending_ = true;
  } else if (escalate || out_of_range) {
    // (An escalation goes on with another method: it starts its settle clock anew.)
    regrip_settled_since_t_s_ = escalate ? -1.0 : settled_since_t_s_;
    Release(t_s);
    escalated_ = escalated_ || escalate;
    clutching_ = true;
    clutch_until_t_s_ = t_s + config_.clutch_s;
    action.activity =
        absl::StrCat(escalate ? "switching to absolute for " : "re-gripping for ", attended_);
    return action;
  }

  action.handle.pedal = true;
  action.handle.method = press_method_;
  action.handle.indexing = indexing_;
  action.handle.displacement = indexing_ ? core::Offset::Zero() : on_handle;
  if (config_.hand_noise_m > 0.0) {
    action.handle.displacement.translation_m +=
        config_.hand_noise_m *
        Eigen::Vector3d(unit_normal_(rng_), unit_normal_(rng_), unit_normal_(rng_));
  }
  action.handle.has_gripper = has_gripper_;
  action.handle.gripper_opening = gripper_opening_;
  action.activity = absl::StrFormat(
      "%s %s (%s, %.1f mm%s%s)",
      method_ == v1::CORRECTION_METHOD_TELEOP ? "demonstrating on" : "correcting", attended_,
      p.phase, error_mm, escalated_ ? ", absolute" : "", indexing_ ? ", re-gripping" : "");
  return action;
}

Eigen::Vector3d SimExpert::StillNeeded(const ArmPercept& p) const {
  const core::Offset seen_at = DisplacementAt(p.seen_t_s);
  // Under drc, near a hanging fruit, the depth is the policy's to close; a gripper the expert
  // has taken it drives all the way.
  const bool policy_closes_depth =
      press_method_ == v1::CORRECTION_METHOD_DRC && FruitHanging(p) && !has_gripper_;
  Eigen::Vector3d to_correct = p.heading_error_m;
  if (policy_closes_depth && config_.drc_counts_policy_motion) {
    // Motion = heading - actual = (desired - actual) - (desired - heading); the same eye noise
    // is in both, so it cancels.
    const Eigen::Quaterniond to_gripper = p.gripper_rotation.inverse();
    to_correct = p.gripper_rotation * MissAtDepth(to_gripper * p.heading_error_m,
                                                  to_gripper * (p.error_m - p.heading_error_m));
  }
  Eigen::Vector3d needed =
      to_correct - p.motion_scale * (displacement_.translation_m - seen_at.translation_m);
  if (policy_closes_depth) needed.y() = 0.0;
  return needed;
}

void SimExpert::UpdateGripper(double t_s, const ArmPercept& p) {
  if (t_s < gripper_busy_until_t_s_) return;
  // Jaws shut on nothing while the fruit hangs (closed early, or a missed grasp), or being
  // closed before the gripper is where a grasp would hold: take the gripper and keep it open,
  // whatever the method (a person does not let a grasp they can see will miss go on).
  const bool ready = p.error_m.norm() <= config_.tolerance_m && !p.failing;
  const bool closing_early = p.jaws_commanded_closed && !ready;
  if (FruitHanging(p) && !has_gripper_ &&
      (p.gripper_opening < config_.jaws_shut_below || closing_early)) {
    has_gripper_ = true;
    gripper_opening_ = 1.0;
    gripper_busy_until_t_s_ = t_s + config_.gripper_time_s;
    gripper_acted_t_s_ = -1.0;
    return;
  }
  // The phase's gripper action where the policy cannot do it (absolute ignores the policy;
  // teleop has none), or where the expert has taken the gripper. It closes once the gripper
  // is where it should be (a person sees the fruit between the jaws) and no failure is
  // predicted; a grasp that closed but did not end the phase missed: open and try again.
  const std::optional<double> goal = PhaseGripperGoal(p.task, p.phase);
  if (!goal || (press_method_ == v1::CORRECTION_METHOD_DRC && !has_gripper_)) return;
  const bool done = has_gripper_ && gripper_opening_ == *goal;
  if (!done && ready) {
    has_gripper_ = true;
    gripper_opening_ = *goal;
    gripper_busy_until_t_s_ = t_s + config_.gripper_time_s;
    gripper_acted_t_s_ = t_s;
  } else if (done && *goal == 0.0 && gripper_acted_t_s_ >= 0.0 &&
             p.seen_t_s > gripper_acted_t_s_ + config_.gripper_time_s + config_.settle_s) {
    gripper_opening_ = 1.0;
    gripper_busy_until_t_s_ = t_s + config_.gripper_time_s;
    gripper_acted_t_s_ = -1.0;
  }
}

bool SimExpert::LooksDone(double t_s, const ArmPercept& p) const {
  return PressDone(p) && t_s >= gripper_busy_until_t_s_;
}

bool SimExpert::PressDone(const ArmPercept& p) const {
  const bool past_phase = p.phase != press_phase_;
  switch (press_method_) {
    case v1::CORRECTION_METHOD_TELEOP:
      return false;
    case v1::CORRECTION_METHOD_DRC:
      // Delivered: the hand has made the correction it saw. A gripper taken over while the
      // fruit hangs is kept until the grasp has held and the fruit is off its hook (the arm
      // latches the last command after the release, but a missed grasp must be seen and
      // retried).
      if (has_gripper_ && (FruitHanging(p) || FruitInJawsOnHook(p))) return false;
      return past_phase || StillNeeded(p).norm() <= config_.tolerance_m;
    default: {
      // Absolute: the arm no longer needs the hand (and a grasped fruit is off its hook).
      if (FruitInJawsOnHook(p)) return false;
      const bool close_enough = p.task_error_m <= config_.tolerance_m || past_phase;
      const bool gripper_phase_pending = PhaseGripperGoal(p.task, press_phase_) && !past_phase;
      return close_enough && !p.failing && !gripper_phase_pending;
    }
  }
}

}  // namespace drc::console
