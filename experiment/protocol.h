#ifndef DRC_EXPERIMENT_PROTOCOL_H_
#define DRC_EXPERIMENT_PROTOCOL_H_

// drc-experiment: the paper's protocol end to end, through the real processes on 127.0.0.1.
//
// For each task it starts drc-arm ×N (sim) against one drc-server and one drc-policy, and drives
// them as the paper did: teleop demonstrations by the simulated expert (5 by default, the
// paper's 20 by flag: see `demos`); pretraining; three rounds of online imitation learning (10
// DRC-corrected episodes, retraining on demos and the corrections --corrections selects in equal
// proportion, redeployment); DRC against absolute
// correction on the same policy and scenes each round, beside the policy alone on them; success
// of every policy on the same evaluation scenes; after round 0 an ablation of the correction
// data; transfer to the two unseen fruits; and one expert supervising three arms at once. Every
// number comes from the server's database.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "proto/convert.h"

namespace drc::experiment {

// The control period of the arms the experiment starts (drc-arm's default --period-s).
inline constexpr double kArmPeriodS = 0.1;

// ExperimentOptions::corrections naming each task's own correction mode (CorrectionsFor).
using convert::kPerTaskCorrections;

struct ExperimentOptions {
  std::string out_dir = "out/experiment";
  // Folder with the build's binaries laid out as the build tree is (server/drc-server, ...);
  // empty = found from this program's own location.
  std::string build_dir;
  bool quick = false;
  uint64_t seed = 1;
  // Training seed of the updates (rounds >= 1 and the ablation; round r trains with
  // update_seed + r); unset: `seed`. Changing only this repeats a run's demonstrations, round 0
  // and the scenes exactly and varies only the updates' initial batch order and noise: the
  // spread of one update over training seeds.
  std::optional<uint64_t> update_seed;
  // Simulated time runs this many times faster than the wall clock. Every rate the simulated
  // expert depends on (telemetry, the server's view, handle input) is scaled with it; at 10 the
  // expert's input stays at 25 Hz of simulated time within the 1 kHz the console can send.
  double time_scale = 10.0;
  // "lockstep" (default): arms run drc-arm --clock lockstep and the consoles answer each step,
  // so a seed repeats exactly and the run goes as fast as the machine allows (time_scale does
  // not apply). "wall": real-time loops at time_scale.
  std::string clock = "lockstep";
  std::vector<std::string> tasks = {"harvest", "wipe"};
  int arms = 3;
  // Protocol sizes (the paper's, but for the demonstrations); --quick shrinks them.
  // 5 demonstrations since 2026-12-24 (the paper's 20 stay a flag away): from 20 the simulated
  // policies start at 0.72-0.97 (wipe at 29/30 and 26/30 on seeds 1-6, with no room to rise),
  // where the paper starts at 0.15-0.3; from 5 they start at 0.30-0.60 (seeds 1-15), nearer it.
  // Adopted by the rule fixed in docs/results/issue11/seventeenth-pass/p22.sh, which checked
  // this protocol on seeds no pass had run (10-12): harvest 20 -> 49/60, wipe 15 -> 27/30.
  int demos = 5;
  int rounds = 3;
  int corrections_per_round = 10;
  int eval_trials_harvest = 20;
  int eval_trials_wipe = 10;
  int pretrain_epochs = 1500;
  int update_epochs = 500;
  int transfer_corrections = 10;
  int multi_arm_episodes_per_arm = 4;
  // Simulated seconds per episode; 0 is the task's own (60 s, the paper's minute).
  double episode_time_limit_s = 0.0;
  bool transfer = true;
  bool multi_arm = true;
  // "diffusion" (the paper's policy) by default since 2026-12-16: in the development runs of
  // docs/results/issue11 the MLP, trained by mean squared error, averaged the conflicting
  // labels that corrections add (gripper commands between open and closed, closing 9 mm beside
  // the fruit) and every correction mode lowered its success, while the diffusion policy did
  // not; its harvest protocol took about 10 minutes on the 2-core machine. "mlp" stays.
  std::string model = "diffusion";
  // DRC decay rate per control step: the offset halves in about 1.4 s at 10 Hz, long enough to
  // carry a short touch through one task phase (fixed before any run, not tuned).
  double decay_rate = 0.05;
  // The pose the policy observes under a correction (drc-arm --policy-pose): "measured" (the
  // paper's law on the real observation) or "uncorrected" (the offset taken out).
  std::string policy_pose = "measured";
  // drc-arm --chunk-blend-steps: actions of each new chunk cross-faded from the one it replaces.
  // 6 since 2026-12-24, the value every issue-11 results run since the sixth pass used (the
  // diffusion policy's target jumped 7-45 mm across a chunk boundary with 0, and harvest's
  // pretrained policy succeeded on 47/60 scenes instead of 39/60 with 6; docs/policy.md).
  int chunk_blend_steps = 6;
  // The simulated expert's parameters changed for this run, each "NAME=VALUE" for drc-console's
  // --expert-NAME VALUE (e.g. "handle-range-m=0.15"; docs/console.md lists them), passed to
  // every session of the run: demonstrations, corrections, transfer and multi-arm alike, since
  // they model one person. Empty: the expert as documented.
  std::vector<std::string> expert_flags;
  // Which corrections the main protocol retrains on (drc.v1.CorrectionSelection through the
  // server): "absolute" (the absolute episodes' takeover steps: the operator's own commands),
  // "interventions" (the DRC episodes' held, decaying and takeover steps), "whole" (every step
  // of every DRC episode: the paper's D_H as this project first read it), "successful" (whole
  // DRC episodes that succeeded), "all-successful" (whole corrected episodes of either method that
  // succeeded), "successful-interventions" (their held, decaying and takeover steps),
  // "drc+absolute" (the intervention steps of both). The default, "all-successful", is the one
  // mode measured to teach from a weak start and to lose nothing at the default start (the
  // tenth and eleventh passes of docs/results/issue11: harvest from 5 demonstrations 20 -> 49/60
  // and 31 -> 47/60 on seeds 1-3 and 4-6; from 20 demonstrations not below the earlier per-task
  // defaults on the same scenes: harvest 50/60 against absolute's 47, wipe 24/30 against whole's
  // 21).
  // Since 2026-12-24 the default is kPerTaskCorrections: each task's own mode, the ones measured
  // to teach from 5 demonstrations in the gripper frame (CorrectionsFor; the issue-11 fifteenth
  // to seventeenth passes): harvest "all-successful" (50/60 at round 3 against "absolute"'s
  // 44/60 on the same scenes), wipe "absolute" (26/30 against "all-successful"'s 22/30).
  std::string corrections = kPerTaskCorrections;
  // Every update leaves out the policy's own steps among this many before each press
  // (drc.v1.CorrectionSelection.exclude_before_press_steps): what the operator, by pressing,
  // judged to be going wrong. 0 (none) by default: with 13 (the simulated expert's reaction
  // plus confirmation time) harvest's operator steps in rounds 1-2 fell by about a fifth but
  // round 3 solved 83/120 scenes against 98/120 without it (issue 11, twenty-fifth pass;
  // docs/policy.md).
  int exclude_before_press_steps = 0;
  // Every update relabels the policy's own steps among this many before each press with the
  // press's correction (drc.v1.CorrectionSelection.relabel_before_press_steps: a DRC press's
  // offset on the pose, a takeover's first opening): the correction from the start of the
  // stretch the press judged, instead of leaving it out. 0 (none) by default, not with
  // exclude_before_press_steps: with 13 harvest's round 3 was not different from the runs
  // without it (92/120 against 97/120 on the same scenes, p = 0.40) and the DRC rate did not
  // fall over the rounds (issue 11, twenty-sixth pass; docs/policy.md).
  int relabel_before_press_steps = 0;
  // How each update's batches mix demonstrations and corrections: "equal" (the paper's) or
  // "proportional" (proto/convert.h, MixingNamed).
  std::string mixing = "equal";
  // Where the policy predicts its target positions (drc.v1.TrainingConfig.action_frame):
  // "base" (the arm's base frame) or "gripper" (relative to the measured gripper position).
  // Gripper since 2026-12-24, by the rule fixed before the issue-11 sixteenth pass: on the
  // default protocol's scenes its round 3 was not below the base frame's on either task (harvest
  // 57/60 against 52/60, wipe 25/30 against 23/30); docs/results/issue11/README.md.
  std::string action_frame = "gripper";
  // Which policy each round's update starts from: "previous" (the policy the round evaluated
  // and corrected: updates chain, the paper's reading) or "pretrained" (round 0's policy, on
  // the demonstrations and every round's corrections so far: no update inherits another's
  // drift). Round 1 is the same either way.
  // "pretrained" by default since 2026-12-16: chained updates lost harvest success in rounds 2
  // and 3 (30/60 at round 3 against 38/60 from the pretrained policy, seeds 1-3, the same scenes;
  // docs/results/issue11).
  std::string retrain_from = "pretrained";
  // After round 0's corrections, retrain the round-0 policy once per correction mode (and on the
  // demonstrations alone) and evaluate each on the same scenes: which data teaches.
  bool ablation = true;
  // --sweep: instead of the rounds, where DRC wins: per rail-settle scale (x the paper's error
  // magnitude; fresh demonstrations and pretraining each), absolute and DRC at each half-life
  // (and the adaptive rate) on the same correction scenes (Protocol::Sweep).
  bool sweep = false;
  std::vector<double> sweep_settle_scales = {0.0, 1.0, 2.0};
  std::vector<double> sweep_half_lives_s = {0.5, 1.4, 3.0, 6.0};
  // drc-policy --threads. 1 since 2026-12-17 (issue 17: faster on 2 cores); the results runs
  // before that date used 2, which repeats them exactly.
  int trainer_threads = 1;

  // The correction mode the rounds of `task` retrain on: `corrections`, or for
  // kPerTaskCorrections the task's own (harvest "all-successful", wipe "absolute").
  std::string CorrectionsFor(const std::string& task) const;

  // Shrinks the protocol for --quick (same code path, fewer episodes and epochs), except the
  // values `given` says the user set on the command line (it is asked with each one's flag,
  // e.g. "--corrections-per-round"; empty = none set).
  void ApplyQuick(const std::function<bool(const std::string& flag)>& given = nullptr);
  absl::Status Validate() const;
};

// Runs everything and writes results.json, report.md and the plots into out_dir.
absl::Status RunExperiment(const ExperimentOptions& options);

}  // namespace drc::experiment

#endif  // DRC_EXPERIMENT_PROTOCOL_H_
