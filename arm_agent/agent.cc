#include "arm_agent/agent.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include "arm_agent/policy_assembler.h"
#include "arm_agent/spsc_ring.h"
#include "common/log.h"
#include "proto/convert.h"

namespace drc::arm {
namespace {

using Clock = std::chrono::steady_clock;

// Lockstep: an unanswered Telemetry is sent again this often (a lost message or a reconnect
// then only pauses the simulation).
constexpr int64_t kLockstepResendNs = 500'000'000;

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("arm"); }

// What the link's reader thread hands the control loop besides operator input.
struct Command {
  enum class Kind { kMode, kEpisode, kLinkUp, kLinkDown, kParameters };
  Kind kind = Kind::kMode;
  drc::v1::ModeCommand mode;
  drc::v1::EpisodeCommand episode;
  drc::v1::ArmParameters parameters;
};

struct InferenceRequest {
  core::Observation observation;
  int64_t step = 0;
  uint64_t episode_serial = 0;
  uint64_t episode_seed = 0;
};

struct InferenceResult {
  core::ActionChunk chunk;
  uint64_t episode_serial = 0;
  std::shared_ptr<const policy::Policy> policy;
  bool ok = false;
};

// Runs the policy on one request, keeping the policy's per-episode state between requests of
// the same episode. Used by exactly one thread: the inference thread (wall clock) or the
// control loop (lockstep).
class InferenceRunner {
 public:
  InferenceResult Run(const InferenceRequest& request, std::shared_ptr<const policy::Policy> now) {
    if (now != policy_) {
      policy_ = std::move(now);
      state_.reset();
    }
    InferenceResult result;
    result.episode_serial = request.episode_serial;
    result.policy = policy_;
    if (!policy_) return result;
    if (!state_ || state_serial_ != request.episode_serial) {
      state_ = policy_->NewEpisode(request.episode_seed);
      state_serial_ = request.episode_serial;
    }
    absl::StatusOr<core::ActionChunk> chunk = policy_->Infer(request.observation, *state_);
    if (chunk.ok()) {
      result.chunk = *chunk;
      result.chunk.first_step = request.step;
      result.ok = true;
    } else {
      Log()->warn("inference failed: {}", chunk.status().ToString());
    }
    return result;
  }

 private:
  std::shared_ptr<const policy::Policy> policy_;
  std::unique_ptr<policy::PolicyEpisodeState> state_;
  uint64_t state_serial_ = 0;
};

// One loop output for the recorder: a step, an episode boundary, or (between episodes) the
// idle state for telemetry.
struct LoopOutput {
  enum class Kind { kStep, kEpisodeStart, kEpisodeEnd, kIdle };
  Kind kind = Kind::kIdle;
  core::ControlStep step;
  // The observation the step acted on and the frames it was built from.
  core::Observation observation;
  CameraImages images;
  BackendState state;
  std::shared_ptr<const policy::Policy> policy;
  std::optional<SimGroundTruth> truth;
  std::optional<TaskStatus> task;
  uint64_t episode_serial = 0;
  drc::v1::EpisodeEvent event;
};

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

void AppendJpeg(const cv::Mat& image, const char* camera,
                google::protobuf::RepeatedPtrField<drc::v1::CameraFrame>* frames) {
  if (image.empty()) return;
  std::vector<uchar> jpeg;
  if (!cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80})) return;
  drc::v1::CameraFrame* frame = frames->Add();
  frame->set_camera(camera);
  frame->set_width_px(image.cols);
  frame->set_height_px(image.rows);
  frame->set_jpeg(jpeg.data(), jpeg.size());
}

}  // namespace

