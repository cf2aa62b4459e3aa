#ifndef DRC_SERVER_QUERY_SERVICES_H_
#define DRC_SERVER_QUERY_SERVICES_H_

// drc.v1.Episodes, drc.v1.Policies and drc.v1.Training (callback API). Database work runs on
// the reader pool; the handlers themselves only validate, authorise and hand off.

#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/training.grpc.pb.h"
#include "server/service_deps.h"

namespace drc::server {

class EpisodesService final : public v1::Episodes::CallbackService {
 public:
  explicit EpisodesService(ServiceDeps deps) : deps_(std::move(deps)) {}
  grpc::ServerUnaryReactor* ListEpisodes(grpc::CallbackServerContext* context,
                                         const v1::ListEpisodesRequest* request,
                                         v1::ListEpisodesResponse* response) override;
  grpc::ServerUnaryReactor* GetEpisode(grpc::CallbackServerContext* context,
                                       const v1::GetEpisodeRequest* request,
                                       v1::GetEpisodeResponse* response) override;
  grpc::ServerUnaryReactor* GetStats(grpc::CallbackServerContext* context,
                                     const v1::GetStatsRequest* request,
                                     v1::GetStatsResponse* response) override;
  grpc::ServerWriteReactor<v1::StepBatch>* ReadSteps(grpc::CallbackServerContext* context,
                                                     const v1::ReadStepsRequest* request) override;
  grpc::ServerUnaryReactor* MarkEpisode(grpc::CallbackServerContext* context,
                                        const v1::MarkEpisodeRequest* request,
                                        v1::EpisodeSummary* response) override;

 private:
  ServiceDeps deps_;
};

class PoliciesService final : public v1::Policies::CallbackService {
 public:
  explicit PoliciesService(ServiceDeps deps) : deps_(std::move(deps)) {}
  grpc::ServerUnaryReactor* ListPolicies(grpc::CallbackServerContext* context,
                                         const v1::ListPoliciesRequest* request,
                                         v1::ListPoliciesResponse* response) override;
  grpc::ServerUnaryReactor* Deploy(grpc::CallbackServerContext* context,
                                   const v1::DeployRequest* request,
                                   v1::DeployResponse* response) override;
  grpc::ServerUnaryReactor* Rollback(grpc::CallbackServerContext* context,
                                     const v1::RollbackRequest* request,
                                     v1::DeployResponse* response) override;
  grpc::ServerWriteReactor<v1::ArtifactChunk>* GetPolicyArtifact(
      grpc::CallbackServerContext* context, const v1::GetPolicyArtifactRequest* request) override;
  grpc::ServerReadReactor<v1::ImportPolicyRequest>* ImportPolicy(
      grpc::CallbackServerContext* context, v1::PolicyInfo* response) override;

 private:
  ServiceDeps deps_;
};

class TrainingService final : public v1::Training::CallbackService {
 public:
  explicit TrainingService(ServiceDeps deps) : deps_(std::move(deps)) {}
  grpc::ServerUnaryReactor* TriggerTraining(grpc::CallbackServerContext* context,
                                            const v1::TriggerTrainingRequest* request,
                                            v1::TrainingJob* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* context,
                                   const v1::GetJobRequest* request,
                                   v1::TrainingJob* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* context,
                                     const v1::ListJobsRequest* request,
                                     v1::ListJobsResponse* response) override;
  grpc::ServerWriteReactor<v1::TrainingJob>* WatchJob(grpc::CallbackServerContext* context,
                                                      const v1::GetJobRequest* request) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* context,
                                      const v1::GetJobRequest* request,
                                      v1::TrainingJob* response) override;

 private:
  ServiceDeps deps_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_QUERY_SERVICES_H_
