#include "operator_console/commands.h"

#include <stdlib.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/child_process.h"
#include "common/file.h"
#include "core/status_macros.h"
#include "operator_console/format.h"
#include "operator_console/names.h"
#include "proto/convert.h"

namespace drc::console {

absl::StatusOr<v1::EpisodeFilter> BuildFilter(const EpisodeFilterFlags& flags) {
  v1::EpisodeFilter filter;
  for (const std::string& id : flags.episode_ids) filter.add_episode_ids(id);
  filter.set_arm_id(flags.arm);
  filter.set_task(flags.task);
  filter.set_object(flags.object);
  filter.set_policy_version(flags.policy_version);
  filter.set_label(flags.label);
  if (!flags.method.empty()) {
    DRC_ASSIGN_OR_RETURN(v1::CorrectionMethod method, ParseMethod(flags.method));
    filter.set_method(method);
  }
  if (!flags.tag.empty()) {
    DRC_ASSIGN_OR_RETURN(v1::DatasetTag tag, ParseTag(flags.tag));
    filter.set_dataset_tag(tag);
  }
  if (flags.round) filter.set_round(*flags.round);
  if (flags.min_score) filter.set_min_score(*flags.min_score);
  if (flags.max_score) filter.set_max_score(*flags.max_score);
  if (flags.min_score && flags.max_score && *flags.min_score > *flags.max_score) {
    return absl::InvalidArgumentError("--min-score is above --max-score");
  }
  filter.set_ended_only(flags.ended_only);
  return filter;
}

absl::Status RunArms(const client::ServerClient& client, bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::ListArmsResponse response, client.ListArms());
  std::vector<v1::ArmState> arms(response.arms().begin(), response.arms().end());
  if (json) {
    out << ArmsJson(arms).dump(2) << "\n";
  } else {
    out << ArmsTable(arms);
  }
  return absl::OkStatus();
}

absl::Status RunEpisodesList(const client::ServerClient& client, const EpisodeFilterFlags& flags,
                             size_t limit, bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::EpisodeFilter filter, BuildFilter(flags));
  DRC_ASSIGN_OR_RETURN(std::vector<v1::EpisodeSummary> episodes,
                       client.ListEpisodes(filter, limit));
  if (json) {
    out << EpisodesJson(episodes).dump(2) << "\n";
  } else {
    out << EpisodesTable(episodes);
  }
  return absl::OkStatus();
}

absl::Status RunEpisodesShow(const client::ServerClient& client, const std::string& episode_id,
                             bool with_steps, bool include_images, bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::GetEpisodeResponse response,
                       client.GetEpisode(episode_id, include_images));
  if (json) {
    out << EpisodeDetailJson(response, with_steps).dump(2) << "\n";
  } else {
    out << EpisodeDetailText(response, with_steps);
  }
  return absl::OkStatus();
}

absl::Status RunEpisodesMark(const client::ServerClient& client, const std::string& episode_id,
                             const std::string& outcome, bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::EpisodeSummary episode,
                       client.MarkEpisode(episode_id, outcome == "none" ? "" : outcome));
  if (json) {
    out << EpisodesJson({episode}).dump(2) << "\n";
  } else {
    out << EpisodesTable({episode});
  }
  return absl::OkStatus();
}

absl::Status RunEpisodesStats(const client::ServerClient& client, const EpisodeFilterFlags& flags,
                              bool json, std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::EpisodeFilter filter, BuildFilter(flags));
  DRC_ASSIGN_OR_RETURN(v1::GetStatsResponse stats, client.GetStats(filter));
  if (json) {
    out << StatsJson(stats).dump(2) << "\n";
  } else {
    out << StatsText(stats);
  }
  return absl::OkStatus();
}

