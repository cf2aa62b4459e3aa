#include "arm_agent/recorder.h"

#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "common/scheduling.h"
#include "proto/convert.h"

namespace drc::arm {
namespace {

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("arm"); }

// How often the spool's backlog is counted for telemetry.
constexpr int64_t kBacklogCountPeriodNs = 20'000'000;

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

// A period in seconds as steady-clock nanoseconds, truncated as std::chrono's duration_cast
// truncates.
int64_t PeriodNs(double period_s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::duration<double>(period_s))
      .count();
}

}  // namespace

void TelemetrySender::Send(const LoopOutput& latest, bool with_frames, const std::string& episode,
                           uint64_t clock_step, bool awaiting) const {
  drc::v1::Telemetry telemetry;
  telemetry.set_stamp_ns(UnixTimeNs());
  telemetry.set_arm_time_s(static_cast<double>(clock_->NowNs()) * 1e-9);
  telemetry.set_clock_step(clock_step);
  telemetry.set_awaiting_input(awaiting);
  telemetry.set_mode(convert::ToProto(latest.step.mode));
  telemetry.set_method(convert::ToProto(latest.step.method));
  convert::ToProto(latest.state.measured_pose, telemetry.mutable_pose());
  telemetry.set_gripper_opening(latest.state.gripper_opening);
  convert::ToProto(latest.step.offset, telemetry.mutable_offset());
  telemetry.set_offset_limit_m(offset_limit_m_);
  telemetry.mutable_parameters()->set_method(convert::ToProto(latest.params.method));
  telemetry.mutable_parameters()->set_decay_rate(latest.params.decay_rate);
  telemetry.mutable_parameters()->set_motion_scale(latest.params.motion_scale);
  telemetry.set_decay_factor(latest.step.decay_factor);
  if (latest.step.policy_action_valid) {
    convert::ToProto(latest.step.policy_action, telemetry.mutable_policy_action());
  }
  convert::ToProto(latest.step.executed, telemetry.mutable_executed_action());
  if (latest.kind == LoopOutput::Kind::kStep) {
    telemetry.set_episode_id(episode);
    telemetry.set_episode_step(static_cast<uint32_t>(latest.step.step));
    telemetry.set_episode_steps(static_cast<uint32_t>(latest.episode_steps));
    telemetry.set_episode_intervention_steps(
        static_cast<uint32_t>(latest.episode_intervention_steps));
  }
  telemetry.set_pedal_held(latest.step.pedal_held);
  telemetry.set_policy_version(latest.policy ? latest.policy->version() : "");
  drc::v1::LinkHealth* health = telemetry.mutable_link();
  health->set_round_trip_s(link_->round_trip_s());
  health->set_reconnects(link_->reconnects());
  health->set_unacked_steps(counters_->unacked_steps.load());
  health->set_rejected_inputs(counters_->rejected_inputs.load());
  health->set_clamped_inputs(counters_->clamped_inputs.load());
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
  telemetry.set_last_score(counters_->last_score.load());
  link_->SendTelemetry(std::move(telemetry));
}

Recorder::Recorder(RecorderOptions options, const ArmClock* clock, Spool* spool,
                   absl::Mutex* spool_mutex, ServerLink* link, EpisodeVideoSink* video,
                   const TelemetrySender* telemetry, TelemetryCounters* counters)
    : options_(options),
      clock_(clock),
      spool_(spool),
      spool_mutex_(spool_mutex),
      link_(link),
      video_(video),
      telemetry_(telemetry),
      counters_(counters) {}

void Recorder::CloseOrphanedEpisode() {
  absl::MutexLock lock(spool_mutex_);
  absl::StatusOr<std::string> open = spool_->OpenEpisode();
  if (!open.ok() || open->empty()) return;
  drc::v1::EpisodeEvent event;
  event.set_episode_id(*open);
  event.mutable_end()->set_outcome("aborted");
  event.mutable_end()->set_end_ns(UnixTimeNs());
  if (spool_->AppendEpisodeEvent(event).ok()) (void)spool_->SetOpenEpisode("");
  Log()->warn("episode {} was left open by an earlier run; closed as aborted", *open);
}

void Recorder::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void Recorder::Emit(LoopOutput&& output) {
  while (!outputs_.Push(std::move(output))) {
    ++overruns_;
    std::this_thread::yield();
  }
}

void Recorder::Finish() {
  finishing_ = true;
  if (thread_.joinable()) thread_.join();
}

