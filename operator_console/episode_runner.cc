#include "operator_console/episode_runner.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace drc::console {
namespace {

// A START the arm has not acted on within this long is sent again.
constexpr int64_t kStartTimeoutNs = 10'000'000'000;
constexpr int64_t kRetryAfterNs = 1'000'000'000;
constexpr int kMaxFailures = 5;
// Views in a row without the episode's id before it counts as ended.
constexpr int kEndViews = 3;

}  // namespace

EpisodeRunner::EpisodeRunner(EpisodePlan plan, std::vector<std::string> arm_ids, double period_s,
                             double time_scale, bool lockstep)
    : plan_(std::move(plan)),
      arm_ids_(std::move(arm_ids)),
      period_s_(period_s),
      time_scale_(time_scale),
      lockstep_(lockstep) {
  for (const std::string& arm : arm_ids_) runs_[arm];
  if (plan_.episodes <= 0) {
    for (auto& [arm, run] : runs_) run.phase = Phase::kFinished;
  }
}

namespace {
// Whether the arm's mode has something driving it (the policy, a correction, teleop): an
// episode in one of these modes is still running.
bool Drives(const v1::Telemetry& t) {
  return t.mode() == v1::ARM_MODE_AUTONOMOUS || t.mode() == v1::ARM_MODE_CORRECTING ||
         t.mode() == v1::ARM_MODE_TELEOP;
}
}  // namespace

std::vector<v1::CommandArmRequest> EpisodeRunner::OnView(const v1::ArmsView& view,
                                                         int64_t wall_ns) {
  std::vector<v1::CommandArmRequest> commands;
  for (const v1::ArmState& arm : view.arms()) {
    auto it = runs_.find(arm.arm_id());
    if (it == runs_.end()) continue;
    ArmRun& run = it->second;
    const v1::Telemetry& t = arm.telemetry();
    switch (run.phase) {
      case Phase::kFinished:
        break;
      case Phase::kIdle: {
        if (!arm.connected() || run.command_in_flight || wall_ns < run.retry_after_ns) break;
        // An episode someone else started (e.g. a console that died) runs to its end first: in
        // lockstep the arm takes no command mid-episode, and a START sent then was never acted
        // on while the session waited for it (the fault suite's console-kill trial hung).
        if (!t.episode_id().empty() && Drives(t)) break;
        v1::CommandArmRequest request;
        request.set_arm_id(arm.arm_id());
        v1::EpisodeCommand* e = request.mutable_episode();
        e->set_command(v1::EpisodeCommand::COMMAND_START);
        e->set_seed(plan_.seed + static_cast<uint64_t>(run.started));
        e->set_dataset_tag(plan_.dataset_tag);
        e->set_round(plan_.round);
        e->set_method(plan_.method);
        e->set_decay_rate(plan_.decay_rate);
        e->set_object(plan_.object);
        e->set_label(plan_.label);
        e->set_time_limit_s(plan_.time_limit_s);
        run.previous_episode_id = t.episode_id();
        run.command_in_flight = true;
        run.command_sent_ns = wall_ns;
        run.phase = Phase::kStarting;
        commands.push_back(std::move(request));
        break;
      }
      case Phase::kStarting: {
        if (!t.episode_id().empty() && t.episode_id() != run.previous_episode_id) {
          run.phase = Phase::kRunning;
          run.episode_id = t.episode_id();
          run.started += 1;
          // Step k ran k control periods (in simulated time) after the start.
          const double since_start_s = t.episode_step() * period_s_ / time_scale_;
          run.started_wall_ns = t.stamp_ns() - static_cast<int64_t>(since_start_s * 1e9);
          if (!first_start_wall_ns_) first_start_wall_ns_ = run.started_wall_ns;
          run.last_score = t.last_score();
        } else if (!run.command_in_flight && wall_ns - run.command_sent_ns > kStartTimeoutNs) {
          run.phase = Phase::kIdle;
        }
        break;
      }
      case Phase::kRunning: {
        if (t.episode_id() == run.episode_id) {
          run.last_score = t.last_score();
          run.empty_views = 0;
          break;
        }
        // A telemetry sample between steps can carry no episode id: the episode has ended only
        // when another one runs, or when the id stays away and the arm holds (it does at the end).
        if (t.episode_id().empty() && !lockstep_) {
          if (++run.empty_views < kEndViews || Drives(t)) break;
        }
        EndedEpisode ended;
        ended.arm_id = arm.arm_id();
        ended.episode_id = run.episode_id;
        ended.seed = plan_.seed + static_cast<uint64_t>(run.started - 1);
        ended.last_score = t.last_score();
        ended.started_wall_ns = run.started_wall_ns;
        ended.ended_wall_ns = wall_ns;
        ended_.push_back(std::move(ended));
        run.ended += 1;
        run.episode_id.clear();
        run.empty_views = 0;
        run.phase = run.started >= plan_.episodes ? Phase::kFinished : Phase::kIdle;
        break;
      }
    }
  }
  return commands;
}

void EpisodeRunner::CommandResult(const std::string& arm_id, const absl::Status& status,
                                  int64_t wall_ns) {
  auto it = runs_.find(arm_id);
  if (it == runs_.end()) return;
  ArmRun& run = it->second;
  run.command_in_flight = false;
  if (status.ok()) return;
  run.failures += 1;
  run.retry_after_ns = wall_ns + kRetryAfterNs;
  if (run.phase == Phase::kStarting) run.phase = Phase::kIdle;
  if (run.failures >= kMaxFailures) {
    run.phase = Phase::kFinished;
    if (error_.ok()) {
      error_ = absl::Status(
          status.code(), absl::StrCat("cannot start episodes on ", arm_id, ": ", status.message()));
    }
  }
}

bool EpisodeRunner::Done() const {
  for (const auto& [arm, run] : runs_) {
    if (run.phase != Phase::kFinished) return false;
  }
  return true;
}

std::vector<EndedEpisode> EpisodeRunner::TakeEnded() {
  std::vector<EndedEpisode> out;
  out.swap(ended_);
  return out;
}

std::string EpisodeRunner::RunningEpisode(const std::string& arm_id) const {
  auto it = runs_.find(arm_id);
  if (it == runs_.end() || it->second.phase != Phase::kRunning) return "";
  return it->second.episode_id;
}

std::string EpisodeRunner::Progress() const {
  std::vector<std::string> parts;
  for (const std::string& arm : arm_ids_) {
    const ArmRun& run = runs_.at(arm);
    std::string part = absl::StrCat(arm, " ", run.ended, "/", plan_.episodes, " done");
    if (run.phase == Phase::kRunning) absl::StrAppend(&part, ", running ", run.episode_id);
    if (run.phase == Phase::kStarting) absl::StrAppend(&part, ", starting");
    parts.push_back(std::move(part));
  }
  return absl::StrJoin(parts, "; ");
}

}  // namespace drc::console
