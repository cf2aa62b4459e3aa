#ifndef DRC_ARM_AGENT_AGENT_H_
#define DRC_ARM_AGENT_AGENT_H_

// drc-arm's engine: the fixed-period control loop around a backend, the policy's inference
// thread, the recorder that spools every step, the loader of pushed policies, and the link to
// drc-server.
//
// Threads, what each owns, and where to read it:
//   control loop   (agent.cc) the backend, the core ArmController, the episode; each cycle it
//                  drains its inbox (operator input and commands from the link, loop_inbox.h)
//                  and inference's results (action chunks), runs one core step, writes the
//                  target, reads the state and builds the next observation (camera capture and
//                  perception included, so a step's period must cover them), and emits the step
//                  to the recorder. In wall mode the agent's code takes no lock on the path of a
//                  step: data enters and leaves the loop only through SpscRing mailboxes and
//                  atomics, and the loop waits (yielding) only while the recorder's mailbox is
//                  full. The locks it does take: the policy lock when an episode starts and once
//                  per idle iteration between episodes, and spdlog's, since it logs at episode
//                  boundaries, on link changes, and on refusals and errors. In lockstep mode it
//                  also sends each step's telemetry, waits for the step's answer and runs
//                  inference itself (determinism, not latency, is the goal).
//   inference      (inference_worker.h) runs the policy on the observations the loop sends and
//                  returns action chunks; swaps in a newly verified policy before its next
//                  inference (so the new policy's first chunk takes over at a chunk boundary).
//   recorder       (recorder.h) turns loop outputs into StepRecords and episode events, appends
//                  them to the spool, feeds video, and sends telemetry at its own rate (wall mode
//                  only: in lockstep mode every telemetry comes from the loop, in step order).
//   policy loader  (policy_updater.h) loads a pushed policy once the link's reader thread has
//                  reassembled it and checked its checksum, hands it to inference, and
//                  acknowledges every push, taken or refused.
//   link           ServerLink's threads (upload the spool, relay the server's messages).

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "arm_agent/arm_clock.h"
#include "arm_agent/backend.h"
#include "arm_agent/server_link.h"
#include "arm_agent/spool.h"
#include "core/arm_controller.h"
#include "core/observation.h"
#include "drc/v1/common.pb.h"
#include "policy_service/policy.h"

namespace drc::arm {

// Builds the policy's observation from the cameras and the measured state.
using ObservationBuilder = std::function<absl::StatusOr<core::Observation>(
    const CameraImages& images, const BackendState& state)>;

// Loads a verified artifact into a runnable policy (refusing one that does not fit the arm).
using PolicyLoader =
    std::function<absl::StatusOr<std::unique_ptr<policy::Policy>>(const std::string& bytes)>;

// Writes an episode's camera views with overlays (the --record-video hook); may be empty.
class EpisodeVideoSink {
 public:
  virtual ~EpisodeVideoSink() = default;
  virtual void Begin(const std::string& episode_id) = 0;
  // One executed step: the frames it acted on, what the core did, the measured state after it
  // and the backend's view of the task (when it has one).
  virtual void Frame(const CameraImages& images, const core::ControlStep& step,
                     const BackendState& state, const std::optional<TaskStatus>& task) = 0;
  virtual void End() = 0;
};

// Which pose the policy observes while a correction offset moves the arm.
enum class PolicyPose {
  // The measured pose, as recorded (the paper's a'_t = a_t + v s_t with a_t from the real
  // observation). A policy whose targets follow its observed pose then re-adds the offset at
  // every chunk (bench/policy_service/policy_sensitivity measures how much).
  kMeasured,
  // The measured pose with the applied offset taken out: the policy acts in its own, uncorrected
  // frame and the offset is added to its targets once. Recorded observations stay measured.
  kUncorrected,
};

struct AgentConfig {
  std::string arm_id;
  std::string task;
  std::string object;
  uint64_t seed = 1;
  // Simulated time runs this many times faster than the wall clock (sim backends, wall clock).
  double time_scale = 1.0;
  // Wall: a fixed period on the steady clock. Lockstep (sim backends): a step runs only once
  // the operator input answering it has arrived (arm_link.proto, "Clocks"), and inference runs
  // on the loop's thread, so the same seed gives the same episode whatever the machine's load.
  ClockMode clock = ClockMode::kWall;
  // The steady clock in ns (empty = the process's std::chrono::steady_clock); tests inject one,
  // as they do server/hub.h's Clock. What the loop and the recorder time reads it: the wall-mode
  // period and overruns, wall-mode arm time and stale-input watchdog, the telemetry and idle
  // camera rates, lockstep resends, on_loop_iteration. It must be thread-safe (both threads read
  // it). Sleeps and mailbox waits still pass in real time (the loop sleeps the difference it
  // reads); the ServerLink's liveness and backoff keep the process's steady clock; stamps on
  // records, events and telemetry are calendar time (the system clock).
  std::function<int64_t()> steady_ns;
  core::ControllerConfig controller;
  PolicyPose policy_pose = PolicyPose::kMeasured;
  double telemetry_hz = 20.0;
  // Camera frames in telemetry for a live view (0 = none).
  double telemetry_frames_hz = 2.0;
  // Keep JPEG camera frames in every step record.
  bool record_images = false;
  // On link loss: finish the executing chunk and hold (true) or continue (false).
  bool hold_on_link_loss = true;
  // Episodes to run on its own, back to back (0 = wait for the server's episode commands).
  int episodes = 0;
  // Settings for episodes the agent starts on its own.
  drc::v1::DatasetTag dataset_tag = drc::v1::DATASET_TAG_EVALUATION;
  int round = 0;
  double time_limit_s = 60.0;
  std::string label;
  // Called by the control loop at the end of every iteration, before it sleeps, with the steady
  // clock (ns) when the iteration woke and when its work was done (for benchmarks of the loop's
  // timing). Runs on the loop thread: it must be cheap and must not block. Empty = none.
  std::function<void(int64_t woke_ns, int64_t done_ns)> on_loop_iteration;
};

// What Run() did, for the caller's exit message.
struct AgentSummary {
  int episodes_finished = 0;
  int64_t steps = 0;
  bool drained = false;
};

// Thread-safety: construct, then Run() from one thread; RequestStop() from any thread.
class ArmAgent {
 public:
  // `initial_policy` may be null (the arm waits for one from the server). `video` may be null.
  ArmAgent(AgentConfig config, std::unique_ptr<ArmBackend> backend,
           ObservationBuilder build_observation,
           std::shared_ptr<const policy::Policy> initial_policy, PolicyLoader load_policy,
           std::unique_ptr<Spool> spool, LinkConfig link, std::unique_ptr<EpisodeVideoSink> video);
  ~ArmAgent();

  // Runs until RequestStop() or, with config.episodes > 0, until those episodes are done and
  // uploaded (or 10 s after, when the server is away). Errors only for a backend that cannot
  // be configured or activated.
  absl::StatusOr<AgentSummary> Run();
  void RequestStop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_AGENT_H_
