#include "arm_agent/agent.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "arm_agent/inference_worker.h"
#include "arm_agent/loop_inbox.h"
#include "arm_agent/policy_updater.h"
#include "arm_agent/recorder.h"
#include "common/log.h"
#include "proto/convert.h"

// The control loop and the wiring of the agent's threads. Each other thread has its own file:
// inference_worker.h (inference and the policy swap), recorder.h (records, spool, video, wall
// telemetry), policy_updater.h (pushed policies), loop_inbox.h (what the link hands the loop).

namespace drc::arm {
namespace {

// Lockstep: an unanswered Telemetry is sent again this often (a lost message or a reconnect
// then only pauses the simulation).
constexpr int64_t kLockstepResendNs = 500'000'000;

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("arm"); }

uint64_t RandomBootId() {
  std::random_device device;
  return (static_cast<uint64_t>(device()) << 32) ^ device();
}

std::optional<core::ModeEvent> ToModeEvent(drc::v1::ModeCommand::Command command) {
  switch (command) {
    case drc::v1::ModeCommand::COMMAND_HOLD:
      return core::ModeEvent::kHold;
    case drc::v1::ModeCommand::COMMAND_RESUME:
      return core::ModeEvent::kResume;
    case drc::v1::ModeCommand::COMMAND_ESTOP:
      return core::ModeEvent::kEStop;
    case drc::v1::ModeCommand::COMMAND_RESET_ESTOP:
      return core::ModeEvent::kResetEStop;
    default:
      return std::nullopt;
  }
}

RecorderOptions RecorderOptionsFor(const AgentConfig& config) {
  RecorderOptions options;
  options.record_images = config.record_images;
  options.send_telemetry = config.clock != ClockMode::kLockstep;
  options.telemetry_hz = config.telemetry_hz;
  options.telemetry_frames_hz = config.telemetry_frames_hz;
  return options;
}

}  // namespace

// Run() is the control loop. The other threads' parts (the members from `policies` to
// `updater`) keep their state behind the interfaces of their headers; the members after them
// are the loop's own.
struct ArmAgent::Impl {
  Impl(AgentConfig config_in, std::unique_ptr<ArmBackend> backend_in, ObservationBuilder build,
       std::shared_ptr<const policy::Policy> initial, PolicyLoader loader,
       std::unique_ptr<Spool> spool_in, LinkConfig link_config,
       std::unique_ptr<EpisodeVideoSink> video_in)
      : config(std::move(config_in)),
        backend(std::move(backend_in)),
        build_observation(std::move(build)),
        spool(std::move(spool_in)),
        video(std::move(video_in)),
        controller(config.controller),
        clock(config.clock, config.controller.period_s, config.time_scale, config.steady_ns),
        boot_id(RandomBootId()),
        policies(std::move(initial)),
        inbox(clock.lockstep()),
        link(std::make_unique<ServerLink>(std::move(link_config), Hello(), spool.get(),
                                          &spool_mutex, LinkToLoop())),
        telemetry(&clock, config.controller.limits.max_offset_translation_m, link.get(), &counters),
        inference(&policies),
        recorder(RecorderOptionsFor(config), &clock, spool.get(), &spool_mutex, link.get(),
                 video.get(), &telemetry, &counters),
        updater(
            std::move(loader), &policies,
            [this](const std::string& version) { link->SetPolicyVersion(version); },
            [this](drc::v1::PolicyAck ack) { link->SendPolicyAck(std::move(ack)); }) {}

  drc::v1::ArmHello Hello() const {
    drc::v1::ArmHello hello;
    hello.set_arm_id(config.arm_id);
    hello.set_backend(backend->name());
    hello.set_task(config.task);
    hello.set_object(config.object);
    for (const std::string& capability : backend->capabilities())
      hello.add_capabilities(capability);
    const std::shared_ptr<const policy::Policy> initial = policies.Active();
    hello.set_policy_version(initial ? initial->version() : "");
    hello.set_control_period_s(config.controller.period_s);
    hello.set_protocol_revision(1);
    hello.set_clock(clock.lockstep() ? drc::v1::CLOCK_MODE_LOCKSTEP : drc::v1::CLOCK_MODE_WALL);
    hello.set_boot_id(boot_id);
    return hello;
  }

