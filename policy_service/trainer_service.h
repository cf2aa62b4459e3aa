#ifndef DRC_POLICY_SERVICE_TRAINER_SERVICE_H_
#define DRC_POLICY_SERVICE_TRAINER_SERVICE_H_

// The Trainer gRPC service of drc-policy (proto/drc/v1/trainer.proto): a thin adapter that pulls
// a job's episodes and parent artifact from drc-server, runs TrainPolicy and streams progress and
// the artifact back.

#include <grpcpp/security/credentials.h>
#include <grpcpp/security/server_credentials.h>

#include <atomic>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/server_client.h"
#include "drc/v1/arm_link.pb.h"
#include "drc/v1/trainer.grpc.pb.h"
#include "policy_service/dataset.h"
#include "policy_service/trainer.h"

namespace drc::policy {

struct TrainerServiceOptions {
  // drc-server, where the steps and parent artifacts come from: its address, this trainer's
  // `trainer` role token and the TLS files (the server's CA; this trainer's certificate and key
  // under mutual TLS).
  client::ConnectionOptions server;
  // The token a caller of Train must present ("authorization: Bearer TOKEN", drc-server's
  // --trainer-token); empty = any caller (loopback tests only: drc-policy's main requires it).
  std::string accept_token;
  // torch intra-op threads per job. One: on a 2-core machine the networks (diffusion 151k
  // parameters, batch 256) are too small for intra-op parallelism to pay; policy_bench measured
  // 4.6-6.0 ms per diffusion batch with one thread against 7.0-9.1 ms with two (issue 17).
  int threads = 1;
  // Deadline for pulling one job's steps or parent artifact.
  int fetch_timeout_s = 600;
  // Largest artifact chunk streamed back.
  size_t chunk_bytes = 1 << 20;
};

// Converts one recorded step; INVALID_ARGUMENT for too many features, a non-finite value or a
// quaternion whose norm is far from 1.
absl::StatusOr<TrainingStep> StepFromRecord(const v1::StepRecord& record);

// Thread-safety: Train may be called from any gRPC thread. One job trains at a time (torch's
// thread pool and generator are process-wide); a Train call arriving while another job runs is
// answered RESOURCE_EXHAUSTED at once. Cancelling a call (or the client going away) stops its
// training within one batch (milliseconds) and sends nothing more.
class TrainerService final : public v1::Trainer::Service {
 public:
  // `server`: the client of drc-server made from options.server.
  TrainerService(TrainerServiceOptions options, std::unique_ptr<client::ServerClient> server);

  grpc::Status Train(grpc::ServerContext* context, const v1::TrainRequest* request,
                     grpc::ServerWriter<v1::TrainUpdate>* writer) override;

 private:
  TrainerServiceOptions options_;
  std::unique_ptr<client::ServerClient> server_;
  // One job at a time: a second Train call is refused (RESOURCE_EXHAUSTED), not queued.
  std::atomic<bool> job_running_{false};
};

struct TrainerServerOptions {
  // host:port to serve on; port 0 picks a free one (see RunTrainerServer).
  std::string listen_address = "127.0.0.1:7701";
  // Credentials the Trainer port serves with (TLS, mutual TLS with a client CA); null =
  // plaintext.
  std::shared_ptr<grpc::ServerCredentials> listen_credentials;
  TrainerServiceOptions service;
};

// Serves the Trainer until SIGINT or SIGTERM, then cancels running jobs and returns. Prints
// "drc-policy listening on HOST:PORT" on stdout (flushed) once the port is bound, so whoever
// started it with port 0 learns the port. UNAVAILABLE when the address cannot be bound. Call it
// from main before any other thread starts (it blocks the two signals process-wide).
absl::Status RunTrainerServer(const TrainerServerOptions& options);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_TRAINER_SERVICE_H_
