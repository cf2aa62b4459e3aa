#include "experiment/server_client.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>

#include "core/status_macros.h"

namespace drc::experiment {
namespace {

absl::Status FromGrpc(const grpc::Status& status, const std::string& call) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                      call + ": " + status.error_message());
}

}  // namespace

ServerClient::ServerClient(const std::string& address, std::string token,
                           std::shared_ptr<grpc::ChannelCredentials> credentials)
    : token_(std::move(token)),
      channel_(grpc::CreateChannel(address,
                                   credentials ? credentials : grpc::InsecureChannelCredentials())),
      operator_(drc::v1::Operator::NewStub(channel_)),
      episodes_(drc::v1::Episodes::NewStub(channel_)),
      training_(drc::v1::Training::NewStub(channel_)),
      policies_(drc::v1::Policies::NewStub(channel_)) {}

void ServerClient::Prepare(grpc::ClientContext* context, double deadline_s) const {
  context->AddMetadata("authorization", "Bearer " + token_);
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(deadline_s * 1000)));
}

absl::StatusOr<std::vector<drc::v1::ArmState>> ServerClient::ListArms() {
  grpc::ClientContext context;
  Prepare(&context, 5.0);
  drc::v1::ListArmsResponse response;
  if (absl::Status status = FromGrpc(
          operator_->ListArms(&context, drc::v1::ListArmsRequest(), &response), "ListArms");
      !status.ok()) {
    return status;
  }
  return std::vector<drc::v1::ArmState>(response.arms().begin(), response.arms().end());
}

absl::Status ServerClient::CommandArm(const std::string& arm_id,
                                      const drc::v1::EpisodeCommand& command) {
  grpc::ClientContext context;
  Prepare(&context, 5.0);
  drc::v1::CommandArmRequest request;
  request.set_arm_id(arm_id);
  *request.mutable_episode() = command;
  drc::v1::CommandArmResponse response;
  return FromGrpc(operator_->CommandArm(&context, request, &response), "CommandArm " + arm_id);
}

absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> ServerClient::ListEpisodes(
    const drc::v1::EpisodeFilter& filter) {
  std::vector<drc::v1::EpisodeSummary> out;
  std::string token;
  do {
    grpc::ClientContext context;
    Prepare(&context, 30.0);
    drc::v1::ListEpisodesRequest request;
    *request.mutable_filter() = filter;
    request.mutable_page()->set_page_size(1000);
    request.mutable_page()->set_page_token(token);
    drc::v1::ListEpisodesResponse response;
    if (absl::Status status =
            FromGrpc(episodes_->ListEpisodes(&context, request, &response), "ListEpisodes");
        !status.ok()) {
      return status;
    }
    out.insert(out.end(), response.episodes().begin(), response.episodes().end());
    token = response.next_page_token();
  } while (!token.empty());
  // The server lists by start time, which depends on how the arms' episodes interleaved on the
  // wall clock; (seed, arm) depends only on the protocol, so datasets and lists repeat exactly.
  std::sort(out.begin(), out.end(),
            [](const drc::v1::EpisodeSummary& a, const drc::v1::EpisodeSummary& b) {
              if (a.seed() != b.seed()) return a.seed() < b.seed();
              if (a.arm_id() != b.arm_id()) return a.arm_id() < b.arm_id();
              return a.start_ns() < b.start_ns();
            });
  return out;
}

absl::StatusOr<drc::v1::GetStatsResponse> ServerClient::GetStats(
    const drc::v1::EpisodeFilter& filter) {
  grpc::ClientContext context;
  Prepare(&context, 30.0);
  drc::v1::GetStatsRequest request;
  *request.mutable_filter() = filter;
  drc::v1::GetStatsResponse response;
  if (absl::Status status = FromGrpc(episodes_->GetStats(&context, request, &response), "GetStats");
      !status.ok()) {
    return status;
  }
  return response;
}

absl::StatusOr<drc::v1::GetEpisodeResponse> ServerClient::GetEpisode(const std::string& id) {
  grpc::ClientContext context;
  Prepare(&context, 30.0);
  drc::v1::GetEpisodeRequest request;
  request.set_episode_id(id);
  drc::v1::GetEpisodeResponse response;
  if (absl::Status status =
          FromGrpc(episodes_->GetEpisode(&context, request, &response), "GetEpisode");
      !status.ok()) {
    return status;
  }
  return response;
}

absl::StatusOr<drc::v1::TrainingJob> ServerClient::TriggerTraining(
    const drc::v1::TriggerTrainingRequest& request) {
  grpc::ClientContext context;
  Prepare(&context, 10.0);
  drc::v1::TrainingJob job;
  if (absl::Status status =
          FromGrpc(training_->TriggerTraining(&context, request, &job), "TriggerTraining");
      !status.ok()) {
    return status;
  }
  return job;
}

absl::StatusOr<drc::v1::TrainingJob> ServerClient::WaitForJob(
    const std::string& job_id, const std::function<void(const drc::v1::TrainingJob&)>& on_update) {
  grpc::ClientContext context;
  Prepare(&context, 3600.0);
  drc::v1::GetJobRequest request;
  request.set_job_id(job_id);
  auto reader = training_->WatchJob(&context, request);
  drc::v1::TrainingJob job;
  drc::v1::TrainingJob last;
  while (reader->Read(&job)) {
    last = job;
    if (on_update) on_update(job);
  }
  DRC_RETURN_IF_ERROR(FromGrpc(reader->Finish(), "WatchJob"));
  return last;
}

absl::StatusOr<drc::v1::ListPoliciesResponse> ServerClient::ListPolicies() {
  grpc::ClientContext context;
  Prepare(&context, 10.0);
  drc::v1::ListPoliciesResponse response;
  if (absl::Status status =
          FromGrpc(policies_->ListPolicies(&context, drc::v1::ListPoliciesRequest(), &response),
                   "ListPolicies");
      !status.ok()) {
    return status;
  }
  return response;
}

}  // namespace drc::experiment