  // What the link's threads hand on: input and commands to the loop's inbox, policy chunks to
  // the updater.
  LinkCallbacks LinkToLoop() {
    LinkCallbacks callbacks;
    callbacks.on_connected = [this](const drc::v1::HelloAck& ack) {
      inbox.PushCommand(LoopCommand{LoopCommand::Kind::kLinkUp, {}, {}, ack.parameters()});
    };
    callbacks.on_disconnected = [this](const std::string&) {
      inbox.PushCommand(LoopCommand{LoopCommand::Kind::kLinkDown, {}, {}, {}});
    };
    callbacks.on_input = [this](const drc::v1::OperatorInput& input) { inbox.PushInput(input); };
    callbacks.on_mode = [this](const drc::v1::ModeCommand& mode) {
      inbox.PushCommand(LoopCommand{LoopCommand::Kind::kMode, mode, {}, {}});
    };
    callbacks.on_episode = [this](const drc::v1::EpisodeCommand& episode) {
      inbox.PushCommand(LoopCommand{LoopCommand::Kind::kEpisode, {}, episode, {}});
    };
    callbacks.on_policy_chunk = [this](const drc::v1::PolicyChunk& chunk) {
      updater.OnChunk(chunk);
    };
    return callbacks;
  }

  // The time the controller's rules (the stale-input watchdog) read. Lockstep: the arm's clock,
  // so a step's answer is never stale. Wall: the steady clock, because staleness guards against
  // messages that stopped arriving in real time (a console sending at 50 Hz keeps a sim at
  // --time-scale 10 fed, as before).
  int64_t ControllerNowNs() const { return clock.lockstep() ? clock.NowNs() : clock.SteadyNs(); }

  // Hands one operator sample to the controller.
  void ApplyInput(const drc::v1::OperatorInput& input, int64_t now_ns) {
    if (input.arm_id() != config.arm_id) {
      ++counters.rejected_inputs;
      return;
    }
    const core::InputVerdict verdict =
        controller.OnOperatorSample(convert::FromProto(input), now_ns);
    if (core::IsRejected(verdict)) ++counters.rejected_inputs;
    if (verdict == core::InputVerdict::kClamped) ++counters.clamped_inputs;
  }

  void DrainMailboxes(int64_t now_ns) {
    // In lockstep the samples belong to the step they answer: AwaitAnswer takes them.
    while (!clock.lockstep()) {
      std::optional<drc::v1::OperatorInput> input = inbox.PopInput();
      if (!input) break;
      ApplyInput(*input, now_ns);
    }
    while (std::optional<LoopCommand> command = inbox.PopCommand()) {
      switch (command->kind) {
        case LoopCommand::Kind::kMode: {
          const std::optional<core::ModeEvent> event = ToModeEvent(command->mode.command());
          if (!event) break;
          if (absl::Status status = controller.ApplyModeEvent(*event); !status.ok()) {
            Log()->warn("mode command refused: {}", std::string(status.message()));
          }
          if (*event == core::ModeEvent::kHold || *event == core::ModeEvent::kEStop) {
            held_for_link = false;  // an operator's hold is not lifted by a reconnect
          }
          break;
        }
        case LoopCommand::Kind::kEpisode:
          if (episode_active) EndEpisode(0.0, "aborted");
          if (command->episode.command() == drc::v1::EpisodeCommand::COMMAND_START) {
            pending_start = command->episode;
          }
          break;
        case LoopCommand::Kind::kLinkUp:
          link_lost = false;
          ApplyParameters(command->parameters);
          if (held_for_link) {
            held_for_link = false;
            (void)controller.ApplyModeEvent(core::ModeEvent::kResume);
            Log()->info("link back: resuming");
          }
          break;
        case LoopCommand::Kind::kLinkDown:
          if (!link_lost) Log()->warn("link down: pedal released");
          link_lost = true;
          controller.ReleasePedal();
          break;
        case LoopCommand::Kind::kParameters:
          ApplyParameters(command->parameters);
          break;
      }
    }
  }

  void ApplyParameters(const drc::v1::ArmParameters& parameters) {
    const std::optional<core::CorrectionMethod> method = convert::FromProto(parameters.method());
    if (!method) return;
    core::CorrectionParams params = controller.params();
    params.method = *method;
    if (parameters.decay_rate() > 0.0) params.decay_rate = parameters.decay_rate();
    if (parameters.motion_scale() > 0.0) params.motion_scale = parameters.motion_scale();
    if (absl::StatusOr<bool> set = controller.SetParams(params); !set.ok()) {
      Log()->warn("parameters refused: {}", std::string(set.status().message()));
    }
  }