struct ArmAgent::Impl {
  Impl(AgentConfig config_in, std::unique_ptr<ArmBackend> backend_in, ObservationBuilder build,
       std::shared_ptr<const policy::Policy> initial, PolicyLoader loader,
       std::unique_ptr<Spool> spool_in, LinkConfig link_config,
       std::unique_ptr<EpisodeVideoSink> video_in)
      : config(std::move(config_in)),
        backend(std::move(backend_in)),
        build_observation(std::move(build)),
        load_policy(std::move(loader)),
        spool(std::move(spool_in)),
        video(std::move(video_in)),
        controller(config.controller),
        clock(config.clock, config.controller.period_s, config.time_scale, config.steady_ns),
        active_policy(std::move(initial)) {
    std::random_device device;
    boot_id = (static_cast<uint64_t>(device()) << 32) ^ device();
    has_policy = active_policy != nullptr;
    drc::v1::ArmHello hello;
    hello.set_arm_id(config.arm_id);
    hello.set_backend(backend->name());
    hello.set_task(config.task);
    hello.set_object(config.object);
    for (const std::string& capability : backend->capabilities())
      hello.add_capabilities(capability);
    hello.set_policy_version(active_policy ? active_policy->version() : "");
    hello.set_control_period_s(config.controller.period_s);
    hello.set_protocol_revision(1);
    hello.set_clock(clock.lockstep() ? drc::v1::CLOCK_MODE_LOCKSTEP : drc::v1::CLOCK_MODE_WALL);
    hello.set_boot_id(boot_id);
    LinkCallbacks callbacks;
    callbacks.on_connected = [this](const drc::v1::HelloAck& ack) {
      PushCommand(Command{Command::Kind::kLinkUp, {}, {}, ack.parameters()});
    };
    callbacks.on_disconnected = [this](const std::string&) {
      PushCommand(Command{Command::Kind::kLinkDown, {}, {}, {}});
    };
    callbacks.on_input = [this](const drc::v1::OperatorInput& input) {
      {
        std::lock_guard<std::mutex> lock(input_push_mutex);
        if (!inputs.Push(input)) ++dropped_inputs;
      }
      WakeLoop();
    };
    callbacks.on_mode = [this](const drc::v1::ModeCommand& mode) {
      PushCommand(Command{Command::Kind::kMode, mode, {}, {}});
    };
    callbacks.on_episode = [this](const drc::v1::EpisodeCommand& episode) {
      PushCommand(Command{Command::Kind::kEpisode, {}, episode, {}});
    };
    callbacks.on_policy_chunk = [this](const drc::v1::PolicyChunk& chunk) { OnPolicyChunk(chunk); };
    link = std::make_unique<ServerLink>(std::move(link_config), hello, spool.get(), &spool_mutex,
                                        std::move(callbacks));
  }

  // Several link threads may call the callbacks (one reader per connection, plus the run thread
  // for disconnects); the rings have one producer, so pushes are serialised here. The control
  // loop, the only consumer, never takes these locks.
  void PushCommand(Command command) {
    {
      std::lock_guard<std::mutex> lock(command_push_mutex);
      if (!commands.Push(std::move(command))) Log()->error("command mailbox full; command dropped");
    }
    WakeLoop();
  }

  // Lockstep: the loop waits for input or a command instead of sleeping a period.
  void WakeLoop() {
    if (!clock.lockstep()) return;
    {
      std::lock_guard<std::mutex> lock(loop_wait_mutex);
      ++loop_signals;
    }
    loop_wake.notify_one();
  }

  // Lockstep: waits until WakeLoop() was called since `*seen` (or `timeout_ns` passed).
  void WaitForLoopSignal(uint64_t* seen, int64_t timeout_ns) {
    std::unique_lock<std::mutex> lock(loop_wait_mutex);
    loop_wake.wait_for(lock, std::chrono::nanoseconds(timeout_ns),
                       [&] { return loop_signals != *seen || stop_requested; });
    *seen = loop_signals;
  }

