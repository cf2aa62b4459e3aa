#ifndef DRC_EXPERIMENT_SERVER_CLIENT_H_
#define DRC_EXPERIMENT_SERVER_CLIENT_H_

// The experiment's gRPC client of drc-server: the handful of calls the protocol makes, each with
// a deadline and its errors as absl::Status.

#include <grpcpp/security/credentials.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/operator.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/training.grpc.pb.h"

namespace drc::experiment {

// Thread-safety: safe to use from several threads at once (gRPC stubs are).
class ServerClient {
 public:
  // `credentials` null = plaintext.
  ServerClient(const std::string& address, std::string token,
               std::shared_ptr<grpc::ChannelCredentials> credentials = nullptr);

  absl::StatusOr<std::vector<drc::v1::ArmState>> ListArms();
  absl::Status CommandArm(const std::string& arm_id, const drc::v1::EpisodeCommand& command);
  // Every episode matching the filter (all pages).
  absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> ListEpisodes(
      const drc::v1::EpisodeFilter& filter);
  absl::StatusOr<drc::v1::GetStatsResponse> GetStats(const drc::v1::EpisodeFilter& filter);
  absl::StatusOr<drc::v1::GetEpisodeResponse> GetEpisode(const std::string& episode_id);
  absl::StatusOr<drc::v1::TrainingJob> TriggerTraining(
      const drc::v1::TriggerTrainingRequest& request);
  // Follows the job until it is finished; calls on_update for every state it sees.
  absl::StatusOr<drc::v1::TrainingJob> WaitForJob(
      const std::string& job_id, const std::function<void(const drc::v1::TrainingJob&)>& on_update);
  absl::StatusOr<drc::v1::ListPoliciesResponse> ListPolicies();

 private:
  void Prepare(grpc::ClientContext* context, double deadline_s) const;

  std::string token_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<drc::v1::Operator::Stub> operator_;
  std::unique_ptr<drc::v1::Episodes::Stub> episodes_;
  std::unique_ptr<drc::v1::Training::Stub> training_;
  std::unique_ptr<drc::v1::Policies::Stub> policies_;
};

}  // namespace drc::experiment

#endif  // DRC_EXPERIMENT_SERVER_CLIENT_H_
