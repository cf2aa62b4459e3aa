#ifndef DRC_CLIENT_SERVER_CLIENT_H_
#define DRC_CLIENT_SERVER_CLIENT_H_

// The one client of drc-server's API (Operator, Episodes, Training and Policies services), used
// by drc-console, drc-experiment and the end-to-end tests: the connection (address checks, TLS,
// reconnect backoff, message size), the auth metadata, the deadlines and typed calls.
//
// Every call carries "authorization: Bearer TOKEN" metadata. Every unary call has a deadline
// (ConnectionOptions::deadline_s); errors come back as absl::Status with gRPC's code (the codes
// map one to one) and the server's message.
//
// Thread-safety: a ServerClient may be used from several threads at once (gRPC stubs are).

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/operator.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/training.grpc.pb.h"

namespace drc::client {

struct ConnectionOptions {
  // drc-server's address, host:port.
  std::string server = "127.0.0.1:7700";
  std::string token;
  // PEM CA certificate of the server; empty = plaintext.
  std::string tls_ca_file;
  // This client's certificate and key, for a server that requires client certificates
  // (drc-server --tls-client-ca).
  std::string tls_cert_file;
  std::string tls_key_file;
  // Deadline of every unary call.
  double deadline_s = 10.0;
};

// How a streaming call is bounded and stopped from outside it.
struct StreamControl {
  // Deadline of the whole stream in seconds; 0: none.
  double timeout_s = 0.0;
  // Called with the call's context once it starts and with nullptr once it has ended, so that
  // another thread may TryCancel() it in between (drc-policy stops a cancelled job's fetch
  // this way). May be empty.
  std::function<void(grpc::ClientContext*)> on_context;
};

// Whether a training job has finished (succeeded, failed or was cancelled).
bool JobFinished(v1::JobState state);

// gRPC's status as an absl::Status (same code, same message).
absl::Status FromGrpc(const grpc::Status& status);

// "UNAVAILABLE: failed to connect ..." — how a person is shown an error.
std::string DescribeError(const absl::Status& status);

class ServerClient {
 public:
  // INVALID_ARGUMENT for an empty address, NOT_FOUND when the CA file cannot be read. Does not
  // connect yet (the first call does).
  static absl::StatusOr<std::unique_ptr<ServerClient>> Create(const ConnectionOptions& options);

  // A context with the token and the unary deadline.
  std::unique_ptr<grpc::ClientContext> UnaryContext() const;
  // A context with the token and no deadline (for long streams).
  std::unique_ptr<grpc::ClientContext> StreamContext() const;

  // Operator.
  absl::StatusOr<v1::ListArmsResponse> ListArms() const;
  absl::StatusOr<v1::ArmParameters> SetArmParameters(const v1::ArmParameters& parameters) const;
  absl::Status CommandArm(const v1::CommandArmRequest& request) const;

  // Episodes. ListEpisodes follows next_page_token until `limit` rows (0 = all of them).
  absl::StatusOr<std::vector<v1::EpisodeSummary>> ListEpisodes(const v1::EpisodeFilter& filter,
                                                               size_t limit) const;
  absl::StatusOr<v1::GetEpisodeResponse> GetEpisode(const std::string& episode_id,
                                                    bool include_images) const;
  absl::StatusOr<v1::GetStatsResponse> GetStats(const v1::EpisodeFilter& filter) const;
  // An operator's outcome mark ("success", "partial", "failure"; "" clears it).
  absl::StatusOr<v1::EpisodeSummary> MarkEpisode(const std::string& episode_id,
                                                 const std::string& outcome) const;

  // Training. WatchJob calls `on_update` for every state the server streams until the job has
  // finished or `timeout_s` (0 = none) has passed (DEADLINE_EXCEEDED then).
  absl::StatusOr<v1::TrainingJob> TriggerTraining(const v1::TriggerTrainingRequest& request) const;
  absl::StatusOr<v1::TrainingJob> GetJob(const std::string& job_id) const;
  absl::StatusOr<v1::ListJobsResponse> ListJobs(const v1::ListJobsRequest& request) const;
  absl::StatusOr<v1::TrainingJob> WatchJob(
      const std::string& job_id, double timeout_s,
      const std::function<void(const v1::TrainingJob&)>& on_update) const;

  // Policies.
  absl::StatusOr<v1::ListPoliciesResponse> ListPolicies(const std::string& task) const;
  absl::StatusOr<v1::DeployResponse> Deploy(const v1::DeployRequest& request) const;
  absl::StatusOr<v1::DeployResponse> Rollback(const v1::RollbackRequest& request) const;
  // Sends `artifact` (a complete policy artifact) in limits::kArtifactChunkBytes pieces, its size
  // declared in the first; the deadline grows by a second per MiB.
  absl::StatusOr<v1::PolicyInfo> ImportPolicy(std::string_view artifact,
                                              const std::string& source) const;
  // Streams the steps of `request`'s episodes to `on_batch` in (episode, step) order; stops at
  // the first error `on_batch` returns (and returns it) or the stream's own error.
  absl::Status ReadSteps(const v1::ReadStepsRequest& request,
                         const std::function<absl::Status(const v1::StepBatch&)>& on_batch,
                         const StreamControl& control = {}) const;
  // The artifact bytes of a stored policy version, checked: the chunks follow each other, the
  // last one arrived and the bytes have the sha256 the server gives (DATA_LOSS otherwise).
  absl::StatusOr<std::string> GetPolicyArtifact(const std::string& version,
                                                const StreamControl& control = {}) const;

  v1::Operator::Stub& operator_stub() const { return *operator_; }
  const ConnectionOptions& options() const { return options_; }

 private:
  ServerClient(ConnectionOptions options, std::shared_ptr<grpc::Channel> channel);
  std::unique_ptr<grpc::ClientContext> ControlledStreamContext(const StreamControl& control) const;
  // One unary call of `stub`'s `method` with UnaryContext(): the response, or the call's status.
  template <typename Response, typename Stub, typename Request>
  absl::StatusOr<Response> Unary(Stub& stub,
                                 grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                              Response*),
                                 const Request& request) const {
    Response response;
    std::unique_ptr<grpc::ClientContext> context = UnaryContext();
    grpc::Status status = (stub.*method)(context.get(), request, &response);
    if (!status.ok()) return FromGrpc(status);
    return response;
  }
  // Reads `reader` to its end into `on_message`, stopping (and cancelling the call) at the
  // first error it returns; tells control.on_context about `context`.
  template <typename Message>
  absl::Status ReadStream(grpc::ClientContext& context,
                          std::unique_ptr<grpc::ClientReader<Message>> reader,
                          const StreamControl& control,
                          const std::function<absl::Status(const Message&)>& on_message) const;

  ConnectionOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Operator::Stub> operator_;
  std::unique_ptr<v1::Episodes::Stub> episodes_;
  std::unique_ptr<v1::Training::Stub> training_;
  std::unique_ptr<v1::Policies::Stub> policies_;
};

}  // namespace drc::client

#endif  // DRC_CLIENT_SERVER_CLIENT_H_