  // On the link's reader thread: reassembles and checks the checksum (cheap), then hands the
  // load (deserialising a model can take seconds on a small board) to a loader thread, so the
  // reader keeps answering pings and the link is not cut.
  void OnPolicyChunk(const drc::v1::PolicyChunk& chunk) {
    absl::StatusOr<std::optional<AssembledPolicy>> assembled = assembler.Add(chunk);
    if (assembled.ok() && !assembled->has_value()) return;  // more chunks to come
    if (!assembled.ok()) {
      FinishPolicyUpdate(chunk.version(), assembled.status());
      return;
    }
    if (policy_loader.joinable()) policy_loader.join();  // one load at a time, in push order
    policy_loader = std::thread([this, artifact = std::move(**assembled)]() mutable {
      absl::StatusOr<std::unique_ptr<policy::Policy>> loaded =
          load_policy ? load_policy(artifact.bytes)
                      : absl::StatusOr<std::unique_ptr<policy::Policy>>(
                            absl::UnimplementedError("this arm cannot load learned policies"));
      if (loaded.ok() && (*loaded)->version() != artifact.version) {
        loaded = absl::InvalidArgumentError("artifact carries version '" + (*loaded)->version() +
                                            "', pushed as '" + artifact.version + "'");
      }
      if (loaded.ok()) {
        {
          std::lock_guard<std::mutex> lock(policy_mutex);
          incoming_policy = std::shared_ptr<const policy::Policy>(std::move(*loaded));
        }
        has_policy = true;
        link->SetPolicyVersion(artifact.version);
      }
      FinishPolicyUpdate(artifact.version, loaded.status());
    });
  }

  void FinishPolicyUpdate(const std::string& version, const absl::Status& status) {
    drc::v1::PolicyAck ack;
    ack.set_version(version);
    ack.set_accepted(status.ok());
    if (status.ok()) {
      Log()->info("policy {} verified; it takes over at the next chunk boundary", version);
    } else {
      ack.set_error(std::string(status.message()));
      Log()->warn("policy {} refused, keeping the current one: {}", version, ack.error());
    }
    link->SendPolicyAck(ack);
  }

  // ---- inference thread ----
  // The policy the next inference uses: a newly verified one takes over here, so its first
  // chunk starts at a chunk boundary.
  std::shared_ptr<const policy::Policy> PolicyForInference() {
    std::lock_guard<std::mutex> lock(policy_mutex);
    if (incoming_policy) {
      active_policy = std::move(incoming_policy);
      incoming_policy = nullptr;
    }
    return active_policy;
  }

  void InferenceLoop() {
    while (!stopping) {
      std::optional<InferenceRequest> request = requests.Pop();
      if (!request) {
        std::unique_lock<std::mutex> lock(infer_wait_mutex);
        infer_wake.wait_for(lock, std::chrono::milliseconds(2));
        continue;
      }
      InferenceResult result = inference.Run(*request, PolicyForInference());
      if (!results.Push(std::move(result))) Log()->error("inference results mailbox full");
    }
  }

  // ---- control loop ----
  void Emit(LoopOutput&& output) {
    // The recorder drains far faster than the loop fills; should it ever fall behind, the loop
    // waits rather than lose a step.
    while (!outputs.Push(std::move(output))) {
      ++output_overruns;
      std::this_thread::yield();
    }
  }

  // The time the controller's rules (the stale-input watchdog) read. Lockstep: the arm's clock,
  // so a step's answer is never stale. Wall: the steady clock, because staleness guards against
  // messages that stopped arriving in real time (a console sending at 50 Hz keeps a sim at
  // --time-scale 10 fed, as before).
  int64_t ControllerNowNs() const { return clock.lockstep() ? clock.NowNs() : clock.SteadyNs(); }

  // Hands one operator sample to the controller.
  void ApplyInput(const drc::v1::OperatorInput& input, int64_t now_ns) {
    if (input.arm_id() != config.arm_id) {
      ++rejected_inputs;
      return;
    }
    const core::InputVerdict verdict =
        controller.OnOperatorSample(convert::FromProto(input), now_ns);
    if (core::IsRejected(verdict)) ++rejected_inputs;
    if (verdict == core::InputVerdict::kClamped) ++clamped_inputs;
  }