  void StartEpisode(const drc::v1::EpisodeCommand& command) {
    EpisodeSetup setup;
    setup.object = command.object().empty() ? config.object : command.object();
    setup.seed = command.seed();
    setup.time_limit_s =
        command.time_limit_s() > 0.0 ? command.time_limit_s() : config.time_limit_s;
    if (absl::Status status = backend->StartEpisode(setup); !status.ok()) {
      Log()->error("cannot start an episode: {}", status.ToString());
      return;
    }
    core::CorrectionParams params = controller.params();
    if (std::optional<core::CorrectionMethod> method = convert::FromProto(command.method())) {
      params.method = *method;
    }
    if (command.decay_rate() > 0.0) params.decay_rate = command.decay_rate();
    controller.ReleasePedal();
    if (!ReadObservation()) return;
    core::GripperAction start;
    start.pose = state.measured_pose;
    start.gripper_opening = state.gripper_opening;
    if (absl::Status status = controller.StartEpisode(start, ControllerNowNs()); !status.ok()) {
      Log()->error("cannot start an episode from the backend's measured pose: {}",
                   status.ToString());
      return;
    }
    applied_offset = core::Offset::Zero();
    last_step = core::ControlStep();
    // After the reset: a pedal still held at the end of the last episode would otherwise make
    // the controller keep the old method (parameters wait while the pedal is down).
    if (absl::StatusOr<bool> set = controller.SetParams(params); !set.ok() || !*set) {
      Log()->warn("episode parameters not applied");
    }
    time_limit_s = setup.time_limit_s;
    ++episode_serial;
    episode_seed = setup.seed;
    char id[96];
    std::snprintf(id, sizeof(id), "%s-%016llx-%d", config.arm_id.c_str(),
                  static_cast<unsigned long long>(boot_id), ++episode_counter);
    episode_id = id;
    episode_active = true;
    current_policy = nullptr;
    pending_chunk_policy = nullptr;
    LoopOutput output;
    output.kind = LoopOutput::Kind::kEpisodeStart;
    output.episode_serial = episode_serial;
    output.event.set_episode_id(episode_id);
    drc::v1::EpisodeStart* start_event = output.event.mutable_start();
    start_event->set_task(config.task);
    start_event->set_object(setup.object);
    const std::shared_ptr<const policy::Policy> newest = policies.Newest();
    start_event->set_policy_version(newest ? newest->version() : "");
    start_event->set_method(convert::ToProto(controller.params().method));
    start_event->set_decay_rate(controller.params().decay_rate);
    start_event->set_dataset_tag(command.dataset_tag());
    start_event->set_round(command.round());
    start_event->set_seed(setup.seed);
    start_event->set_start_ns(UnixTimeNs());
    start_event->set_label(command.label());
    Log()->info("episode {} started ({} {}, seed {})", episode_id, config.task, setup.object,
                setup.seed);
    recorder.Emit(std::move(output));
  }

  void EndEpisode(double score, const std::string& outcome, const std::string& failure = "") {
    LoopOutput output;
    output.kind = LoopOutput::Kind::kEpisodeEnd;
    output.episode_serial = episode_serial;
    output.event.set_episode_id(episode_id);
    drc::v1::EpisodeEnd* end = output.event.mutable_end();
    end->set_score(score);
    end->set_step_count(static_cast<uint32_t>(controller.interventions().steps()));
    end->set_intervention_steps(
        static_cast<uint32_t>(controller.interventions().intervention_steps()));
    end->set_end_ns(UnixTimeNs());
    end->set_outcome(outcome);
    end->set_failure(failure);
    counters.last_score = score;
    Log()->info("episode {} ended: {} (score {}, {} steps, intervention rate {:.3f})", episode_id,
                outcome, score, controller.interventions().steps(),
                controller.interventions().rate());
    recorder.Emit(std::move(output));
    episode_active = false;
    next_idle_telemetry_ns = 0;  // lockstep: say at once that the episode is over
    ++episodes_finished;
    (void)controller.ApplyModeEvent(core::ModeEvent::kHold);
  }

  // Reads the measured state and builds the observation for the next step.
  bool ReadObservation() {
    absl::StatusOr<BackendState> read = backend->Read();
    if (!read.ok()) {
      Log()->error("backend read failed: {}", read.status().ToString());
      return false;
    }
    state = *read;
    absl::StatusOr<CameraImages> captured = backend->Capture();
    if (!captured.ok()) {
      Log()->error("camera capture failed: {}", captured.status().ToString());
      return false;
    }
    images = std::move(*captured);
    absl::StatusOr<core::Observation> built = build_observation(images, state);
    if (!built.ok()) {
      Log()->error("observation failed: {}", built.status().ToString());
      return false;
    }
    observation = *built;
    observation.stamp_ns = state.stamp_ns;
    return true;
  }

