#ifndef DRC_OPERATOR_CONSOLE_SIM_EXPERT_H_
#define DRC_OPERATOR_CONSOLE_SIM_EXPERT_H_

// `--input sim-expert`: an operator model. It looks at the simulator's ground truth in each arm's
// telemetry (where the gripper should be, where it really is and where it is heading, whether
// the sim predicts a failure) as a person looks at the arm, and it has a person's limits:
//   - it sees with a reaction delay: it acts on what the view showed reaction_delay_s ago;
//   - its eyes are noisy (perception_noise_m) and so is its hand (hand_noise_m);
//   - its hand moves the handle at most max_hand_speed_mps, closing the error it sees at
//     hand_gain_per_s, and it knows where it has moved its own hand since (a person's
//     efference copy), so it does not overshoot because of its delay;
//   - the handle has a limited range: beyond handle_range_m it lets go and re-grips (clutch_s),
//     and a re-grip continues the same correction (with regrip_keeps_settle, off by default,
//     its settle clock too); with regrip_by_indexing (off by default) it keeps the pedal down
//     and re-grips with the handle's indexing button instead, so the arm holds the correction;
//   - it attends to one arm at a time, chosen by the server's needs-attention score, and
//     turning to another arm costs switch_cost_s.
// The rules (docs/console.md, "The simulated expert", fixed before the results runs):
//   - When it presses (NeedsHelp, the one place of this rule): the attended arm is heading for a
//     failure (the sim's prediction, e.g. the jaws would close beside the fruit, or the cloth's
//     stroke misses the stain; never a timer) and has been, without a break, for
//     confirm_failing_s (0 by default: at once), or it has seen the arm stand still for
//     engage_still_s in an episode. Both are what a person sees of the arm; the server's
//     needs-attention score only decides which arm it looks at. After letting go of an arm it
//     presses again only on a view newer than the release.
//   - What it corrects: where the arm is heading (the executed target less the sim's pose
//     error), not where it is: the correction is the desired pose minus that. In the harvest's
//     approach and grasp it corrects only the lateral and vertical error (the depth is the
//     policy's to close), elsewhere all three axes. With drc_counts_policy_motion (off by
//     default), under drc there, the lateral and vertical miss the arm's line of motion is
//     heading for at the fruit's depth instead.
//   - drc: it presses, moves the handle by the correction once and lets go as soon as the
//     correction is delivered (what its hand still has to do is within tolerance_m for
//     settle_s), leaving the offset to carry the policy. It leaves the gripper to the policy
//     unless, while the fruit hangs, the jaws are shut on nothing or are being closed before
//     the gripper is where a grasp would hold: then it takes the gripper with the handle's
//     trigger, keeps it open, aligns the gripper fully, closes it, and lets go once the grasp
//     phase is over (the arm keeps an operator's gripper command latched after the
//     release until the policy agrees, core/correction.h). When the offset has been at the
//     arm's cap for escalate_after_s in all during one correction (re-grips included), or the
//     correction has kept the pedal down for drc_patience_s without being delivered (with
//     drc_patience_excludes_gripper, not counting time it holds a taken gripper), it lets go
//     and continues that correction as absolute (the press carries the method), back to drc
//     for the next one; with drc_gripper_takeover_as_absolute, also as soon as it takes the
//     gripper. "Shut" jaws are narrower than jaws_shut_below of their stroke.
//   - absolute: the same press, but the policy is ignored while held, so it keeps driving — and
//     does the phase's gripper action (grasp, release over the box) itself once aligned,
//     re-opening after a missed grasp — until the arm no longer needs it: the gripper within
//     tolerance_m of where it should be (or past the phase) and no failure predicted, for
//     settle_s.
//   - teleop: it demonstrates the whole task, driving to the sim's desired pose phase by phase
//     with the gripper actions (how the pretraining demonstrations are made).
// Between episodes it lets go for at least one sample (the arm ignores a pedal held across an
// episode start until it has been released).
// Every parameter is one of a person's, in one struct, documented in docs/console.md; none
// depends on the method. Times are simulated seconds (the session multiplies wall time by the
// arms' --time-scale).
//
// Deterministic: the same config (seed), method and sequence of See/Act calls give the same
// actions. Thread-safety: none (one thread).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/stall_timer.h"
#include "drc/v1/operator.pb.h"
#include "operator_console/input_source.h"

