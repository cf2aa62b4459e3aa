#include "operator_console/export.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "core/status_macros.h"
#include "operator_console/robomimic_writer.h"

namespace drc::console {
namespace {

absl::StatusOr<int64_t> ParseTimeNs(const std::string& flag, const std::string& text) {
  absl::Time time;
  std::string error;
  if (!absl::ParseTime(absl::RFC3339_full, text, &time, &error)) {
    return absl::InvalidArgumentError(absl::StrCat(
        flag, " \"", text, "\" is not an RFC 3339 time like 2026-12-16T20:00:00Z (", error, ")"));
  }
  return absl::ToUnixNanos(time);
}

absl::StatusOr<double> OutcomeScore(const std::string& outcome) {
  if (outcome == "success") return 1.0;
  if (outcome == "partial") return 0.5;
  if (outcome == "failure") return 0.0;
  return absl::InvalidArgumentError(
      absl::StrCat("--outcome-at-least \"", outcome, "\": use success, partial or failure"));
}

// The episodes to export, oldest first.
absl::StatusOr<std::vector<v1::EpisodeSummary>> SelectEpisodes(const client::ServerClient& client,
                                                               const ExportFlags& flags) {
  DRC_ASSIGN_OR_RETURN(v1::EpisodeFilter filter, BuildFilter(flags.filter));
  filter.set_ended_only(true);
  if (!flags.outcome_at_least.empty()) {
    DRC_ASSIGN_OR_RETURN(double score, OutcomeScore(flags.outcome_at_least));
    filter.set_min_outcome_score(score);
  }
  int64_t after_ns = INT64_MIN, before_ns = INT64_MAX;
  if (!flags.started_after.empty()) {
    DRC_ASSIGN_OR_RETURN(after_ns, ParseTimeNs("--started-after", flags.started_after));
  }
  if (!flags.started_before.empty()) {
    DRC_ASSIGN_OR_RETURN(before_ns, ParseTimeNs("--started-before", flags.started_before));
  }
  DRC_ASSIGN_OR_RETURN(std::vector<v1::EpisodeSummary> listed, client.ListEpisodes(filter, 0));
  std::vector<v1::EpisodeSummary> selected;
  for (v1::EpisodeSummary& episode : listed) {
    if (episode.start_ns() >= after_ns && episode.start_ns() < before_ns &&
        episode.step_count() > 0) {
      selected.push_back(std::move(episode));
    }
  }
  std::sort(selected.begin(), selected.end(), [](const auto& a, const auto& b) {
    return a.start_ns() != b.start_ns() ? a.start_ns() < b.start_ns()
                                        : a.episode_id() < b.episode_id();
  });
  return selected;
}

// data.attrs["env_args"]: what a reader needs to interpret the arrays.
nlohmann::json EnvArgs(const std::vector<v1::EpisodeSummary>& episodes, const ExportFlags& flags) {
  std::vector<std::string> tasks;
  for (const v1::EpisodeSummary& e : episodes) {
    if (std::find(tasks.begin(), tasks.end(), e.task()) == tasks.end()) tasks.push_back(e.task());
  }
  nlohmann::json env = {
      {"env_name", tasks.size() == 1 ? "drc_" + tasks.front() : std::string("drc_mixed")},
      // Not one of robomimic's simulators (1-3): drc's episodes replay in drc-sim-replay.
      {"type", 0},
      {"env_kwargs",
       {{"tasks", tasks},
        {"action_layout", {"x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "gripper_opening"}},
        {"action", "executed target a'_t in the arm's base frame (rotation vector)"},
        {"drc_frame_layout",
         "image_features[F], x_m, y_m, z_m, rx_rad, ry_rad, rz_rad, gripper_opening"},
        {"images", flags.images},
        {"step_stamps", "drc/stamp_ns (the arm's clock, ns)"}}},
      {"drc_format", 1},
  };
  return env;
}

}  // namespace

absl::StatusOr<ExportSummary> ExportEpisodes(const client::ServerClient& client,
                                             const ExportFlags& flags) {
  const auto started = std::chrono::steady_clock::now();
  if (flags.format != "robomimic") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown export format \"", flags.format, "\" (robomimic is supported)"));
  }
  if (flags.out_path.empty()) return absl::InvalidArgumentError("export needs --out FILE.hdf5");
  if (flags.episodes_per_read < 1) {
    return absl::InvalidArgumentError("episodes per read must be at least 1");
  }
  DRC_ASSIGN_OR_RETURN(std::vector<v1::EpisodeSummary> episodes, SelectEpisodes(client, flags));
  if (episodes.empty()) {
    return absl::NotFoundError(
        "no ended episode with stored steps matches the filters; nothing was written");
  }