  void RunStep() {
    core::ChunkExecutor& chunks = controller.chunks();
    // On link loss, finish the executing chunk and hold (unless told to continue).
    if (link_lost && config.hold_on_link_loss && !held_for_link &&
        core::ModeMachine::PolicyDrives(controller.mode()) &&
        (chunks.executed_in_chunk() >= chunks.config().action_horizon || !policies.has_policy())) {
      if (controller.ApplyModeEvent(core::ModeEvent::kHold).ok()) {
        held_for_link = true;
        Log()->warn("link down: chunk finished, holding");
      }
    }
    while (std::optional<InferenceResult> result = inference.PopResult()) {
      if (result->episode_serial != episode_serial) continue;
      if (result->ok && chunks.Offer(result->chunk).ok()) {
        pending_chunk_policy = std::move(result->policy);
      } else {
        chunks.CancelRequest();
      }
    }
    if (policies.has_policy() && core::ModeMachine::PolicyDrives(controller.mode()) &&
        chunks.WantsRequest()) {
      core::Observation seen = observation;
      if (config.policy_pose == PolicyPose::kUncorrected) {
        seen.gripper_pose = core::RemoveOffset(applied_offset, seen.gripper_pose);
      }
      InferenceRequest request{seen, controller.step_index(), episode_serial, episode_seed};
      if (clock.lockstep()) {
        // Synchronous, so a chunk's timing is the same in every run.
        chunks.MarkRequested();
        InferenceResult result = inference.RunHere(request);
        if (result.ok && chunks.Offer(result.chunk).ok()) {
          pending_chunk_policy = std::move(result.policy);
        } else {
          chunks.CancelRequest();
        }
      } else if (inference.Request(std::move(request))) {
        chunks.MarkRequested();
      }
    }
    if (clock.lockstep() && !AwaitAnswer()) return;

    LoopOutput output;
    output.kind = LoopOutput::Kind::kStep;
    output.step = controller.Step(ControllerNowNs());
    output.params = controller.params();
    output.episode_steps = controller.interventions().steps();
    output.episode_intervention_steps = controller.interventions().intervention_steps();
    clock.Advance();
    last_step = output.step;
    applied_offset = output.step.offset;
    if (output.step.chunk_boundary) current_policy = pending_chunk_policy;
    output.policy = current_policy;
    output.observation = observation;
    output.images = images;
    output.episode_serial = episode_serial;
    if (absl::Status status = backend->Write(output.step.executed, config.controller.period_s);
        !status.ok()) {
      Log()->error("backend write failed: {}", status.ToString());
    }
    const bool observed = ReadObservation();
    output.state = state;
    output.truth = backend->GroundTruth();
    output.task = backend->Task();
    ++steps_total;
    recorder.Emit(std::move(output));

    const double elapsed_s = controller.step_index() * config.controller.period_s;
    const std::optional<TaskStatus> task = backend->Task();
    if (task && task->done) {
      EndEpisode(task->score, task->outcome, task->failure);
    } else if (!task && elapsed_s >= time_limit_s) {
      EndEpisode(0.0, "timeout");
    } else if (!observed) {
      EndEpisode(0.0, "aborted");
    }
  }

  // Lockstep: what the loop knows now, as a telemetry snapshot: the measured state the next
  // step acts on and the last step's correction.
  LoopOutput Snapshot(LoopOutput::Kind kind) {
    LoopOutput snapshot;
    snapshot.kind = kind;
    snapshot.step = last_step;
    snapshot.step.step = controller.step_index();
    snapshot.step.mode = controller.mode();
    snapshot.step.method = controller.params().method;
    snapshot.params = controller.params();
    snapshot.state = state;
    snapshot.truth = backend->GroundTruth();
    snapshot.task = backend->Task();
    snapshot.policy = current_policy ? current_policy : policies.Active();
    return snapshot;
  }