namespace drc::console {

struct ExpertConfig {
  // Perception to action.
  double reaction_delay_s = 0.3;
  // Handle speed limit, and rotation rate limit.
  double max_hand_speed_mps = 0.10;
  double max_hand_rate_radps = 0.5;
  // Handle speed per metre of error seen (a first-order approach, time constant 1/gain).
  double hand_gain_per_s = 2.5;
  // Standard deviation of the hand's tremor on every sample, and of the eyes' estimate of the
  // gripper's error on every view.
  double hand_noise_m = 0.0003;
  double perception_noise_m = 0.001;
  // "Close enough", and how long it must stay so before the expert lets go.
  double tolerance_m = 0.003;
  double settle_s = 0.5;
  // Turning attention to another arm.
  double switch_cost_s = 1.0;
  // Arms the server scores at least this are worth looking at.
  double attention_threshold = 0.3;
  // An arm seen standing still this long in an episode (its gripper within 2 mm, its task not
  // advancing: core::StallTimer, on the arm's clock) needs a correction even when the sim
  // predicts no failure. 9 s is where the server's stuck score reached 0.85, the threshold this
  // rule read from the server until 2026-12-17, so the rule is the one every results run used.
  double engage_still_s = 9.0;
  // The handle's usable range (inside the arm's 5 cm offset cap at motion scale 1) and the time
  // to let go and re-grip when it is used up.
  double handle_range_m = 0.045;
  double clutch_s = 0.2;
  // Time the gripper needs to close or open, during which the hand holds still.
  double gripper_time_s = 0.5;
  // Under drc: how long the offset may sit at the arm's cap before the expert continues the
  // correction as absolute ("about a second": long enough to see that pushing does nothing).
  double escalate_after_s = 1.0;
  // Under drc: how long one correction may keep the pedal down (re-grips included) without
  // being delivered before the expert continues it as absolute. Three times the median drc
  // press of the issue-13 results runs (1.1 s in harvest): a person who has pushed three times
  // as long as a correction usually takes sees that the relative correction is not taking.
  double drc_patience_s = 3.0;
  // Under drc, near a hanging fruit: correct the miss the arm is heading for at the fruit's
  // depth if it goes on along its present line of motion (from where it is to where it is
  // heading, up to where that line passes nearest the fruit), not where it is heading now. A
  // person who knows the offset adds to the policy's own motion does not push for what the
  // policy is already closing on its way in. Off by default (every results run so far had it
  // off; issue 11, twentieth pass).
  bool drc_counts_policy_motion = false;
  // A re-grip of the handle keeps how long the correction has looked done (settle_s): a
  // correction that stayed done through the re-grip is let go of instead of pressed again. By
  // default a re-grip starts that clock anew, so a hand driving at full speed (absolute past
  // its phase, carrying the arm toward the box) uses up the handle's range (0.45 s at 0.1 m/s)
  // before settle_s (0.5 s) and never lets go until the next phase ends. Off by default (every
  // results run so far had it off; issue 11, twenty-first pass).
  bool regrip_keeps_settle = false;
  // Under drc and absolute: re-grip a handle at the end of its range with its indexing button
  // (HandleState::indexing), the pedal held, instead of letting go of the pedal. The arm holds
  // the correction through the re-grip; letting go of an absolute correction hands the arm back
  // to the policy, which pulls it back about as far as the hand had moved it before the next
  // grip (issue 11, twenty-first pass: r40d's round 0 had 1581 of 2506 drc operator steps
  // after such re-grips). The re-grip's clutch_s counts as pedal time. Not in teleop, where a
  // released pedal already holds the arm. Off by default (every results run so far had it off;
  // issue 11, twenty-second pass).
  bool regrip_by_indexing = false;
  // Jaws narrower than this fraction of their stroke hold no fruit; while the fruit hangs, jaws
  // seen (or commanded) narrower are shut (or being shut) on nothing, and the expert takes the
  // gripper and opens it. The default, 0.5 (10 mm of the 20 mm stroke), is below every fruit;
  // 0.8 (16 mm) is the narrowest fruit, the raspberry, so any narrower jaws cannot be around a
  // fruit. With 0.5, jaws the policy left half closed (r41's two absolute episodes at 0.55, held
  // from the press for the whole episode) are never opened. Every results run before the
  // twenty-third pass of issue 11 used 0.5.
  double jaws_shut_below = 0.5;
  // Under drc: pedal time while the expert holds a gripper it has taken does not count toward
  // drc_patience_s, on the premise that a person carrying out a pick with the trigger waits
  // for the grasp, not for the relative correction to take (the offset cap, escalate_after_s,
  // still ends a push that does nothing). In r41's round 0, 16 of the 23 corrections that
  // escalated on the patience had the gripper taken over for most of their drc part. Measured
  // wrong in r43 (issue 11, twenty-third pass): those presses chase a policy that swings
  // toward the box and back, and without the patience they ran on until the cap. Off by
  // default; kept so r43 reproduces.
  bool drc_patience_excludes_gripper = false;
  // Under drc: a correction in which the expert takes the gripper from the policy (the jaws
  // rule above) goes on as absolute at once, as an escalation does (the next one is drc
  // again). A policy that has shut its jaws on nothing acts as if it held the fruit: in r43h's
  // round 0 (seeds 1-3) it went on toward the box and back in ~3 s swings with the jaws held open,
  // the offset chased it by up to 5 cm, and 26 of the 27 corrections with the gripper taken ended
  // as absolute anyway, after 22-182 drc steps (issue 11, twenty-third pass,
  // corrections_split.py). Off by default; every results run before r44 had it off.
  bool drc_gripper_takeover_as_absolute = false;
  // How long the expert must have seen an arm heading for a failure, without a break, before
  // it presses for it (the arm's clock; the reaction delay comes on top): a person who has
  // watched a policy put its own misalignments right waits to see that this one is not being
  // put right before taking over. 0 presses on the first such view. 1 s is "about a second",
  // as escalate_after_s: long enough to see the arm is not correcting itself. Chosen after
  // measuring r44h's uncorrected twins (issue 11, twenty-fourth pass): in rounds 1-2, 37 of
  // the 45 scenes the policy solved alone had a failure predicted at some step (26 of them
  // never for 1 s at a stretch), and the absolute operator pressed on 36 of the 45 (1090 of
  // the rounds' 1536 absolute operator steps). Off (0) by default; every results run before
  // r45 had it 0.
  double confirm_failing_s = 0.0;
  uint64_t seed = 1;