  const std::string partial = absl::StrCat(flags.out_path, ".partial-", ::getpid());
  absl::StatusOr<std::unique_ptr<RobomimicWriter>> writer =
      RobomimicWriter::Create(partial, EnvArgs(episodes, flags), flags.images);
  if (!writer.ok()) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    return absl::InvalidArgumentError(absl::StrCat(
        "cannot write ", flags.out_path, " (does its directory exist and is it writable?)"));
  }
  std::map<std::string, const v1::EpisodeSummary*> by_id;
  for (const v1::EpisodeSummary& e : episodes) by_id[e.episode_id()] = &e;

  // Steps go into the writer as they arrive; an episode is written as soon as the next begins.
  std::string current_id;
  auto end_current = [&]() -> absl::Status {
    if (current_id.empty()) return absl::OkStatus();
    by_id.erase(current_id);
    current_id.clear();
    return (*writer)->EndEpisode();
  };
  absl::Status status = absl::OkStatus();
  for (size_t first = 0; status.ok() && first < episodes.size(); first += flags.episodes_per_read) {
    v1::ReadStepsRequest request;
    request.set_include_images(flags.images);
    const size_t end = std::min(episodes.size(), first + flags.episodes_per_read);
    for (size_t i = first; i < end; ++i) request.add_episode_ids(episodes[i].episode_id());
    status = client.ReadSteps(request, [&](const v1::StepBatch& batch) -> absl::Status {
      for (const v1::StepRecord& step : batch.steps()) {
        if (step.episode_id() != current_id) {
          DRC_RETURN_IF_ERROR(end_current());
          const auto it = by_id.find(step.episode_id());
          if (it == by_id.end()) {
            return absl::InternalError(absl::StrCat("the server sent steps of ", step.episode_id(),
                                                    ", which was not asked for"));
          }
          DRC_RETURN_IF_ERROR((*writer)->BeginEpisode(*it->second));
          current_id = step.episode_id();
        }
        DRC_RETURN_IF_ERROR((*writer)->AddStep(step));
      }
      return absl::OkStatus();
    });
    if (status.ok()) status = end_current();
  }
  if (status.ok() && !by_id.empty()) {
    status = absl::DataLossError(absl::StrCat("the server sent no steps for ", by_id.size(),
                                              " listed episode(s), e.g. ", by_id.begin()->first));
  }
  ExportSummary summary;
  summary.episodes = (*writer)->episodes();
  summary.steps = (*writer)->steps();
  if (status.ok()) status = (*writer)->Finish();
  writer->reset();
  std::error_code error;
  if (status.ok()) {
    std::filesystem::rename(partial, flags.out_path, error);
    if (error) {
      status = absl::InvalidArgumentError(
          absl::StrCat("cannot move the export to ", flags.out_path, ": ", error.message()));
    }
  }
  if (!status.ok()) {
    std::filesystem::remove(partial, error);
    return status;
  }
  summary.bytes = static_cast<int64_t>(std::filesystem::file_size(flags.out_path, error));
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

absl::Status RunEpisodesExport(const client::ServerClient& client, const ExportFlags& flags,
                               bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(ExportSummary summary, ExportEpisodes(client, flags));
  const double rate = summary.seconds > 0.0 ? summary.steps / summary.seconds : 0.0;
  if (json) {
    out << nlohmann::json({{"path", flags.out_path},
                           {"format", flags.format},
                           {"episodes", summary.episodes},
                           {"steps", summary.steps},
                           {"bytes", summary.bytes},
                           {"seconds", summary.seconds},
                           {"steps_per_s", rate}})
               .dump(2)
        << "\n";
  } else {
    out << absl::StrFormat("exported %d episodes, %d steps to %s (%.1f MB, %.2f s, %.0f steps/s)\n",
                           summary.episodes, summary.steps, flags.out_path, summary.bytes / 1e6,
                           summary.seconds, rate);
  }
  return absl::OkStatus();
}

}  // namespace drc::console