  // Lockstep: tells the server which step waits and applies, in order, every sample that
  // arrives until the one answering it (older answers are duplicates and are skipped). False
  // when the agent is stopping.
  bool AwaitAnswer() {
    const uint64_t awaited = clock.next_step();
    const LoopOutput snapshot = Snapshot(LoopOutput::Kind::kStep);
    uint64_t seen = arrivals_seen;
    telemetry.Send(snapshot, false, episode_id, awaited, true);
    int64_t resend_ns = clock.SteadyNs() + kLockstepResendNs;
    while (!stop_requested) {
      while (std::optional<drc::v1::OperatorInput> input = inbox.PopInput()) {
        if (input->answers_step() != 0 && input->answers_step() < awaited) continue;
        ApplyInput(*input, ControllerNowNs());
        if (input->answers_step() == awaited) {
          arrivals_seen = seen;
          return true;
        }
      }
      const int64_t now = clock.SteadyNs();
      if (now >= resend_ns) {
        telemetry.Send(snapshot, false, episode_id, awaited, true);
        resend_ns = now + kLockstepResendNs;
      }
      inbox.WaitForArrival(&seen, resend_ns - now, stop_requested);
    }
    return false;
  }

  void EmitIdle() {
    LoopOutput output;
    output.kind = LoopOutput::Kind::kIdle;
    // Before its first episode a backend may have no scene to read (the sim refuses until
    // StartEpisode): the idle output then carries the controller's state alone, without an
    // error per period, so a fresh arm still reports telemetry. Between episodes nothing is
    // recorded, so the cameras are read only as often as telemetry carries frames.
    if (absl::StatusOr<BackendState> read = backend->Read(); read.ok()) {
      state = *read;
      output.state = state;
      const int64_t now_ns = clock.SteadyNs();
      if (config.telemetry_frames_hz > 0.0 && now_ns >= next_idle_capture_ns) {
        if (absl::StatusOr<CameraImages> captured = backend->Capture(); captured.ok()) {
          output.images = std::move(*captured);
        }
        next_idle_capture_ns = now_ns + static_cast<int64_t>(1e9 / config.telemetry_frames_hz);
      }
    }
    output.truth = backend->GroundTruth();
    output.step.mode = controller.mode();
    output.step.method = controller.params().method;
    output.params = controller.params();
    output.step.executed = controller.last_executed();
    output.policy = policies.Newest();
    // Lockstep: the loop is the only sender, so telemetry keeps the order of the steps.
    if (clock.lockstep() && clock.SteadyNs() >= next_idle_telemetry_ns) {
      telemetry.Send(output, false, "", clock.next_step(), false);
      next_idle_telemetry_ns = clock.SteadyNs() + static_cast<int64_t>(1e9 / config.telemetry_hz);
    }
    recorder.Emit(std::move(output));
  }

  absl::StatusOr<AgentSummary> Run() {
    if (absl::Status status = backend->Configure(); !status.ok()) return status;
    if (absl::Status status = backend->Activate(); !status.ok()) return status;
    recorder.CloseOrphanedEpisode();
    link->Start();
    inference.Start();
    recorder.Start();

    const int64_t wall_period_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(config.controller.period_s / config.time_scale))
            .count();
    int64_t next_ns = clock.SteadyNs();
    int episodes_started = 0;
    uint64_t idle_arrivals_seen = 0;
    while (!stop_requested) {
      const int64_t woke_ns = clock.SteadyNs();
      DrainMailboxes(ControllerNowNs());
      if (!episode_active) {
        if (!pending_start && config.episodes > 0 && episodes_started < config.episodes) {
          drc::v1::EpisodeCommand command;
          command.set_command(drc::v1::EpisodeCommand::COMMAND_START);
          command.set_seed(config.seed + episodes_started);
          command.set_dataset_tag(config.dataset_tag);
          command.set_round(config.round);
          command.set_label(config.label);
          pending_start = command;
        }
        if (pending_start) {
          StartEpisode(*pending_start);
          pending_start.reset();
          ++episodes_started;
        }
      }
      if (episode_active) {
        RunStep();
      } else {
        if (config.episodes > 0 && episodes_started >= config.episodes) break;
        EmitIdle();
      }
      if (clock.lockstep()) {
        // A step waited for its answer already; between episodes, wait for a command.
        if (config.on_loop_iteration) config.on_loop_iteration(woke_ns, clock.SteadyNs());
        if (!episode_active && !pending_start) {
          const int64_t until_telemetry = next_idle_telemetry_ns - clock.SteadyNs();
          inbox.WaitForArrival(&idle_arrivals_seen, std::max<int64_t>(until_telemetry, 1'000'000),
                               stop_requested);
        }
        continue;
      }
      next_ns += wall_period_ns;
      const int64_t now_ns = clock.SteadyNs();
      if (now_ns > next_ns + wall_period_ns) {
        ++loop_overruns;
        next_ns = now_ns;  // fell behind by more than a period: do not try to catch up in a burst
      }
      if (config.on_loop_iteration) config.on_loop_iteration(woke_ns, clock.SteadyNs());
      SleepUntil(next_ns);
    }
    if (episode_active) EndEpisode(0.0, "aborted");