  // INVALID_ARGUMENT naming the first bad field.
  absl::Status Validate() const;
};

// What the expert knows of one arm from one view (after its perception noise).
struct ArmPercept {
  double seen_t_s = 0.0;
  bool connected = false;
  std::string task;
  std::string episode_id;
  v1::ArmMode mode = v1::ARM_MODE_UNSPECIFIED;
  bool has_truth = false;
  std::string phase;
  bool failing = false;
  double task_error_m = 0.0;
  // Desired minus actual gripper position (actual = measured minus the sim's pose error), and
  // the rotation still needed (rotation vector).
  Eigen::Vector3d error_m = Eigen::Vector3d::Zero();
  // Desired minus where the arm is heading (the executed target minus the pose error; the
  // actual position when the telemetry has no executed target).
  Eigen::Vector3d heading_error_m = Eigen::Vector3d::Zero();
  // The arm's correction offset is at its cap (its last step clamped it).
  bool offset_capped = false;
  // The arm is commanding the jaws narrower than a fruit (executed gripper opening below
  // ExpertConfig::jaws_shut_below).
  bool jaws_commanded_closed = false;
  Eigen::Vector3d rotation_error_rad = Eigen::Vector3d::Zero();
  // The measured gripper orientation (its y axis is the harvest approach).
  Eigen::Quaterniond gripper_rotation = Eigen::Quaterniond::Identity();
  // The server's needs-attention score (which arm to look at).
  double needs_attention = 0.0;
  // How long the expert has seen the arm stand still in this episode (arm time).
  double still_s = 0.0;
  // How long the expert has seen the sim predict a failure without a break (arm time; 0 when
  // it does not now).
  double failing_s = 0.0;
  double motion_scale = 1.0;
  // Measured jaw opening, 0 (closed) .. 1 (fully open).
  double gripper_opening = 1.0;

  // An episode is on and there is something to do (sim ground truth, phase not "done").
  bool Running() const;
};

struct ExpertAction {
  // The arm the handle drives (empty: none).
  std::string arm_id;
  HandleState handle;
  // For the screen, e.g. "correcting a1 (grasp, 6.1 mm)".
  std::string activity;
};

// Per-arm load on the expert, in simulated seconds.
struct ArmLoad {
  // Pedal held on this arm.
  double pressed_s = 0.0;
  // The same, split by the task phase the sim reported while the pedal was held.
  std::map<std::string, double> pressed_s_by_phase;
  int presses = 0;
  // The arm needed help (by the latest view) while the expert was elsewhere or turning to it.
  double waiting_s = 0.0;
};

class SimExpert {
 public:
  // `arms`: the arms to supervise (empty = every arm in the views). `config` must pass
  // Validate() (aborts otherwise).
  SimExpert(const ExpertConfig& config, v1::CorrectionMethod method, std::vector<std::string> arms);

