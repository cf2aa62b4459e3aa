#ifndef DRC_ARM_AGENT_RECORDER_H_
#define DRC_ARM_AGENT_RECORDER_H_

// What the control loop hands out, and the thread that records it.
//
// The control loop emits one LoopOutput per iteration (a step, an episode's start or end, or an
// idle snapshot between episodes) into the recorder's SpscRing mailbox (1024 deep). The recorder
// thread, its only consumer, turns steps into StepRecords and appends them and the episode
// events to the spool in the loop's order, feeds the video sink, and in wall mode sends
// telemetry at its own rate from the latest output. In lockstep mode the control loop sends
// every telemetry itself, through the same TelemetrySender, so that telemetry keeps the order of
// the steps.
//
// The recorder owns its writes to the spool (under the spool mutex it shares with the link, which
// uploads and acknowledges) and the video sink; it reports the spool's backlog to telemetry
// through TelemetryCounters, so that no telemetry waits on the spool's lock.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "arm_agent/agent.h"
#include "arm_agent/arm_clock.h"
#include "arm_agent/backend.h"
#include "arm_agent/server_link.h"
#include "arm_agent/spool.h"
#include "arm_agent/spsc_ring.h"
#include "core/arm_controller.h"
#include "core/observation.h"
#include "drc/v1/arm_link.pb.h"
#include "policy_service/policy.h"

namespace drc::arm {

// One loop output: a step, an episode boundary, or (between episodes) the idle state for
// telemetry.
struct LoopOutput {
  enum class Kind { kStep, kEpisodeStart, kEpisodeEnd, kIdle };
  Kind kind = Kind::kIdle;
  core::ControlStep step;
  // The controller's correction parameters at the step (reported in telemetry).
  core::CorrectionParams params;
  // The observation the step acted on and the frames it was built from.
  core::Observation observation;
  CameraImages images;
  // kStep: the measured state after the step; kIdle: the state now (default when the backend
  // has none to read yet).
  BackendState state;
  // The policy whose chunk the step executed (kIdle: the newest policy).
  std::shared_ptr<const policy::Policy> policy;
  std::optional<SimGroundTruth> truth;
  std::optional<TaskStatus> task;
  uint64_t episode_serial = 0;
  // kStep: the episode's steps so far (this one included) and those with the pedal held.
  int64_t episode_steps = 0;
  int64_t episode_intervention_steps = 0;
  // kEpisodeStart and kEpisodeEnd: the event to spool.
  drc::v1::EpisodeEvent event;
};

// What telemetry's LinkHealth and last score report, each written by the thread that counts it.
struct TelemetryCounters {
  std::atomic<uint64_t> unacked_steps{0};    // the recorder (the spool's backlog)
  std::atomic<uint64_t> rejected_inputs{0};  // the control loop
  std::atomic<uint64_t> clamped_inputs{0};   // the control loop
  std::atomic<double> last_score{-1.0};      // the control loop, at an episode's end
};

// Builds a Telemetry message from a loop output and hands it to the link (which keeps only the
// newest unsent one).
// Thread-safety: Send from one thread per run: the recorder's in wall mode, the control loop's
// in lockstep mode (it reads the arm clock, whose lockstep time belongs to the loop).
class TelemetrySender {
 public:
  // All borrowed; they must outlive the sender. `offset_limit_m` is the controller's cap on the
  // correction's translation (Telemetry.offset_limit_m).
  TelemetrySender(const ArmClock* clock, double offset_limit_m, ServerLink* link,
                  const TelemetryCounters* counters)
      : clock_(clock), offset_limit_m_(offset_limit_m), link_(link), counters_(counters) {}

  // `with_frames`: JPEG camera frames of `latest` are attached. `episode`: the id of the running
  // episode (telemetry of a step carries it). `clock_step` and `awaiting`:
  // Telemetry.clock_step and awaiting_input (lockstep; 0 and false otherwise).
  void Send(const LoopOutput& latest, bool with_frames, const std::string& episode,
            uint64_t clock_step, bool awaiting) const;

 private:
  const ArmClock* const clock_;
  const double offset_limit_m_;
  ServerLink* const link_;
  const TelemetryCounters* const counters_;
};

struct RecorderOptions {
  // Keep JPEG camera frames in every step record.
  bool record_images = false;
  // Send telemetry at telemetry_hz, with frames at telemetry_frames_hz (0 = none); false in
  // lockstep mode, where the control loop sends it.
  bool send_telemetry = true;
  double telemetry_hz = 20.0;
  double telemetry_frames_hz = 2.0;
};

// The recorder thread.
// Thread-safety: Emit from the control loop's thread only; the rest from the thread that runs
// the agent (CloseOrphanedEpisode before Start).
class Recorder {
 public:
  // All pointers are borrowed and must outlive the recorder; `video` may be null. `clock`
  // paces telemetry and the backlog count (its steady clock).
  Recorder(RecorderOptions options, const ArmClock* clock, Spool* spool, absl::Mutex* spool_mutex,
           ServerLink* link, EpisodeVideoSink* video, const TelemetrySender* telemetry,
           TelemetryCounters* counters);
  ~Recorder() { Finish(); }

  // Closes an episode a crashed agent left open in the spool (as "aborted"), so the server sees
  // how it ended.
  void CloseOrphanedEpisode();

  void Start();
  // Control loop: hands one output over. Never drops a step: while the mailbox is full (the
  // recorder drains far faster than the loop fills) it waits, yielding, and counts an overrun.
  void Emit(LoopOutput&& output);
  // Records everything emitted so far, then ends the thread.
  void Finish();

  // How often Emit had to wait.
  uint64_t overruns() const { return overruns_.load(); }

 private:
  void Loop();
  void FillStepRecord(const LoopOutput& output, drc::v1::StepRecord* record) const;
  // Appends until it succeeds: a step that reached the recorder is never dropped. Steps go
  // before the events queued after them, so the spool keeps the loop's order.
  void Persist(std::vector<drc::v1::StepRecord>& batch, std::vector<drc::v1::EpisodeEvent>& events);
  void RefreshUnackedSteps();

  const RecorderOptions options_;
  const ArmClock* const clock_;
  Spool* const spool_ ABSL_PT_GUARDED_BY(spool_mutex_);
  absl::Mutex* const spool_mutex_;
  ServerLink* const link_;
  EpisodeVideoSink* const video_;
  const TelemetrySender* const telemetry_;
  TelemetryCounters* const counters_;

  SpscRing<LoopOutput, 1024> outputs_;
  std::atomic<uint64_t> overruns_{0};
  std::atomic<bool> finishing_{false};
  std::thread thread_;
  // The episode the recorded steps belong to (the recorder thread's).
  std::string episode_id_;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_RECORDER_H_