    recorder.Finish();
    AgentSummary summary;
    summary.episodes_finished = episodes_finished;
    summary.steps = steps_total;
    if (config.episodes > 0 && !stop_requested) summary.drained = link->WaitUntilDrained(10.0);
    inference.Stop();
    link->Stop();
    updater.Join();
    (void)backend->Deactivate();
    (void)backend->Shutdown();
    if (recorder.overruns() > 0 || loop_overruns > 0) {
      Log()->warn("control loop fell behind {} times; recorder made it wait {} times",
                  loop_overruns, recorder.overruns());
    }
    return summary;
  }

  // Wall mode: sleeps until the steady clock reads `deadline_ns`, as std::this_thread::sleep_until
  // does for a steady clock (one sleep for the difference), so an injected clock paces the loop.
  void SleepUntil(int64_t deadline_ns) const {
    const int64_t now_ns = clock.SteadyNs();
    if (now_ns < deadline_ns)
      std::this_thread::sleep_for(std::chrono::nanoseconds(deadline_ns - now_ns));
  }

  // Set at construction.
  AgentConfig config;
  std::unique_ptr<ArmBackend> backend;
  ObservationBuilder build_observation;
  std::unique_ptr<Spool> spool;
  // Every spool access holds it: the recorder appends, the link uploads and acknowledges.
  absl::Mutex spool_mutex;
  std::unique_ptr<EpisodeVideoSink> video;
  core::ArmController controller;
  ArmClock clock;
  uint64_t boot_id = 0;

  // The threads' parts and what they share, declared so that each is destroyed before what it
  // borrows (Run() has stopped every thread by then).
  PolicyHandover policies;
  LoopInbox inbox;
  TelemetryCounters counters;
  std::unique_ptr<ServerLink> link;
  TelemetrySender telemetry;
  InferenceWorker inference;
  Recorder recorder;
  PolicyUpdater updater;

  // RequestStop() sets it, from any thread.
  std::atomic<bool> stop_requested{false};

  // Control-loop state.
  BackendState state;
  CameraImages images;
  core::Observation observation;
  // The correction offset in the last executed target (what moved the arm to `observation`).
  core::Offset applied_offset;
  bool episode_active = false;
  std::optional<drc::v1::EpisodeCommand> pending_start;
  std::string episode_id;
  uint64_t episode_serial = 0;
  uint64_t episode_seed = 0;
  int episode_counter = 0;
  double time_limit_s = 60.0;
  int64_t next_idle_capture_ns = 0;
  int64_t next_idle_telemetry_ns = 0;
  // Lockstep: the inbox's arrival count a step's wait starts from.
  uint64_t arrivals_seen = 0;
  // The last executed step (lockstep telemetry reports its correction).
  core::ControlStep last_step;
  // The policy whose chunk is executing, and the one whose chunk is offered to take over next.
  std::shared_ptr<const policy::Policy> current_policy;
  std::shared_ptr<const policy::Policy> pending_chunk_policy;
  bool link_lost = true;
  bool held_for_link = false;
  int episodes_finished = 0;
  int64_t steps_total = 0;
  int64_t loop_overruns = 0;
};

ArmAgent::ArmAgent(AgentConfig config, std::unique_ptr<ArmBackend> backend,
                   ObservationBuilder build_observation,
                   std::shared_ptr<const policy::Policy> initial_policy, PolicyLoader load_policy,
                   std::unique_ptr<Spool> spool, LinkConfig link,
                   std::unique_ptr<EpisodeVideoSink> video)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(backend),
                                   std::move(build_observation), std::move(initial_policy),
                                   std::move(load_policy), std::move(spool), std::move(link),
                                   std::move(video))) {}

ArmAgent::~ArmAgent() = default;

absl::StatusOr<AgentSummary> ArmAgent::Run() { return impl_->Run(); }

void ArmAgent::RequestStop() { impl_->stop_requested = true; }

}  // namespace drc::arm
