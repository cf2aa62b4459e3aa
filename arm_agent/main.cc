// drc-arm: the agent on a robot's computer. Parses flags and runs the agent.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "arm_agent/arm_app.h"
#include "common/lock_checks.h"
#include "common/scheduling.h"
#include "core/correction.h"

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  drc::arm::ArmOptions options;
  drc::arm::AgentConfig& agent = options.agent;
  drc::core::ControllerConfig& controller = agent.controller;
  std::string token_file;
  double stale_timeout_ms = 100.0;
  double workspace_half_m = 0.0;

  CLI::App app{
      "drc-arm: runs a robot arm's policy, applies the operator's corrections, keeps the "
      "arm inside its safety limits and uploads every step to drc-server."};
  CLI::Option* server =
      app.add_option("--server", options.link.server_address, "drc-server address, host:port")
          ->required();
  CLI::Option* arm_id =
      app.add_option("--arm-id", agent.arm_id, "this arm's id, unique in the fleet")->required();
  app.add_option("--token", options.link.token, "bearer token with the 'arm' role");
  app.add_option("--token-file", token_file, "file holding the token (instead of --token)");
  app.add_option("--backend", options.backend, "robot backend: sim")->capture_default_str();
  CLI::Option* task = app.add_option("--task", agent.task, "harvest or wipe")->required();
  app.add_option("--object", agent.object,
                 "harvest: raspberry, orange_tomato, green_tomato; wipe: stain");
  app.add_option("--seed", agent.seed, "seed of the first episode the arm starts on its own")
      ->capture_default_str();
  app.add_option("--time-scale", agent.time_scale,
                 "run simulated time this many times faster than the wall clock")
      ->capture_default_str();
  app.add_option("--clock", agent.clock,
                 "wall: a fixed period on the wall clock (times --time-scale); lockstep (sim): "
                 "run a step only once its operator input (or the server's 'nothing') has "
                 "arrived, as fast as the machine allows, the same in every run")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, drc::arm::ClockMode>{{"wall", drc::arm::ClockMode::kWall},
                                                     {"lockstep", drc::arm::ClockMode::kLockstep}},
          CLI::ignore_case))
      ->capture_default_str();
  app.add_option("--period-s", controller.period_s, "control period")->capture_default_str();
  app.add_option("--sim-settle-scale", options.sim_settle_scale,
                 "sim: the rail's per-episode settle (the paper's ~10 mm misalignment) times "
                 "this; 0 = none (docs/simulation.md)")
      ->capture_default_str();
  app.add_option("--spool", options.spool_path,
                 "SQLite spool of unacknowledged steps (default drc-arm-<id>.spool)");
  // Option callbacks run before CLI11 checks required options: listing needs none of them.
  app.add_flag_callback(
      "--list-quarantine",
      [&] {
        options.list_quarantine = true;
        for (CLI::Option* option : {server, arm_id, task}) option->required(false);
      },
      "print the steps and episode events the server rejected for good (kept in the spool's "
      "quarantine; one line each: episode, step or start/end, when, reason) and exit; needs "
      "only --spool (or --arm-id)");
  app.add_option(
         "--policy", options.policy,
         "scripted (sim-only baseline), none (wait for a pushed policy) or an artifact file")
      ->capture_default_str();
  std::string on_link_loss = agent.hold_on_link_loss ? "hold" : "continue";
  app.add_option("--on-link-loss", on_link_loss,
                 "hold: finish the executing chunk and hold; continue: keep running")
      ->check(CLI::IsMember({"hold", "continue"}))
      ->capture_default_str();
  app.add_option("--episodes", agent.episodes,
                 "run N episodes on its own, upload them and exit (0: wait for the server)")
      ->capture_default_str();
  app.add_option("--method", options.method, "correction method: drc, absolute or teleop")
      ->capture_default_str();
  auto* decay_rate = app.add_option("--decay-rate", controller.initial_params.decay_rate,
                                    "DRC decay rate r per control step, in [0, 1)")
                         ->capture_default_str();
  double decay_half_life_s = 0.0;
  app.add_option("--decay-half-life", decay_half_life_s,
                 "DRC decay as the offset's half-life in seconds (converted to a rate with "
                 "--period-s; instead of --decay-rate)")
      ->check(CLI::PositiveNumber)
      ->excludes(decay_rate);
  app.add_flag("--decay-adaptive", controller.initial_params.adaptive_decay,
               "DRC: adapt the decay rate by the operator's next press (the half-life doubles "
               "when a press pushes on along the decaying offset, halves on a counter-"
               "correction; core/adaptive_decay.h)");
  app.add_option("--policy-pose", agent.policy_pose,
                 "pose the policy observes under a correction: measured (as recorded) or "
                 "uncorrected (the applied offset taken out, so the offset is added once)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, drc::arm::PolicyPose>{
              {"measured", drc::arm::PolicyPose::kMeasured},
              {"uncorrected", drc::arm::PolicyPose::kUncorrected}},
          CLI::ignore_case))
      ->capture_default_str();
  app.add_option("--chunk-blend-steps", controller.chunk.blend_steps,
                 "cross-fade the first N actions of each new action chunk from the chunk it "
                 "replaces (0: switch at once; core/chunk_executor.h)")
      ->capture_default_str();
  app.add_option("--motion-scale", controller.initial_params.motion_scale,
                 "arm displacement per unit of handle displacement")
      ->capture_default_str();
  app.add_option("--dataset-tag", options.dataset_tag,
                 "tag of episodes the arm starts on its own: demo, corrected, evaluation")
      ->capture_default_str();
  app.add_option("--round", agent.round, "online-learning round of those episodes")
      ->capture_default_str();
  app.add_option("--label", agent.label, "label of those episodes");
  app.add_option("--time-limit-s", agent.time_limit_s, "episode time limit (simulated)")
      ->capture_default_str();
  app.add_option("--max-offset-m", controller.limits.max_offset_translation_m,
                 "largest correction offset, translation")
      ->capture_default_str();
  app.add_option("--max-offset-rad", controller.limits.max_offset_rotation_rad,
                 "largest correction offset, rotation")
      ->capture_default_str();
  app.add_option("--max-speed-mps", controller.limits.max_speed_mps, "largest target speed")
      ->capture_default_str();
  app.add_option("--workspace-half-m", workspace_half_m,
                 "if set, the workspace box is +-this in x and y and [0, 2*this] in z");
  app.add_option("--stale-timeout-ms", stale_timeout_ms,
                 "operator input older than this counts as a released pedal")
      ->capture_default_str();
  app.add_option("--telemetry-hz", agent.telemetry_hz, "telemetry rate")->capture_default_str();
  app.add_option("--telemetry-frames-hz", agent.telemetry_frames_hz,
                 "camera frames in telemetry per second (0: none)")
      ->capture_default_str();
  app.add_option("--record-video", options.record_video_dir,
                 "write each episode's camera views with target and correction to DIR/<id>.avi");
  app.add_flag("--record-images", agent.record_images, "keep JPEG frames in every step record");
  app.add_option("--link-dead-after-s", options.link.dead_after_s,
                 "cut the server link after this long without a message from the server (the arm "
                 "holds and reconnects)")
      ->check(CLI::Range(0.2, 600.0))
      ->capture_default_str();
  app.add_option("--tls-ca", options.link.tls_ca_file,
                 "CA certificate of the server (enables TLS)");
  app.add_option("--tls-cert", options.link.tls_cert_file, "this arm's certificate (mutual TLS)");
  app.add_option("--tls-key", options.link.tls_key_file, "this arm's private key (mutual TLS)");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  int realtime_priority = 0;
  app.add_option("--realtime-priority", realtime_priority,
                 "SCHED_FIFO priority (1-98) of the control loop, the server link (operator "
                 "input) and inference; recording and policy loading stay at normal priority; 0 = "
                 "normal scheduling for all (docs/deployment.md, \"Real-time priority\")")
      ->check(CLI::Range(0, drc::common::kMaxRealtimePriority))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Before any thread starts, so that the link's and gRPC's threads inherit it.
  if (absl::Status status = drc::common::ApplyRealtimePriorityFlag(realtime_priority);
      !status.ok()) {
    std::cerr << "drc-arm: " << status.message() << "\n";
    return 2;
  }
  agent.hold_on_link_loss = on_link_loss == "hold";

  if (!token_file.empty()) {
    std::ifstream in(token_file);
    if (!in || !std::getline(in, options.link.token) || options.link.token.empty()) {
      std::cerr << "drc-arm: cannot read a token from --token-file " << token_file << "\n";
      return 2;
    }
  }
  controller.stale_input_timeout_ns = static_cast<int64_t>(stale_timeout_ms * 1e6);
  if (decay_half_life_s > 0.0) {
    controller.initial_params.decay_rate =
        drc::core::DecayRateForHalfLife(decay_half_life_s, controller.period_s);
  }
  if (workspace_half_m > 0.0) {
    options.workspace_overridden = true;
    controller.limits.workspace_min_m = Eigen::Vector3d(-workspace_half_m, -workspace_half_m, 0.0);
    controller.limits.workspace_max_m =
        Eigen::Vector3d(workspace_half_m, workspace_half_m, 2.0 * workspace_half_m);
  }
  return drc::arm::RunArm(options);
}
