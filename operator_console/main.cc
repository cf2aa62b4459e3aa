// drc-console: the operator's program. Parses flags and runs one subcommand.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "common/lock_checks.h"
#include "common/scheduling.h"
#include "operator_console/commands.h"
#include "operator_console/export.h"
#include "operator_console/names.h"
#include "operator_console/operate.h"
#include "proto/convert.h"

namespace {

namespace client = drc::client;

// Applies a name parser to a CLI11 string, failing the parse with its message.
template <typename T, typename Parser>
T ParseOrExit(const std::string& text, Parser parse) {
  absl::StatusOr<T> value = parse(text);
  if (!value.ok()) throw CLI::ValidationError(std::string(value.status().message()));
  return *value;
}

void AddFilterFlags(CLI::App* sub, drc::console::EpisodeFilterFlags& f) {
  sub->add_option("--id", f.episode_ids, "only these episode ids (repeatable)");
  sub->add_option("--arm", f.arm, "arm id");
  sub->add_option("--task", f.task, "harvest or wipe");
  sub->add_option("--object", f.object, "raspberry, orange_tomato, green_tomato, stain");
  sub->add_option("--policy-version", f.policy_version, "policy version");
  sub->add_option("--method", f.method, "drc, absolute or teleop");
  sub->add_option("--tag", f.tag, "dataset tag: demo, corrected or evaluation");
  sub->add_option("--label", f.label, "episode label");
  sub->add_option("--round", f.round, "online-learning round (0 = pretraining)");
  sub->add_option("--min-score", f.min_score, "score at least");
  sub->add_option("--max-score", f.max_score, "score at most");
  sub->add_flag("--ended", f.ended_only, "only episodes that have ended");
}

}  // namespace

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  client::ConnectionOptions connection;
  std::string token_file;
  bool json = false;

  CLI::App app{
      "drc-console: supervise the arms (operate) and drive the learning loop (episodes, train, "
      "policies) on drc-server. Errors print the gRPC status code and exit non-zero."};
  app.require_subcommand(1);
  app.fallthrough();
  app.add_option("--server", connection.server, "drc-server address, host:port")
      ->envname("DRC_SERVER")
      ->capture_default_str();
  app.add_option("--token", connection.token,
                 "bearer token (operator role to command; viewer to read)")
      ->envname("DRC_TOKEN");
  app.add_option("--token-file", token_file, "file holding the token (instead of --token)");
  app.add_option("--tls-ca", connection.tls_ca_file, "CA certificate of the server (enables TLS)");
  app.add_option("--tls-cert", connection.tls_cert_file,
                 "this console's certificate (mutual TLS, with --tls-key)");
  app.add_option("--tls-key", connection.tls_key_file, "this console's private key");
  app.add_option("--deadline-s", connection.deadline_s, "deadline of every unary call")
      ->capture_default_str();
  app.add_flag("--json", json, "machine-readable JSON instead of tables");

  std::function<int()> run;
  auto with_client = [&](std::function<absl::Status(const client::ServerClient&)> command) {
    run = [&connection, command] {
      return drc::console::RunCommand(connection, command, std::cerr);
    };
  };

  CLI::App* arms = app.add_subcommand("arms", "every arm: id, state, task, mode, policy version");
  arms->callback([&] {
    with_client(
        [&](const client::ServerClient& c) { return drc::console::RunArms(c, json, std::cout); });
  });

  CLI::App* episodes = app.add_subcommand("episodes", "query recorded episodes");
  episodes->require_subcommand(1);
  drc::console::EpisodeFilterFlags filter;
  size_t limit = 100;
  CLI::App* list = episodes->add_subcommand("list", "episodes matching the filters, newest first");
  AddFilterFlags(list, filter);
  list->add_option("--limit", limit, "at most this many rows (0 = all)")->capture_default_str();
  list->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunEpisodesList(c, filter, limit, json, std::cout);
    });
  });
  std::string episode_id;
  bool with_steps = false;
  bool with_images = false;
  CLI::App* show = episodes->add_subcommand("show", "one episode (and its steps)");
  show->add_option("episode_id", episode_id, "episode id")->required();
  show->add_flag("--steps", with_steps, "list every step");
  show->add_flag("--images", with_images, "include the stored camera frames (with --json)");
  show->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunEpisodesShow(c, episode_id, with_steps, with_images, json, std::cout);
    });
  });
  std::string mark_outcome;
  CLI::App* mark = episodes->add_subcommand(
      "mark", "record your judgement of an ended episode; it wins over the backend's score");
  mark->add_option("episode_id", episode_id, "episode id")->required();
  mark->add_option("--outcome", mark_outcome, "success, partial, failure, or none to clear")
      ->required()
      ->check(CLI::IsMember({"success", "partial", "failure", "none"}));
  mark->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunEpisodesMark(c, episode_id, mark_outcome, json, std::cout);
    });
  });
  CLI::App* stats = episodes->add_subcommand(
      "stats",
      "intervention rate (mean ± std) per task, round and method; success per policy "
      "version and object");
  AddFilterFlags(stats, filter);
  stats->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunEpisodesStats(c, filter, json, std::cout);
    });
  });

  drc::console::ExportFlags export_flags;
  CLI::App* export_cmd = episodes->add_subcommand(
      "export",
      "write ended episodes to an HDF5 file robomimic reads (docs/export.md); the file appears "
      "whole or not at all");
  AddFilterFlags(export_cmd, export_flags.filter);
  export_cmd->add_option("--out", export_flags.out_path, "the .hdf5 file to write")->required();
  export_cmd->add_option("--format", export_flags.format, "robomimic")->capture_default_str();
  export_cmd->add_flag("--images", export_flags.images,
                       "also the camera frames the episodes were recorded with, as uint8 RGB");
  export_cmd->add_option("--outcome-at-least", export_flags.outcome_at_least,
                         "success, partial or failure (the operator's mark, else the score)");
  export_cmd->add_option("--started-after", export_flags.started_after,
                         "RFC 3339 time, e.g. 2026-12-16T20:00:00Z");
  export_cmd->add_option("--started-before", export_flags.started_before, "RFC 3339 time");
  export_cmd->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunEpisodesExport(c, export_flags, json, std::cout);
    });
  });

  drc::console::TrainFlags train_flags;
  CLI::App* train = app.add_subcommand("train", "queue a training job now");
  train->add_option("--task", train_flags.task, "task to train for");
  train->add_option("--object", train_flags.object, "only episodes with this object");
  train->add_option("--base", train_flags.base_policy_version,
                    "parent to warm-start from ('' the newest drc trained, 'none' from scratch)");
  train->add_option("--model", train_flags.model, "diffusion (default) or mlp");
  train->add_option("--epochs", train_flags.epochs, "0 = the trainer's default");
  train->add_option("--batch-size", train_flags.batch_size, "0 = default");
  train->add_option("--learning-rate", train_flags.learning_rate, "0 = default");
  train->add_option("--seed", train_flags.seed, "training seed");
  train->add_flag("--use-images", train_flags.use_images, "learn from the images too");
  train->add_option("--corrections", train_flags.corrections,
                    "which corrections teach: " + drc::convert::CorrectionSelectionChoices() +
                        " ('' = the server's default; docs/policy.md)");
  train->add_option("--mixing", train_flags.mixing,
                    "how batches mix demonstrations and corrections: equal (the paper's, the "
                    "default) or proportional (every sample equally likely)");
  train
      ->add_option("--action-frame", train_flags.action_frame,
                   "where the policy predicts its target positions: base or gripper (relative to "
                   "the measured gripper; '' = the parent's, or base)")
      ->check(CLI::IsMember({"", "base", "gripper"}));
  train->add_option("--context-steps", train_flags.context_steps,
                    "steps before each press kept with an intervention selection");
  train->add_option("--exclude-before-press-steps", train_flags.exclude_before_press_steps,
                    "the policy's own steps among the N before each press left out of the "
                    "corrections (what the operator judged to be going wrong by pressing)");
  train->add_option("--relabel-before-press-steps", train_flags.relabel_before_press_steps,
                    "the policy's own steps among the N before each press relabelled with the "
                    "press's correction (a DRC offset, a takeover's opening)");
  train->add_flag("--deploy", train_flags.deploy_on_success,
                  "deploy the result to every arm of the task when it succeeds");
  train->add_flag("--wait", train_flags.wait, "follow the job until it finishes");
  train->add_option("--timeout-s", train_flags.wait_timeout_s, "give up waiting after this long");
  train->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunTrain(c, train_flags, json, std::cout, std::cerr);
    });
  });

  std::string job_id;
  std::string job_state;
  uint32_t job_limit = 50;
  CLI::App* jobs = app.add_subcommand("jobs", "training jobs");
  jobs->add_option("--job", job_id, "one job by id");
  jobs->add_option("--state", job_state, "queued, running, succeeded, failed, cancelled");
  jobs->add_option("--limit", job_limit, "at most this many")->capture_default_str();
  jobs->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunJobs(c, job_id, job_state, job_limit, json, std::cout);
    });
  });

  CLI::App* policies = app.add_subcommand("policies", "stored policy versions and rollout");
  policies->require_subcommand(1);
  std::string policy_task;
  std::string version;
  std::vector<std::string> deploy_arms;
  CLI::App* plist = policies->add_subcommand("list", "stored versions and what each arm runs");
  plist->add_option("--task", policy_task, "only this task");
  plist->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunPoliciesList(c, policy_task, json, std::cout);
    });
  });
  CLI::App* deploy = policies->add_subcommand("deploy", "push a version to all or named arms");
  deploy->add_option("version", version, "policy version")->required();
  deploy->add_option("--arm", deploy_arms, "only these arms (repeatable)");
  deploy->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunDeploy(c, version, deploy_arms, json, std::cout);
    });
  });
  std::string import_module, import_spec, import_task;
  CLI::App* import_cmd = policies->add_subcommand(
      "import",
      "register a TorchScript module trained elsewhere as a new version (examples/python/, "
      "docs/export.md); it is checked as an arm will check it before anything is sent");
  import_cmd->add_option("module", import_module, "the .pt file torch.jit.save wrote")->required();
  import_cmd
      ->add_option("--spec", import_spec,
                   "its import spec (JSON: feature count, horizon, history, "
                   "normalisation)")
      ->required();
  import_cmd->add_option("--task", import_task, "the task it is for (default: the spec's)");
  import_cmd->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunPoliciesImport(c, import_module, import_spec, import_task, json,
                                             std::cout);
    });
  });

  CLI::App* rollback = policies->add_subcommand(
      "rollback", "deploy an earlier version again (the previous one without VERSION)");
  rollback->add_option("version", version, "policy version");
  rollback->add_option("--arm", deploy_arms, "only these arms (repeatable)");
  rollback->callback([&] {
    with_client([&](const client::ServerClient& c) {
      return drc::console::RunRollback(c, version, deploy_arms, json, std::cout);
    });
  });

  drc::console::OperateOptions op;
  std::string method = "drc";
  std::string tag;
  std::string arms_all;
  std::string pedal_key = "BTN_0";
  std::string gripper_key = "BTN_1";
  std::string axis_map;
  uint64_t seed = 1;
  bool expert_seed_set = false;
  CLI::App* operate = app.add_subcommand(
      "operate",
      "live supervision: every arm's state, the handle and pedal to the selected arm; "
      "with --episodes N, run N episodes per arm and exit");
  operate->add_option("--input", op.input, "keyboard, evdev:PATH, replay:FILE or sim-expert")
      ->capture_default_str();
  operate->add_option("--record-input", op.record_input,
                      "write the input stream (JSON lines, replayable with --input replay:FILE)");
  operate->add_option("--arm", op.arms, "arm to drive / supervise / run episodes on (repeatable)");
  operate->add_option("--arms", arms_all, "'all': every arm the server knows")
      ->check(CLI::IsMember({"all"}));
  operate->add_option("--method", method, "drc, absolute or teleop (expert and episodes)")
      ->capture_default_str();
  operate->add_option("--decay-rate", op.plan.decay_rate,
                      "DRC decay rate for the episodes (0 = the arm's)");
  operate->add_option("--episodes", op.episodes, "episodes to run per arm, then exit")
      ->capture_default_str();
  operate->add_option("--dataset-tag", tag,
                      "demo, corrected or evaluation (default: demo for teleop, else corrected)");
  operate->add_option("--round", op.plan.round, "online-learning round of the episodes");
  operate->add_option("--seed", seed, "scene seed of the first episode (then +1 each)")
      ->capture_default_str();
  operate->add_option("--object", op.plan.object, "object for the episodes ('' = the arm's)");
  operate->add_option("--label", op.plan.label, "label for the episodes");
  operate->add_option("--time-limit-s", op.plan.time_limit_s,
                      "episode time limit, simulated (0 = the task's)");
  operate->add_option("--time-scale", op.time_scale, "the arms' --time-scale (simulated time)")
      ->capture_default_str();
  operate->add_option("--period-s", op.period_s, "the arms' control period")->capture_default_str();
  operate
      ->add_option("--clock", op.clock,
                   "wall, or lockstep: the --arm arms run drc-arm --clock lockstep and this "
                   "console answers each of their steps (sim-expert only; same run every time)")
      ->check(CLI::IsMember({"wall", "lockstep"}))
      ->capture_default_str();
  operate->add_option("--rate-hz", op.rate_hz, "input samples per second while the pedal is held")
      ->capture_default_str();
  operate->add_option("--timeout-s", op.timeout_s, "give up after this long (0 = automatic)");
  operate->add_option("--console-name", op.console_name, "name shown to the server")
      ->capture_default_str();
  operate->add_flag("--plain", op.plain, "plain lines instead of the ncurses table");
  operate->add_flag("--view", op.view, "camera window of the selected arm (needs a display)");
  operate->add_flag("--watch-only", op.watch_only, "never send input");
  operate->add_option("--pedal-key", pedal_key, "evdev: pedal key or button (BTN_0, KEY_B, ...)")
      ->capture_default_str();
  operate->add_option("--gripper-key", gripper_key, "evdev: gripper toggle ('' = none)")
      ->capture_default_str();
  operate->add_option(
      "--axis-map", axis_map,
      "evdev: handle axis from device axis, e.g. x=-Y,y=-X,z=-Z,rx=-RY,ry=-RX,rz=-RZ");
  operate
      ->add_option("--evdev-speed-mps", op.evdev.max_speed_mps,
                   "evdev: handle speed at full deflection")
      ->capture_default_str();
  operate
      ->add_option("--evdev-rate-radps", op.evdev.max_rate_radps,
                   "evdev: handle rotation rate at full deflection")
      ->capture_default_str();
  operate
      ->add_option("--evdev-full-scale", op.evdev.rel_full_scale,
                   "evdev: full deflection of a relative axis")
      ->capture_default_str();
  operate->add_option("--evdev-deadzone", op.evdev.deadzone, "evdev: deadzone fraction")
      ->capture_default_str();
  operate
      ->add_option("--key-step-m", op.keyboard.translation_step_m,
                   "keyboard: handle step per key press")
      ->capture_default_str();
  operate
      ->add_option("--key-step-rad", op.keyboard.rotation_step_rad,
                   "keyboard: rotation step per key press")
      ->capture_default_str();
  drc::console::ExpertConfig& ex = op.expert;
  operate->add_option("--expert-reaction-delay-s", ex.reaction_delay_s, "expert: reaction delay")
      ->capture_default_str();
  operate->add_option("--expert-hand-speed-mps", ex.max_hand_speed_mps, "expert: hand speed")
      ->capture_default_str();
  operate
      ->add_option("--expert-hand-rate-radps", ex.max_hand_rate_radps, "expert: hand rotation rate")
      ->capture_default_str();
  operate->add_option("--expert-gain", ex.hand_gain_per_s, "expert: hand gain per second")
      ->capture_default_str();
  operate->add_option("--expert-hand-noise-m", ex.hand_noise_m, "expert: hand tremor (std)")
      ->capture_default_str();
  operate
      ->add_option("--expert-perception-noise-m", ex.perception_noise_m,
                   "expert: eyes' error (std)")
      ->capture_default_str();
  operate->add_option("--expert-tolerance-m", ex.tolerance_m, "expert: close enough")
      ->capture_default_str();
  operate->add_option("--expert-settle-s", ex.settle_s, "expert: time within tolerance to let go")
      ->capture_default_str();
  operate
      ->add_option("--expert-switch-cost-s", ex.switch_cost_s,
                   "expert: time to turn to another arm")
      ->capture_default_str();
  operate
      ->add_option("--expert-attention-threshold", ex.attention_threshold,
                   "expert: needs-attention worth looking at")
      ->capture_default_str();
  operate
      ->add_option("--expert-engage-still-s", ex.engage_still_s,
                   "expert: seconds an arm stands still in an episode before it calls for a "
                   "correction (besides the sim's failing)")
      ->capture_default_str();
  operate
      ->add_option("--expert-handle-range-m", ex.handle_range_m,
                   "expert: handle range before re-gripping")
      ->capture_default_str();
  operate->add_option("--expert-clutch-s", ex.clutch_s, "expert: time to re-grip")
      ->capture_default_str();
  operate
      ->add_option("--expert-gripper-time-s", ex.gripper_time_s,
                   "expert: time to close or open the gripper")
      ->capture_default_str();
  operate
      ->add_option("--expert-escalate-after-s", ex.escalate_after_s,
                   "expert: time at the offset cap before a drc correction goes on as absolute")
      ->capture_default_str();
  operate
      ->add_option("--expert-drc-patience-s", ex.drc_patience_s,
                   "expert: pedal time without the correction delivered before a drc "
                   "correction goes on as absolute")
      ->capture_default_str();
  operate
      ->add_option("--expert-drc-counts-policy-motion", ex.drc_counts_policy_motion,
                   "expert: under drc near a hanging fruit, correct the miss along the arm's "
                   "line of motion at the fruit's depth instead of where it is heading now "
                   "(true/false)")
      ->capture_default_str();
  operate
      ->add_option("--expert-regrip-keeps-settle", ex.regrip_keeps_settle,
                   "expert: a re-grip of the handle keeps how long the correction has looked "
                   "done, so a correction done through the re-grip is let go of (true/false)")
      ->capture_default_str();
  operate
      ->add_option("--expert-regrip-by-indexing", ex.regrip_by_indexing,
                   "expert: under drc and absolute, re-grip the handle with its indexing "
                   "button, the pedal held, so the arm keeps the correction (true/false)")
      ->capture_default_str();
  operate
      ->add_option("--expert-jaws-shut-below", ex.jaws_shut_below,
                   "expert: jaws narrower than this fraction of their stroke are shut on "
                   "nothing while the fruit hangs (the expert takes the gripper and opens them)")
      ->capture_default_str();
  operate
      ->add_option("--expert-drc-patience-excludes-gripper", ex.drc_patience_excludes_gripper,
                   "expert: under drc, time holding a taken gripper does not count toward "
                   "--expert-drc-patience-s (true/false)")
      ->capture_default_str();
  operate
      ->add_option("--expert-drc-gripper-takeover-as-absolute", ex.drc_gripper_takeover_as_absolute,
                   "expert: under drc, a correction in which it takes the gripper from the policy "
                   "goes on as absolute at once (true/false)")
      ->capture_default_str();
  operate
      ->add_option("--expert-confirm-failing-s", ex.confirm_failing_s,
                   "expert: how long it must have seen an arm heading for a failure, without a "
                   "break, before it presses (seconds; 0: at once)")
      ->capture_default_str();
  operate->add_option("--expert-seed", ex.seed, "expert: noise seed (default: --seed)")
      ->each([&](const std::string&) { expert_seed_set = true; });
  int realtime_priority = 0;
  operate
      ->add_option("--realtime-priority", realtime_priority,
                   "SCHED_FIFO priority (1-98) of the session: the input loop, the stream to the "
                   "server and the view it reads; 0 = normal scheduling (docs/deployment.md, "
                   "\"Real-time priority\")")
      ->check(CLI::Range(0, drc::common::kMaxRealtimePriority))
      ->capture_default_str();
  operate->callback([&] {
    op.json = json;
    op.all_arms = arms_all == "all";
    op.method = ParseOrExit<drc::v1::CorrectionMethod>(method, drc::console::ParseMethod);
    op.plan.method = op.method;
    op.plan.seed = seed;
    if (!expert_seed_set) op.expert.seed = seed;
    op.plan.dataset_tag =
        tag.empty()
            ? (op.method == drc::v1::CORRECTION_METHOD_TELEOP ? drc::v1::DATASET_TAG_DEMO
                                                              : drc::v1::DATASET_TAG_CORRECTED)
            : ParseOrExit<drc::v1::DatasetTag>(tag, drc::console::ParseTag);
    op.plan.episodes = op.episodes;
    op.evdev.pedal_code = ParseOrExit<int>(pedal_key, drc::console::ParseKeyCode);
    op.evdev.gripper_code =
        gripper_key.empty() ? -1 : ParseOrExit<int>(gripper_key, drc::console::ParseKeyCode);
    if (!axis_map.empty()) {
      if (absl::Status parsed = drc::console::ParseAxisMap(axis_map, op.evdev); !parsed.ok()) {
        throw CLI::ValidationError(std::string(parsed.message()));
      }
    }
    run = [&op, &connection, &realtime_priority] {
      // Before the session starts a thread, so that the link's and gRPC's threads inherit it.
      if (absl::Status status = drc::common::ApplyRealtimePriorityFlag(realtime_priority);
          !status.ok()) {
        std::cerr << "drc-console: " << status.message() << "\n";
        return 2;
      }
      op.connection = connection;
      return drc::console::RunOperate(op);
    };
  });

  // Every subcommand's --help names the global flags, which CLI11 lists only at the top.
  const std::string globals =
      "Global flags (before or after the subcommand): --server HOST:PORT, --token TOKEN or "
      "--token-file FILE, --tls-ca/--tls-cert/--tls-key, --deadline-s, --json; see "
      "drc-console --help.";
  std::function<void(CLI::App*)> add_footer = [&](CLI::App* command) {
    for (CLI::App* sub : command->get_subcommands({})) {
      sub->footer(globals);
      add_footer(sub);
    }
  };
  add_footer(&app);
  CLI11_PARSE(app, argc, argv);
  if (!token_file.empty()) {
    std::ifstream in(token_file);
    if (!in) {
      std::cerr << "error: cannot read --token-file " << token_file << "\n";
      return 1;
    }
    std::getline(in, connection.token);
  }
  return run ? run() : 1;
}