absl::Status RunTrain(const client::ServerClient& client, const TrainFlags& flags, bool json,
                      std::ostream& out, std::ostream& progress) {
  v1::TriggerTrainingRequest request;
  request.set_task(flags.task);
  request.set_object(flags.object);
  request.set_base_policy_version(flags.base_policy_version);
  request.set_deploy_on_success(flags.deploy_on_success);
  v1::TrainingConfig* config = request.mutable_config();
  config->set_model(flags.model);
  config->set_epochs(flags.epochs);
  config->set_batch_size(flags.batch_size);
  config->set_learning_rate(flags.learning_rate);
  config->set_seed(flags.seed);
  config->set_use_images(flags.use_images);
  if (!flags.corrections.empty()) {
    DRC_ASSIGN_OR_RETURN(*config->mutable_corrections(),
                         convert::CorrectionSelectionNamed(flags.corrections));
  }
  config->mutable_corrections()->set_context_steps(flags.context_steps);
  config->mutable_corrections()->set_exclude_before_press_steps(flags.exclude_before_press_steps);
  config->mutable_corrections()->set_relabel_before_press_steps(flags.relabel_before_press_steps);
  if (!flags.mixing.empty()) {
    DRC_ASSIGN_OR_RETURN(v1::TrainingConfig::Mixing mixing, convert::MixingNamed(flags.mixing));
    config->set_mixing(mixing);
  }
  config->set_action_frame(flags.action_frame);
  DRC_ASSIGN_OR_RETURN(v1::TrainingJob job, client.TriggerTraining(request));
  if (job.dataset().demo_episode_ids_size() == 0) {
    progress << "warning: " << job.job_id() << " has no demonstrations (only "
             << job.dataset().corrected_episode_ids_size()
             << " corrected episodes): record some with `drc-console operate --method teleop "
                "--dataset-tag demo`\n";
  }
  if (flags.wait) {
    progress << JobLine(job) << "\n";
    DRC_ASSIGN_OR_RETURN(job, client.WatchJob(job.job_id(), flags.wait_timeout_s,
                                              [&progress](const v1::TrainingJob& update) {
                                                progress << JobLine(update) << "\n";
                                              }));
  }
  if (json) {
    out << JobJson(job).dump(2) << "\n";
  } else {
    out << JobsTable({job});
  }
  if (flags.wait && job.state() != v1::JOB_STATE_SUCCEEDED) {
    return absl::AbortedError(absl::StrCat("job ", job.job_id(), " ", JobStateName(job.state()),
                                           job.error().empty() ? "" : ": ", job.error()));
  }
  return absl::OkStatus();
}

absl::Status RunJobs(const client::ServerClient& client, const std::string& job_id,
                     const std::string& state, uint32_t limit, bool json, std::ostream& out) {
  std::vector<v1::TrainingJob> jobs;
  if (!job_id.empty()) {
    DRC_ASSIGN_OR_RETURN(v1::TrainingJob job, client.GetJob(job_id));
    jobs.push_back(std::move(job));
  } else {
    v1::ListJobsRequest request;
    if (!state.empty()) {
      DRC_ASSIGN_OR_RETURN(v1::JobState parsed, ParseJobState(state));
      request.set_state(parsed);
    }
    request.set_limit(limit);
    DRC_ASSIGN_OR_RETURN(v1::ListJobsResponse response, client.ListJobs(request));
    jobs.assign(response.jobs().begin(), response.jobs().end());
  }
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const v1::TrainingJob& job : jobs) list.push_back(JobJson(job));
    out << (job_id.empty() ? list : list[0]).dump(2) << "\n";
  } else {
    out << JobsTable(jobs);
  }
  return absl::OkStatus();
}

absl::Status RunPoliciesList(const client::ServerClient& client, const std::string& task, bool json,
                             std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(v1::ListPoliciesResponse response, client.ListPolicies(task));
  if (json) {
    out << PoliciesJson(response).dump(2) << "\n";
  } else {
    out << PoliciesText(response);
  }
  return absl::OkStatus();
}

namespace {

void PrintDeploy(const std::string& what, const v1::DeployResponse& response,
                 const std::vector<std::string>& requested, bool json, std::ostream& out) {
  if (json) {
    out << DeployJson(response, requested).dump(2) << "\n";
  } else {
    out << DeployText(what, response, requested);
  }
}

}  // namespace