  void DrainMailboxes(int64_t now_ns) {
    // In lockstep the samples belong to the step they answer: AwaitAnswer takes them.
    while (!clock.lockstep()) {
      std::optional<drc::v1::OperatorInput> input = inputs.Pop();
      if (!input) break;
      ApplyInput(*input, now_ns);
    }
    while (std::optional<Command> command = commands.Pop()) {
      switch (command->kind) {
        case Command::Kind::kMode: {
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
        case Command::Kind::kEpisode:
          if (episode_active) EndEpisode(0.0, "aborted");
          if (command->episode.command() == drc::v1::EpisodeCommand::COMMAND_START) {
            pending_start = command->episode;
          }
          break;
        case Command::Kind::kLinkUp:
          link_lost = false;
          ApplyParameters(command->parameters);
          if (held_for_link) {
            held_for_link = false;
            (void)controller.ApplyModeEvent(core::ModeEvent::kResume);
            Log()->info("link back: resuming");
          }
          break;
        case Command::Kind::kLinkDown:
          if (!link_lost) Log()->warn("link down: pedal released");
          link_lost = true;
          controller.ReleasePedal();
          break;
        case Command::Kind::kParameters:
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
    controller.StartEpisode(start, ControllerNowNs());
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
    {
      std::lock_guard<std::mutex> lock(policy_mutex);
      const auto& policy = incoming_policy ? incoming_policy : active_policy;
      start_event->set_policy_version(policy ? policy->version() : "");
    }
    start_event->set_method(convert::ToProto(controller.params().method));
    start_event->set_decay_rate(controller.params().decay_rate);
    start_event->set_dataset_tag(command.dataset_tag());
    start_event->set_round(command.round());
    start_event->set_seed(setup.seed);
    start_event->set_start_ns(WallNs());
    start_event->set_label(command.label());
    Log()->info("episode {} started ({} {}, seed {})", episode_id, config.task, setup.object,
                setup.seed);
    Emit(std::move(output));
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
    end->set_end_ns(WallNs());
    end->set_outcome(outcome);
    end->set_failure(failure);
    last_score = score;
    Log()->info("episode {} ended: {} (score {}, {} steps, intervention rate {:.3f})", episode_id,
                outcome, score, controller.interventions().steps(),
                controller.interventions().rate());
    Emit(std::move(output));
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
        (chunks.executed_in_chunk() >= chunks.config().action_horizon || !has_policy)) {
      if (controller.ApplyModeEvent(core::ModeEvent::kHold).ok()) {
        held_for_link = true;
        Log()->warn("link down: chunk finished, holding");
      }
    }
    while (std::optional<InferenceResult> result = results.Pop()) {
      if (result->episode_serial != episode_serial) continue;
      if (result->ok && chunks.Offer(result->chunk).ok()) {
        pending_chunk_policy = std::move(result->policy);
      } else {
        chunks.CancelRequest();
      }
    }
    if (has_policy && core::ModeMachine::PolicyDrives(controller.mode()) && chunks.WantsRequest()) {
      core::Observation seen = observation;
      if (config.policy_pose == PolicyPose::kUncorrected) {
        seen.gripper_pose = core::RemoveOffset(applied_offset, seen.gripper_pose);
      }
      InferenceRequest request{seen, controller.step_index(), episode_serial, episode_seed};
      if (clock.lockstep()) {
        // Synchronous, so a chunk's timing is the same in every run.
        chunks.MarkRequested();
        InferenceResult result = inference.Run(request, PolicyForInference());
        if (result.ok && chunks.Offer(result.chunk).ok()) {
          pending_chunk_policy = std::move(result.policy);
        } else {
          chunks.CancelRequest();
        }
      } else if (requests.Push(std::move(request))) {
        chunks.MarkRequested();
        infer_wake.notify_one();
      }
    }
    if (clock.lockstep() && !AwaitAnswer()) return;

    LoopOutput output;
    output.kind = LoopOutput::Kind::kStep;
    output.step = controller.Step(ControllerNowNs());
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
    Emit(std::move(output));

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
    snapshot.state = state;
    snapshot.truth = backend->GroundTruth();
    snapshot.task = backend->Task();
    {
      std::lock_guard<std::mutex> lock(policy_mutex);
      snapshot.policy = current_policy ? current_policy : active_policy;
    }
    return snapshot;
  }

  // Lockstep: tells the server which step waits and applies, in order, every sample that
  // arrives until the one answering it (older answers are duplicates and are skipped). False
  // when the agent is stopping.
  bool AwaitAnswer() {
    const uint64_t awaited = clock.next_step();
    const LoopOutput snapshot = Snapshot(LoopOutput::Kind::kStep);
    uint64_t seen = loop_signals_seen;
    SendTelemetry(snapshot, false, episode_id, awaited, true);
    int64_t resend_ns = clock.SteadyNs() + kLockstepResendNs;
    while (!stop_requested) {
      while (std::optional<drc::v1::OperatorInput> input = inputs.Pop()) {
        if (input->answers_step() != 0 && input->answers_step() < awaited) continue;
        ApplyInput(*input, ControllerNowNs());
        if (input->answers_step() == awaited) {
          loop_signals_seen = seen;
          return true;
        }
      }
      const int64_t now = clock.SteadyNs();
      if (now >= resend_ns) {
        SendTelemetry(snapshot, false, episode_id, awaited, true);
        resend_ns = now + kLockstepResendNs;
      }
      WaitForLoopSignal(&seen, resend_ns - now);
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
    output.step.executed = controller.last_executed();
    {
      std::lock_guard<std::mutex> lock(policy_mutex);
      output.policy = incoming_policy ? incoming_policy : active_policy;
    }
    // Lockstep: the loop is the only sender, so telemetry keeps the order of the steps.
    if (clock.lockstep() && clock.SteadyNs() >= next_idle_telemetry_ns) {
      SendTelemetry(output, false, "", clock.next_step(), false);
      next_idle_telemetry_ns = clock.SteadyNs() + static_cast<int64_t>(1e9 / config.telemetry_hz);
    }
    Emit(std::move(output));
  }

  // ---- recorder thread ----
  void FillStepRecord(const LoopOutput& output, drc::v1::StepRecord* record) {
    const core::ControlStep& step = output.step;
    record->set_episode_id(episode_id_recorded);
    record->set_step_index(static_cast<uint32_t>(step.step));
    record->set_stamp_ns(WallNs());
    drc::v1::Observation* observation = record->mutable_observation();
    for (int i = 0; i < output.observation.feature_count; ++i) {
      observation->add_image_features(output.observation.image_features[i]);
    }
    convert::ToProto(output.observation.gripper_pose, observation->mutable_gripper_pose());
    observation->set_gripper_opening(output.observation.gripper_opening);
    if (config.record_images) {
      AppendJpeg(output.images.top, "top", observation->mutable_frames());
      AppendJpeg(output.images.wrist, "wrist", observation->mutable_frames());
    }
    convert::ToProto(step.policy_action_valid ? step.policy_action : step.executed,
                     record->mutable_policy_action());
    convert::ToProto(step.offset, record->mutable_offset());
    record->set_decay_factor(step.decay_factor);
    convert::ToProto(step.executed, record->mutable_executed_action());
    record->set_pedal_held(step.pedal_held);
    record->set_mode(convert::ToProto(step.mode));
    record->set_method(convert::ToProto(step.method));
    record->set_policy_version(output.policy ? output.policy->version() : "");
    convert::ToProto(step.safety, record->mutable_safety());
  }

  // `episode`: the id of the running episode (telemetry of a step carries it). `clock_step` and
  // `awaiting`: Telemetry.clock_step and awaiting_input (lockstep; 0 and false otherwise).
  void SendTelemetry(const LoopOutput& latest, bool with_frames, const std::string& episode,
                     uint64_t clock_step, bool awaiting) {
    drc::v1::Telemetry telemetry;
    telemetry.set_stamp_ns(WallNs());
    telemetry.set_arm_time_s(static_cast<double>(clock.NowNs()) * 1e-9);
    telemetry.set_clock_step(clock_step);
    telemetry.set_awaiting_input(awaiting);
    telemetry.set_mode(convert::ToProto(latest.step.mode));
    telemetry.set_method(convert::ToProto(latest.step.method));
    convert::ToProto(latest.state.measured_pose, telemetry.mutable_pose());
    telemetry.set_gripper_opening(latest.state.gripper_opening);
    convert::ToProto(latest.step.offset, telemetry.mutable_offset());
    telemetry.set_offset_limit_m(config.controller.limits.max_offset_translation_m);
    telemetry.set_decay_factor(latest.step.decay_factor);
    if (latest.step.policy_action_valid) {
      convert::ToProto(latest.step.policy_action, telemetry.mutable_policy_action());
    }
    convert::ToProto(latest.step.executed, telemetry.mutable_executed_action());
    if (latest.kind == LoopOutput::Kind::kStep) {
      telemetry.set_episode_id(episode);
      telemetry.set_episode_step(static_cast<uint32_t>(latest.step.step));
    }
    telemetry.set_pedal_held(latest.step.pedal_held);
    telemetry.set_policy_version(latest.policy ? latest.policy->version() : "");
    drc::v1::LinkHealth* health = telemetry.mutable_link();
    health->set_round_trip_s(link->round_trip_s());
    health->set_reconnects(link->reconnects());
    health->set_unacked_steps(unacked_steps.load());
    health->set_rejected_inputs(rejected_inputs.load());
    health->set_clamped_inputs(clamped_inputs.load());
    convert::ToProto(latest.step.safety, telemetry.mutable_last_safety());
    if (latest.truth) {
      drc::v1::SimGroundTruth* truth = telemetry.mutable_ground_truth();
      convert::ToProto(latest.truth->object_pose, truth->mutable_object_pose());
      truth->set_task_error_m(latest.truth->task_error_m);
      truth->set_failing(latest.truth->failing);
      convert::ToProto(latest.truth->desired_pose, truth->mutable_desired_pose());
      convert::ToProto(latest.truth->pose_error, truth->mutable_pose_error());
      if (latest.task) {
        truth->set_phase(latest.task->phase);
        truth->set_progress(latest.task->progress);
      }
    }
    if (with_frames) {
      AppendJpeg(latest.images.top, "top", telemetry.mutable_frames());
      AppendJpeg(latest.images.wrist, "wrist", telemetry.mutable_frames());
    }
    telemetry.set_last_score(last_score.load());
    link->SendTelemetry(std::move(telemetry));
  }

  // Telemetry reports the spool's backlog from this count, so that no telemetry (some is sent
  // by the control loop in lockstep) waits on the spool's lock.
  void RefreshUnackedSteps() {
    std::lock_guard<std::mutex> lock(spool_mutex);
    absl::StatusOr<int64_t> pending = spool->PendingSteps();
    if (pending.ok()) unacked_steps = static_cast<uint64_t>(*pending);
  }

  // Appends until it succeeds: a step that reached the recorder is never dropped. Steps go
  // before the events queued after them, so the spool keeps the loop's order.
  void Persist(std::vector<drc::v1::StepRecord>& batch,
               std::vector<drc::v1::EpisodeEvent>& events) {
    while (!batch.empty() || !events.empty()) {
      absl::Status status;
      {
        std::lock_guard<std::mutex> lock(spool_mutex);
        status = spool->AppendSteps(batch);
        if (status.ok()) batch.clear();
        while (status.ok() && !events.empty()) {
          const drc::v1::EpisodeEvent& event = events.front();
          status = spool->AppendEpisodeEvent(event);
          if (status.ok())
            status = spool->SetOpenEpisode(event.has_start() ? event.episode_id() : "");
          if (status.ok()) events.erase(events.begin());
        }
      }
      if (status.ok()) break;
      Log()->error("spool write failed, retrying: {}", status.ToString());
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    link->NotifySpoolChanged();
  }

  void RecorderLoop() {
    const auto telemetry_period = std::chrono::duration<double>(1.0 / config.telemetry_hz);
    const auto frames_period = std::chrono::duration<double>(
        config.telemetry_frames_hz > 0 ? 1.0 / config.telemetry_frames_hz : 1e9);
    auto next_telemetry = Clock::now();
    auto next_frames = Clock::now();
    auto next_pending_count = Clock::now();
    std::optional<LoopOutput> latest;
    std::vector<drc::v1::StepRecord> batch;
    std::vector<drc::v1::EpisodeEvent> events;
    while (true) {
      bool any = false;
      while (std::optional<LoopOutput> output = outputs.Pop()) {
        any = true;
        switch (output->kind) {
          case LoopOutput::Kind::kStep:
            FillStepRecord(*output, &batch.emplace_back());
            if (video) video->Frame(output->images, output->step, output->state, output->task);
            latest = std::move(output);
            break;
          case LoopOutput::Kind::kEpisodeStart:
            // Events keep their place in the order: the steps before go first.
            Persist(batch, events);
            episode_id_recorded = output->event.episode_id();
            events.push_back(output->event);
            Persist(batch, events);
            if (video) video->Begin(episode_id_recorded);
            break;
          case LoopOutput::Kind::kEpisodeEnd:
            Persist(batch, events);
            events.push_back(output->event);
            Persist(batch, events);
            if (video) video->End();
            break;
          case LoopOutput::Kind::kIdle:
            latest = std::move(output);
            break;
        }
        if (batch.size() >= 256) Persist(batch, events);
      }
      Persist(batch, events);
      const auto now = Clock::now();
      if (now >= next_pending_count) {
        RefreshUnackedSteps();
        next_pending_count = now + std::chrono::milliseconds(20);
      }
      if (latest && now >= next_telemetry && !clock.lockstep()) {
        const bool frames = now >= next_frames;
        SendTelemetry(*latest, frames, episode_id_recorded, 0, false);
        next_telemetry = now + std::chrono::duration_cast<Clock::duration>(telemetry_period);
        if (frames) next_frames = now + std::chrono::duration_cast<Clock::duration>(frames_period);
      }
      if (!any) {
        if (recorder_stopping) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  }

  // Closes an episode a crashed agent left open, so the server sees how it ended.
  void CloseOrphanedEpisode() {
    std::lock_guard<std::mutex> lock(spool_mutex);
    absl::StatusOr<std::string> open = spool->OpenEpisode();
    if (!open.ok() || open->empty()) return;
    drc::v1::EpisodeEvent event;
    event.set_episode_id(*open);
    event.mutable_end()->set_outcome("aborted");
    event.mutable_end()->set_end_ns(WallNs());
    if (spool->AppendEpisodeEvent(event).ok()) (void)spool->SetOpenEpisode("");
    Log()->warn("episode {} was left open by an earlier run; closed as aborted", *open);
  }

  absl::StatusOr<AgentSummary> Run() {
    if (absl::Status status = backend->Configure(); !status.ok()) return status;
    if (absl::Status status = backend->Activate(); !status.ok()) return status;
    CloseOrphanedEpisode();
    link->Start();
    std::thread inference([this] { InferenceLoop(); });
    std::thread recorder([this] { RecorderLoop(); });

    const auto wall_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config.controller.period_s / config.time_scale));
    auto next = Clock::now();
    int episodes_started = 0;
    uint64_t idle_signals_seen = 0;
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
          WaitForLoopSignal(&idle_signals_seen, std::max<int64_t>(until_telemetry, 1'000'000));
        }
        continue;
      }
      next += wall_period;
      const auto now = Clock::now();
      if (now > next + wall_period) {
        ++loop_overruns;
        next = now;  // fell behind by more than a period: do not try to catch up in a burst
      }
      if (config.on_loop_iteration) config.on_loop_iteration(woke_ns, clock.SteadyNs());
      std::this_thread::sleep_until(next);
    }
    if (episode_active) EndEpisode(0.0, "aborted");

    recorder_stopping = true;
    recorder.join();
    AgentSummary summary;
    summary.episodes_finished = episodes_finished;
    summary.steps = steps_total;
    if (config.episodes > 0 && !stop_requested) summary.drained = link->WaitUntilDrained(10.0);
    stopping = true;
    infer_wake.notify_all();
    inference.join();
    link->Stop();
    if (policy_loader.joinable()) policy_loader.join();
    (void)backend->Deactivate();
    (void)backend->Shutdown();
    if (output_overruns > 0 || loop_overruns > 0) {
      Log()->warn("control loop fell behind {} times; recorder made it wait {} times",
                  loop_overruns, output_overruns.load());
    }
    return summary;
  }

  AgentConfig config;
  std::unique_ptr<ArmBackend> backend;
  ObservationBuilder build_observation;
  PolicyLoader load_policy;
  std::unique_ptr<Spool> spool;
  std::mutex spool_mutex;
  std::unique_ptr<EpisodeVideoSink> video;
  std::unique_ptr<ServerLink> link;
  core::ArmController controller;
  ArmClock clock;
  uint64_t boot_id = 0;

  // Mailboxes (each with one producer and one consumer).
  SpscRing<drc::v1::OperatorInput, 256> inputs;
  SpscRing<Command, 64> commands;
  SpscRing<InferenceRequest, 4> requests;
  SpscRing<InferenceResult, 4> results;
  SpscRing<LoopOutput, 1024> outputs;
  std::mutex input_push_mutex;
  std::mutex command_push_mutex;
  std::mutex infer_wait_mutex;
  std::condition_variable infer_wake;
  // Lockstep: counts input and command arrivals, so the loop can wait for either.
  std::mutex loop_wait_mutex;
  std::condition_variable loop_wake;
  uint64_t loop_signals = 0;
  uint64_t loop_signals_seen = 0;
  InferenceRunner inference;

  // Policies: set by the link (verified), taken by the inference thread.
  std::mutex policy_mutex;
  std::shared_ptr<const policy::Policy> active_policy;
  std::shared_ptr<const policy::Policy> incoming_policy;
  std::atomic<bool> has_policy{false};
  PolicyAssembler assembler;
  std::thread policy_loader;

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
  // The last executed step (lockstep telemetry reports its correction).
  core::ControlStep last_step;
  std::shared_ptr<const policy::Policy> current_policy;
  std::shared_ptr<const policy::Policy> pending_chunk_policy;
  bool link_lost = true;
  bool held_for_link = false;
  int episodes_finished = 0;
  int64_t steps_total = 0;
  int64_t loop_overruns = 0;

  // Recorder state.
  std::string episode_id_recorded;

  std::atomic<bool> stop_requested{false};
  std::atomic<bool> recorder_stopping{false};
  std::atomic<bool> stopping{false};
  std::atomic<uint64_t> rejected_inputs{0};
  std::atomic<uint64_t> clamped_inputs{0};
  std::atomic<uint64_t> dropped_inputs{0};
  std::atomic<uint64_t> output_overruns{0};
  std::atomic<uint64_t> unacked_steps{0};
  std::atomic<double> last_score{-1.0};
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