  // A view arrived at simulated time t_s.
  void See(double t_s, const v1::ArmsView& view);
  // What the hand and pedal do at simulated time t_s (non-decreasing between calls).
  ExpertAction Act(double t_s);
  // Let go at once (the link or the arm went away); the next press starts afresh.
  void ForceRelease(double t_s);

  const std::map<std::string, ArmLoad>& load() const { return load_; }
  // Time with nothing to do (no arm needing help and the pedal up), and time spent switching.
  double idle_s() const { return idle_s_; }
  double switching_s() const { return switching_s_; }
  const std::string& attended_arm() const { return attended_; }
  bool pressed() const { return pressed_; }

 private:
  using Percepts = std::map<std::string, ArmPercept>;

  Percepts Perceive(double t_s, const v1::ArmsView& view, bool noisy);
  bool Supervised(const std::string& arm_id) const;
  bool NeedsHelp(const ArmPercept& percept) const;
  std::string PickArm() const;
  void Press(double t_s, const ArmPercept& percept);
  // The correction this press drives: what the hand must still move (arm frame, before the
  // motion scale), from the percept and the efference copy.
  Eigen::Vector3d StillNeeded(const ArmPercept& p) const;
  // Takes, opens and closes the gripper where the phase needs it (see the rules above).
  void UpdateGripper(double t_s, const ArmPercept& p);
  // Whether the press has done its job (before settle_s is applied).
  bool PressDone(const ArmPercept& p) const;
  // PressDone with the hand free (not waiting on the gripper): what settle_s times.
  bool LooksDone(double t_s, const ArmPercept& p) const;
  void Release(double t_s);
  // Displacement sent at time t_s (zero before the current press).
  core::Offset DisplacementAt(double t_s) const;
  void Account(double t_s, double dt);

  ExpertConfig config_;
  v1::CorrectionMethod method_;
  std::vector<std::string> arms_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};

  // Views waiting out the reaction delay; what the expert perceives now; the newest view.
  std::deque<std::pair<double, Percepts>> pending_;
  Percepts current_;
  Percepts latest_;
  // Per arm: how long it has stood still, from every view (before the reaction delay).
  std::map<std::string, core::StallTimer> stillness_;
  // Per arm: since when (arm clock) every view of this episode has predicted a failure.
  struct FailingSpell {
    std::string episode_id;
    int64_t since_ns = -1;  // -1: the newest view predicted none
  };
  std::map<std::string, FailingSpell> failing_spells_;

  double last_t_s_ = 0.0;
  bool started_ = false;
  std::string attended_;
  double switch_done_t_s_ = 0.0;
  bool pressed_ = false;
  double press_t_s_ = 0.0;
  double release_t_s_ = -1.0;
  std::string released_arm_;
  std::string press_phase_;
  // The method of the current press: the session's, or absolute after an escalation.
  v1::CorrectionMethod press_method_ = v1::CORRECTION_METHOD_UNSPECIFIED;
  bool escalated_ = false;
  // Time this correction has spent with the offset at the cap, and with the pedal down (drc).
  double capped_s_ = 0.0;
  double drc_pressed_s_ = 0.0;
  core::Offset displacement_;
  // (time, displacement) of recent samples of the current press, for the efference copy.
  std::deque<std::pair<double, core::Offset>> history_;
  bool clutching_ = false;
  double clutch_until_t_s_ = 0.0;
  double settled_since_t_s_ = -1.0;
  // At a re-grip for the handle's range: since when the correction had looked done (-1: it
  // had not).
  double regrip_settled_since_t_s_ = -1.0;
  // regrip_by_indexing: the button goes down with the next sample (the hand is at the end of
  // the handle's range), it is down until index_until_t_s_, and the displacement at the last
  // re-grip (what is sent is the displacement since then; the efference copy keeps the whole
  // press's).
  bool index_pending_ = false;
  bool indexing_ = false;
  double index_until_t_s_ = 0.0;
  core::Offset index_origin_;
  bool has_gripper_ = false;
  double gripper_opening_ = 1.0;
  double gripper_busy_until_t_s_ = 0.0;
  // When the gripper last closed for a grasp (-1 = not since it opened).
  double gripper_acted_t_s_ = -1.0;
  std::string episode_id_;

  std::map<std::string, ArmLoad> load_;
  double idle_s_ = 0.0;
  double switching_s_ = 0.0;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_SIM_EXPERT_H_
