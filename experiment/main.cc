// drc-experiment: the paper's protocol end to end with the real processes. Parses flags and
// runs the experiment.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "common/lock_checks.h"
#include "core/correction.h"
#include "experiment/protocol.h"
#include "experiment/report.h"
#include "proto/convert.h"

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  drc::experiment::ExperimentOptions options;
  CLI::App app{
      "drc-experiment: reproduces the paper's experiments (demonstrations, pretraining, "
      "three rounds of online imitation learning with DRC, DRC vs absolute, transfer, "
      "one operator and three arms) through drc-server, drc-policy, drc-arm and "
      "drc-console on 127.0.0.1, and writes results.json, report.md and plots."};
  app.add_option("--out", options.out_dir, "output folder")->capture_default_str();
  app.add_flag("--quick", options.quick,
               "reduced protocol (same code path) for smoke tests; flags given beside it keep "
               "their values");
  app.add_option("--seed", options.seed, "seed of the whole run")->capture_default_str();
  app.add_option("--update-seed", options.update_seed,
                 "training seed of the updates (default: --seed); the rest of the run repeats "
                 "exactly, so runs that differ only in it measure an update's spread");
  app.add_option("--time-scale", options.time_scale,
                 "--clock wall: simulated time runs this many times faster than the wall clock")
      ->capture_default_str();
  app.add_option("--clock", options.clock,
                 "lockstep (each step waits for its operator answer: the same results every "
                 "run, as fast as the machine goes) or wall (real-time loops at --time-scale)")
      ->capture_default_str();
  app.add_option("--task", options.tasks, "tasks to run (harvest, wipe)")->capture_default_str();
  app.add_option("--arms", options.arms, "simulated arms per task")->capture_default_str();
  app.add_option("--build-dir", options.build_dir,
                 "build tree holding the binaries (default: this program's own)");
  app.add_option("--model", options.model, "policy model: diffusion or mlp")->capture_default_str();
  auto* decay_rate =
      app.add_option("--decay-rate", options.decay_rate, "DRC decay rate per control step")
          ->capture_default_str();
  double decay_half_life_s = 0.0;
  app.add_option("--decay-half-life", decay_half_life_s,
                 "DRC decay as the offset's half-life in seconds of simulated time (the arms' "
                 "0.1 s control period converts it to a rate; instead of --decay-rate)")
      ->check(CLI::PositiveNumber)
      ->excludes(decay_rate);
  app.add_option("--policy-pose", options.policy_pose,
                 "pose the arms' policy observes under a correction: measured or uncorrected "
                 "(see drc-arm --help)")
      ->capture_default_str();
  app.add_option("--chunk-blend-steps", options.chunk_blend_steps,
                 "the arms cross-fade the first N actions of each new action chunk (see "
                 "drc-arm --help)")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
  app.add_option("--rounds", options.rounds, "online-learning rounds")->capture_default_str();
  app.add_option("--demonstrations", options.demos,
                 "teleop demonstrations per task before pretraining (the paper's 20; 5 start the "
                 "simulated policies about where the paper's start); the first "
                 "N scenes are the same whatever N, so runs differing only in it are nested")
      ->check(CLI::Range(1, 999))
      ->capture_default_str();
  app.add_option("--corrections-per-round", options.corrections_per_round,
                 "episodes the expert corrects per method per round (the paper's 10); the "
                 "first N scenes are the same whatever N, so runs differing only in it are nested")
      ->check(CLI::Range(1, 999))
      ->capture_default_str();
  app.add_option("--episode-time-limit-s", options.episode_time_limit_s,
                 "simulated seconds per episode (0: the task's own, 60 s; --quick: 30 s)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--corrections", options.corrections,
                 std::string("what the rounds retrain on: ") +
                     drc::experiment::kPerTaskCorrections + " (harvest " +
                     options.CorrectionsFor("harvest") + ", wipe " +
                     options.CorrectionsFor("wipe") + ") or one mode for every task: " +
                     drc::convert::CorrectionSelectionChoices() + " (see docs/policy.md)")
      ->capture_default_str();
  app.add_option("--exclude-before-press-steps", options.exclude_before_press_steps,
                 "every update leaves out the policy's own steps among the N before each press "
                 "(what the operator judged to be going wrong by pressing; docs/policy.md)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_option("--relabel-before-press-steps", options.relabel_before_press_steps,
                 "every update relabels the policy's own steps among the N before each press "
                 "with the press's correction (a DRC offset, a takeover's opening; "
                 "docs/policy.md)")
      ->check(CLI::Range(0, 1000))
      ->excludes("--exclude-before-press-steps")
      ->capture_default_str();
  app.add_option("--mixing", options.mixing,
                 "how each update's batches mix demonstrations and corrections: equal (half "
                 "each, the paper's) or proportional (every sample equally likely)")
      ->check(CLI::IsMember({"equal", "proportional"}))
      ->capture_default_str();
  app.add_option("--action-frame", options.action_frame,
                 "where the policy predicts its target positions: base (the arm's base frame) "
                 "or gripper (relative to the measured gripper position; docs/policy.md)")
      ->check(CLI::IsMember({"base", "gripper"}))
      ->capture_default_str();
  app.add_option("--retrain-from", options.retrain_from,
                 "the policy each round's update starts from: previous (updates chain) or "
                 "pretrained (round 0's policy, on every round's corrections so far)")
      ->capture_default_str();
  app.add_flag("!--no-ablation", options.ablation,
               "skip retraining the round-0 policy once per correction mode");
  app.add_flag("!--no-transfer", options.transfer, "skip the transfer to unseen fruits");
  app.add_flag("--sweep", options.sweep,
               "instead of the rounds: DRC against absolute per error magnitude and DRC "
               "half-life (and the adaptive rate), on the same scenes");
  app.add_option("--sweep-settle-scales", options.sweep_settle_scales,
                 "the rail settle per episode times these (1 = the paper's ~10 mm)")
      ->capture_default_str();
  app.add_option("--sweep-half-lives", options.sweep_half_lives_s, "DRC half-lives in seconds")
      ->capture_default_str();
  app.add_flag("!--no-multi-arm", options.multi_arm, "skip one expert on several arms");
  app.add_option("--expert", options.expert_flags,
                 "NAME=VALUE: a parameter of the simulated expert for every session of the run, "
                 "drc-console's --expert-NAME VALUE (repeatable; docs/console.md)");
  app.add_option("--pretrain-epochs", options.pretrain_epochs)->capture_default_str();
  app.add_option("--update-epochs", options.update_epochs)->capture_default_str();
  app.add_option("--trainer-threads", options.trainer_threads,
                 "drc-policy --threads (torch threads per job; runs before 2026-12-17 used 2)")
      ->capture_default_str();
  std::vector<std::string> summarize;
  app.add_option("--summarize", summarize,
                 "run nothing: read these runs' results.json (one folder per seed) and write "
                 "summary.md, summary.json and plots of the spread into --out");
  CLI11_PARSE(app, argc, argv);
  if (options.quick) {
    options.ApplyQuick([&](const std::string& flag) { return app.count(flag) > 0; });
  }
  if (decay_half_life_s > 0.0) {
    options.decay_rate =
        drc::core::DecayRateForHalfLife(decay_half_life_s, drc::experiment::kArmPeriodS);
  }
  const absl::Status status = summarize.empty()
                                  ? drc::experiment::RunExperiment(options)
                                  : drc::experiment::WriteSummary(summarize, options.out_dir);
  if (!status.ok()) {
    std::fprintf(stderr, "drc-experiment: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}