void Recorder::FillStepRecord(const LoopOutput& output, drc::v1::StepRecord* record) const {
  const core::ControlStep& step = output.step;
  record->set_episode_id(episode_id_);
  record->set_step_index(static_cast<uint32_t>(step.step));
  record->set_stamp_ns(UnixTimeNs());
  drc::v1::Observation* observation = record->mutable_observation();
  for (int i = 0; i < output.observation.feature_count; ++i) {
    observation->add_image_features(output.observation.image_features[i]);
  }
  convert::ToProto(output.observation.gripper_pose, observation->mutable_gripper_pose());
  observation->set_gripper_opening(output.observation.gripper_opening);
  if (options_.record_images) {
    AppendJpeg(output.images.top, "top", observation->mutable_frames());
    AppendJpeg(output.images.wrist, "wrist", observation->mutable_frames());
  }
  // Without a policy the record still carries a policy action (readers of older stores expect
  // one): the executed action, flagged as such.
  convert::ToProto(step.policy_action_valid ? step.policy_action : step.executed,
                   record->mutable_policy_action());
  record->set_policy_action_missing(!step.policy_action_valid);
  convert::ToProto(step.offset, record->mutable_offset());
  record->set_decay_factor(step.decay_factor);
  convert::ToProto(step.executed, record->mutable_executed_action());
  record->set_pedal_held(step.pedal_held);
  record->set_mode(convert::ToProto(step.mode));
  record->set_method(convert::ToProto(step.method));
  record->set_policy_version(output.policy ? output.policy->version() : "");
  convert::ToProto(step.safety, record->mutable_safety());
}

void Recorder::RefreshUnackedSteps() {
  absl::MutexLock lock(spool_mutex_);
  absl::StatusOr<int64_t> pending = spool_->PendingSteps();
  if (pending.ok()) counters_->unacked_steps = static_cast<uint64_t>(*pending);
}

void Recorder::Persist(std::vector<drc::v1::StepRecord>& batch,
                       std::vector<drc::v1::EpisodeEvent>& events) {
  while (!batch.empty() || !events.empty()) {
    absl::Status status;
    {
      absl::MutexLock lock(spool_mutex_);
      status = spool_->AppendSteps(batch);
      if (status.ok()) batch.clear();
      while (status.ok() && !events.empty()) {
        const drc::v1::EpisodeEvent& event = events.front();
        status = spool_->AppendEpisodeEvent(event);
        if (status.ok())
          status = spool_->SetOpenEpisode(event.has_start() ? event.episode_id() : "");
        if (status.ok()) events.erase(events.begin());
      }
    }
    if (status.ok()) break;
    Log()->error("spool write failed, retrying: {}", status.ToString());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  link_->NotifySpoolChanged();
}

void Recorder::Loop() {
  // Spool writes are bulk work (common/scheduling.h). The control loop waits on this thread only
  // when the ring is full, 1024 steps (102 s at 10 Hz) behind: normal priority cannot hold it up.
  common::UseNormalPriority();
  const int64_t telemetry_period_ns = PeriodNs(1.0 / options_.telemetry_hz);
  const int64_t frames_period_ns =
      PeriodNs(options_.telemetry_frames_hz > 0 ? 1.0 / options_.telemetry_frames_hz : 1e9);
  int64_t next_telemetry_ns = clock_->SteadyNs();
  int64_t next_frames_ns = clock_->SteadyNs();
  int64_t next_pending_count_ns = clock_->SteadyNs();
  std::optional<LoopOutput> latest;
  std::vector<drc::v1::StepRecord> batch;
  std::vector<drc::v1::EpisodeEvent> events;
  while (true) {
    // Read before draining: whatever the control loop emitted before it called Finish() is in
    // the ring by the time finishing_ reads true, so the drain below gets it. (Read after the
    // drain, an output emitted between the last Pop and Finish() was lost: the fault suite
    // found the last step and the end event of an episode missing, 2 trials in 18.)
    const bool finishing = finishing_.load();
    bool any = false;
    while (std::optional<LoopOutput> output = outputs_.Pop()) {
      any = true;
      switch (output->kind) {
        case LoopOutput::Kind::kStep:
          FillStepRecord(*output, &batch.emplace_back());
          if (video_) video_->Frame(output->images, output->step, output->state, output->task);
          latest = std::move(output);
          break;
        case LoopOutput::Kind::kEpisodeStart:
          // Events keep their place in the order: the steps before go first.
          Persist(batch, events);
          episode_id_ = output->event.episode_id();
          events.push_back(output->event);
          Persist(batch, events);
          if (video_) video_->Begin(episode_id_);
          break;
        case LoopOutput::Kind::kEpisodeEnd:
          Persist(batch, events);
          events.push_back(output->event);
          Persist(batch, events);
          if (video_) video_->End();
          break;
        case LoopOutput::Kind::kIdle:
          latest = std::move(output);
          break;
      }
      if (batch.size() >= 256) Persist(batch, events);
    }
    Persist(batch, events);
    const int64_t now_ns = clock_->SteadyNs();
    if (now_ns >= next_pending_count_ns) {
      RefreshUnackedSteps();
      next_pending_count_ns = now_ns + kBacklogCountPeriodNs;
    }
    if (latest && now_ns >= next_telemetry_ns && options_.send_telemetry) {
      const bool frames = now_ns >= next_frames_ns;
      telemetry_->Send(*latest, frames, episode_id_, 0, false);
      next_telemetry_ns = now_ns + telemetry_period_ns;
      if (frames) next_frames_ns = now_ns + frames_period_ns;
    }
    if (!any) {
      if (finishing) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
}

}  // namespace drc::arm