absl::Status RunDeploy(const client::ServerClient& client, const std::string& version,
                       const std::vector<std::string>& arm_ids, bool json, std::ostream& out) {
  if (version.empty()) return absl::InvalidArgumentError("deploy needs a policy version");
  v1::DeployRequest request;
  request.set_version(version);
  for (const std::string& arm : arm_ids) request.add_arm_ids(arm);
  DRC_ASSIGN_OR_RETURN(v1::DeployResponse response, client.Deploy(request));
  PrintDeploy("deploy of " + version, response, arm_ids, json, out);
  return absl::OkStatus();
}

absl::Status RunRollback(const client::ServerClient& client, const std::string& version,
                         const std::vector<std::string>& arm_ids, bool json, std::ostream& out) {
  v1::RollbackRequest request;
  request.set_version(version);
  for (const std::string& arm : arm_ids) request.add_arm_ids(arm);
  DRC_ASSIGN_OR_RETURN(v1::DeployResponse response, client.Rollback(request));
  PrintDeploy(version.empty() ? "rollback to the previous version" : "rollback to " + version,
              response, arm_ids, json, out);
  return absl::OkStatus();
}

namespace {

// drc-policy-wrap's exit status for a refusal: this plus the absl status code.
constexpr int kWrapStatusExitBase = 64;

absl::StatusOr<std::string> WrapWithHelper(const std::string& module_path,
                                           const std::string& spec_path, const std::string& task) {
  DRC_ASSIGN_OR_RETURN(std::string wrapper,
                       common::FindDrcProgram("drc-policy-wrap", "policy_service"));
  char directory[] = "/tmp/drc-import-XXXXXX";
  if (::mkdtemp(directory) == nullptr) return absl::InternalError("cannot make a temporary dir");
  const std::filesystem::path dir = directory;
  std::vector<std::string> argv = {wrapper,   module_path, "--spec",
                                   spec_path, "--out",     (dir / "artifact").string()};
  if (!task.empty()) argv.insert(argv.end(), {"--task", task});
  absl::StatusOr<std::string> artifact;
  absl::StatusOr<common::ChildProcess> child =
      common::ChildProcess::Start(argv, (dir / "wrap.log").string());
  if (!child.ok()) {
    artifact = child.status();
  } else if (const int code = child->Wait(); code != 0) {
    std::string reason = common::ReadFileContents((dir / "wrap.log").string(), "log").value_or("");
    while (!reason.empty() && reason.back() == '\n') reason.pop_back();
    reason = reason.substr(reason.rfind('\n') + 1);
    const int status = code - kWrapStatusExitBase;
    artifact = absl::Status(status > 0 && status <= 16 ? static_cast<absl::StatusCode>(status)
                                                       : absl::StatusCode::kInternal,
                            absl::StrCat(module_path, " refused: ", reason));
  } else {
    artifact = common::ReadFileContents((dir / "artifact").string(), "the wrapped artifact");
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return artifact;
}

}  // namespace

absl::Status RunPoliciesImport(const client::ServerClient& client, const std::string& module_path,
                               const std::string& spec_path, const std::string& task, bool json,
                               std::ostream& out) {
  DRC_ASSIGN_OR_RETURN(std::string artifact, WrapWithHelper(module_path, spec_path, task));
  DRC_ASSIGN_OR_RETURN(v1::PolicyInfo info, client.ImportPolicy(artifact, module_path));
  v1::ListPoliciesResponse one;
  *one.add_policies() = info;
  if (json) {
    out << PoliciesJson(one).dump(2) << "\n";
  } else {
    out << "imported " << module_path << " as " << info.version() << " (" << info.task()
        << "); deploy it with: drc-console policies deploy " << info.version() << "\n";
  }
  return absl::OkStatus();
}

int RunCommand(const client::ConnectionOptions& connection,
               const std::function<absl::Status(const client::ServerClient&)>& command,
               std::ostream& err) {
  absl::StatusOr<std::unique_ptr<client::ServerClient>> client =
      client::ServerClient::Create(connection);
  absl::Status status = client.ok() ? command(**client) : client.status();
  if (status.ok()) return 0;
  err << "error: " << client::DescribeError(status);
  if (absl::IsUnauthenticated(status)) {
    err << " (the server does not know this token: check --token, --token-file or DRC_TOKEN)";
  }
  err << "\n";
  return 1;
}

}  // namespace drc::console
