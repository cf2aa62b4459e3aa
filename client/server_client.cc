#include "client/server_client.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "common/sha256.h"
#include "core/status_macros.h"
#include "proto/address.h"
#include "proto/limits.h"
#include "proto/tls.h"

namespace drc::client {
namespace {

constexpr int kMaxMessageBytes = 64 * 1024 * 1024;

std::chrono::system_clock::time_point DeadlineAfter(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

}  // namespace

bool JobFinished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

absl::Status FromGrpc(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

std::string DescribeError(const absl::Status& status) {
  return absl::StrCat(absl::StatusCodeToString(status.code()), ": ", status.message());
}

absl::StatusOr<std::unique_ptr<ServerClient>> ServerClient::Create(
    const ConnectionOptions& options) {
  if (options.server.empty()) return absl::InvalidArgumentError("--server is empty");
  if (absl::Status s = address::CheckHostPort(options.server, address::Use::kDial); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--server: ", s.message()));
  }
  if (!(options.deadline_s > 0.0)) return absl::InvalidArgumentError("the deadline must be > 0");
  DRC_ASSIGN_OR_RETURN(
      std::shared_ptr<grpc::ChannelCredentials> credentials,
      tls::ClientCredentials(
          {.ca = options.tls_ca_file, .cert = options.tls_cert_file, .key = options.tls_key_file}));
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  // Reconnect quickly after a server restart: the operator is waiting.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(options.server, credentials, args);
  return std::unique_ptr<ServerClient>(new ServerClient(options, std::move(channel)));
}

ServerClient::ServerClient(ConnectionOptions options, std::shared_ptr<grpc::Channel> channel)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      operator_(v1::Operator::NewStub(channel_)),
      episodes_(v1::Episodes::NewStub(channel_)),
      training_(v1::Training::NewStub(channel_)),
      policies_(v1::Policies::NewStub(channel_)) {}

std::unique_ptr<grpc::ClientContext> ServerClient::StreamContext() const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->AddMetadata("authorization", "Bearer " + options_.token);
  return context;
}

std::unique_ptr<grpc::ClientContext> ServerClient::UnaryContext() const {
  std::unique_ptr<grpc::ClientContext> context = StreamContext();
  context->set_deadline(DeadlineAfter(options_.deadline_s));
  return context;
}

absl::StatusOr<v1::ListArmsResponse> ServerClient::ListArms() const {
  return Unary<v1::ListArmsResponse>(*operator_, &v1::Operator::Stub::ListArms,
                                     v1::ListArmsRequest());
}

absl::StatusOr<v1::ArmParameters> ServerClient::SetArmParameters(
    const v1::ArmParameters& parameters) const {
  return Unary<v1::ArmParameters>(*operator_, &v1::Operator::Stub::SetArmParameters, parameters);
}

absl::Status ServerClient::CommandArm(const v1::CommandArmRequest& request) const {
  return Unary<v1::CommandArmResponse>(*operator_, &v1::Operator::Stub::CommandArm, request)
      .status();
}

absl::StatusOr<std::vector<v1::EpisodeSummary>> ServerClient::ListEpisodes(
    const v1::EpisodeFilter& filter, size_t limit) const {
  std::vector<v1::EpisodeSummary> rows;
  v1::ListEpisodesRequest request;
  *request.mutable_filter() = filter;
  while (true) {
    const size_t wanted = limit == 0 ? 1000 : std::min<size_t>(1000, limit - rows.size());
    request.mutable_page()->set_page_size(static_cast<uint32_t>(wanted));
    DRC_ASSIGN_OR_RETURN(
        v1::ListEpisodesResponse response,
        Unary<v1::ListEpisodesResponse>(*episodes_, &v1::Episodes::Stub::ListEpisodes, request));
    for (v1::EpisodeSummary& row : *response.mutable_episodes()) {
      rows.push_back(std::move(row));
      if (limit != 0 && rows.size() >= limit) return rows;
    }
    if (response.next_page_token().empty() || response.episodes_size() == 0) return rows;
    request.mutable_page()->set_page_token(response.next_page_token());
  }
}

absl::StatusOr<v1::GetEpisodeResponse> ServerClient::GetEpisode(const std::string& episode_id,
                                                                bool include_images) const {
  v1::GetEpisodeRequest request;
  request.set_episode_id(episode_id);
  request.set_include_images(include_images);
  return Unary<v1::GetEpisodeResponse>(*episodes_, &v1::Episodes::Stub::GetEpisode, request);
}

absl::StatusOr<v1::EpisodeSummary> ServerClient::MarkEpisode(const std::string& episode_id,
                                                             const std::string& outcome) const {
  v1::MarkEpisodeRequest request;
  request.set_episode_id(episode_id);
  request.set_outcome(outcome);
  return Unary<v1::EpisodeSummary>(*episodes_, &v1::Episodes::Stub::MarkEpisode, request);
}

absl::StatusOr<v1::GetStatsResponse> ServerClient::GetStats(const v1::EpisodeFilter& filter) const {
  v1::GetStatsRequest request;
  *request.mutable_filter() = filter;
  return Unary<v1::GetStatsResponse>(*episodes_, &v1::Episodes::Stub::GetStats, request);
}

absl::StatusOr<v1::TrainingJob> ServerClient::TriggerTraining(
    const v1::TriggerTrainingRequest& request) const {
  return Unary<v1::TrainingJob>(*training_, &v1::Training::Stub::TriggerTraining, request);
}

absl::StatusOr<v1::TrainingJob> ServerClient::GetJob(const std::string& job_id) const {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  return Unary<v1::TrainingJob>(*training_, &v1::Training::Stub::GetJob, request);
}

absl::StatusOr<v1::ListJobsResponse> ServerClient::ListJobs(
    const v1::ListJobsRequest& request) const {
  return Unary<v1::ListJobsResponse>(*training_, &v1::Training::Stub::ListJobs, request);
}

absl::StatusOr<v1::TrainingJob> ServerClient::WatchJob(
    const std::string& job_id, double timeout_s,
    const std::function<void(const v1::TrainingJob&)>& on_update) const {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  std::unique_ptr<grpc::ClientContext> context =
      ControlledStreamContext({.timeout_s = timeout_s, .on_context = nullptr});
  std::unique_ptr<grpc::ClientReader<v1::TrainingJob>> reader =
      training_->WatchJob(context.get(), request);
  v1::TrainingJob job;
  bool seen = false;
  while (reader->Read(&job)) {
    seen = true;
    if (on_update) on_update(job);
    if (JobFinished(job.state())) {
      context->TryCancel();
      break;
    }
  }
  grpc::Status status = reader->Finish();
  if (seen && JobFinished(job.state())) return job;
  if (!status.ok()) return FromGrpc(status);
  if (!seen) return absl::UnavailableError("the server closed the watch without any job state");
  return job;
}

absl::StatusOr<v1::ListPoliciesResponse> ServerClient::ListPolicies(const std::string& task) const {
  v1::ListPoliciesRequest request;
  request.set_task(task);
  return Unary<v1::ListPoliciesResponse>(*policies_, &v1::Policies::Stub::ListPolicies, request);
}

absl::StatusOr<v1::DeployResponse> ServerClient::Deploy(const v1::DeployRequest& request) const {
  return Unary<v1::DeployResponse>(*policies_, &v1::Policies::Stub::Deploy, request);
}

absl::StatusOr<v1::DeployResponse> ServerClient::Rollback(
    const v1::RollbackRequest& request) const {
  return Unary<v1::DeployResponse>(*policies_, &v1::Policies::Stub::Rollback, request);
}

absl::StatusOr<v1::PolicyInfo> ServerClient::ImportPolicy(std::string_view artifact,
                                                          const std::string& source) const {
  std::unique_ptr<grpc::ClientContext> context = StreamContext();
  context->set_deadline(
      DeadlineAfter(options_.deadline_s + static_cast<double>(artifact.size()) / (1 << 20)));
  v1::PolicyInfo info;
  std::unique_ptr<grpc::ClientWriter<v1::ImportPolicyRequest>> writer =
      policies_->ImportPolicy(context.get(), &info);
  v1::ImportPolicyRequest piece;
  piece.set_source(source);
  piece.set_total_bytes(artifact.size());
  size_t offset = 0;
  do {
    const size_t n = std::min(limits::kArtifactChunkBytes, artifact.size() - offset);
    piece.set_artifact(std::string(artifact.substr(offset, n)));
    offset += n;
    // A failed write means the server has ended the call; Finish says why.
    if (!writer->Write(piece)) break;
    piece.clear_source();
    piece.clear_total_bytes();
  } while (offset < artifact.size());
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) return FromGrpc(status);
  return info;
}

std::unique_ptr<grpc::ClientContext> ServerClient::ControlledStreamContext(
    const StreamControl& control) const {
  std::unique_ptr<grpc::ClientContext> context = StreamContext();
  if (control.timeout_s > 0.0) context->set_deadline(DeadlineAfter(control.timeout_s));
  return context;
}

template <typename Message>
absl::Status ServerClient::ReadStream(
    grpc::ClientContext& context, std::unique_ptr<grpc::ClientReader<Message>> reader,
    const StreamControl& control,
    const std::function<absl::Status(const Message&)>& on_message) const {
  if (control.on_context) control.on_context(&context);
  Message message;
  absl::Status handled = absl::OkStatus();
  while (handled.ok() && reader->Read(&message)) handled = on_message(message);
  if (!handled.ok()) context.TryCancel();
  const grpc::Status finished = reader->Finish();
  if (control.on_context) control.on_context(nullptr);
  return handled.ok() ? FromGrpc(finished) : handled;
}

absl::Status ServerClient::ReadSteps(
    const v1::ReadStepsRequest& request,
    const std::function<absl::Status(const v1::StepBatch&)>& on_batch,
    const StreamControl& control) const {
  std::unique_ptr<grpc::ClientContext> context = ControlledStreamContext(control);
  return ReadStream<v1::StepBatch>(*context, episodes_->ReadSteps(context.get(), request), control,
                                   on_batch);
}

absl::StatusOr<std::string> ServerClient::GetPolicyArtifact(const std::string& version,
                                                            const StreamControl& control) const {
  v1::GetPolicyArtifactRequest request;
  request.set_version(version);
  std::unique_ptr<grpc::ClientContext> context = ControlledStreamContext(control);
  std::string bytes;
  std::string expected_sha;
  bool saw_last = false;
  absl::Status read = ReadStream<v1::ArtifactChunk>(
      *context, policies_->GetPolicyArtifact(context.get(), request), control,
      [&](const v1::ArtifactChunk& chunk) {
        if (chunk.offset() != bytes.size()) {
          return absl::DataLossError(absl::StrCat("artifact chunk at offset ", chunk.offset(),
                                                  ", expected ", bytes.size()));
        }
        bytes.append(chunk.data());
        if (!chunk.sha256_hex().empty()) expected_sha = chunk.sha256_hex();
        if (chunk.last()) saw_last = true;
        return absl::OkStatus();
      });
  if (!read.ok()) return read;
  if (!saw_last) return absl::DataLossError("the artifact stream ended without its last chunk");
  if (!expected_sha.empty() && common::Sha256Hex(bytes) != expected_sha) {
    return absl::DataLossError("the artifact's sha256 does not match the server's");
  }
  return bytes;
}

}  // namespace drc::client
