#ifndef DRC_SERVER_TRAINING_H_
#define DRC_SERVER_TRAINING_H_

// Training jobs: manual and automatic triggers, a worker that runs one job at a time by calling
// the Trainer service of drc-policy, and storing (and optionally deploying) the result.
//
// Job life: QUEUED -> RUNNING -> SUCCEEDED | FAILED | CANCELLED. The automatic trigger queues a
// job (deploy_on_success set) each time `retrain_every` more corrected episodes of a task have
// ended since the last automatic job of that task. Jobs that were queued or running when the
// server stopped are marked FAILED ("server restarted") on the next start.
//
// Thread-safety: every public method is thread-safe. Trigger reads the database through the
// Store it is given (a reader-pool connection); nothing here blocks a gRPC reaction.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "drc/v1/trainer.grpc.pb.h"
#include "drc/v1/training.pb.h"
#include "grpcpp/grpcpp.h"
#include "server/auto_retraining.h"
#include "server/hub.h"
#include "server/metrics.h"
#include "storage/store.h"
#include "storage/writer.h"

namespace drc::server {

struct TrainingOptions {
  // host:port of drc-policy's Trainer service; empty = none (triggers fail FAILED_PRECONDITION).
  std::string trainer_address;
  // Credentials for that channel; null = insecure (loopback tests).
  std::shared_ptr<grpc::ChannelCredentials> trainer_credentials;
  // Sent as "authorization: Bearer TOKEN" to the trainer; empty = none.
  std::string trainer_token;
  // Corrected episodes per automatic retraining; 0 turns the automatic trigger off.
  int retrain_every = 10;
  // What an automatic job trains (drc-server --retrain-*).
  AutoRetraining retraining;
};

class TrainingManager {
 public:
  using Clock = std::function<int64_t()>;
  TrainingManager(TrainingOptions options, storage::Writer* writer,
                  std::unique_ptr<storage::Store> worker_store, Hub* hub, Metrics* metrics,
                  Clock clock);
  ~TrainingManager();

  // Loads the jobs and marks interrupted ones failed; then starts the worker thread.
  absl::Status Start();
  // Cancels the running job and joins the worker.
  void Stop();

  bool has_trainer() const { return !options_.trainer_address.empty(); }

  // Validates and queues a job. FAILED_PRECONDITION without a trainer or with an empty dataset,
  // NOT_FOUND for an unknown base version, INVALID_ARGUMENT for a bad request.
  absl::StatusOr<v1::TrainingJob> Trigger(const v1::TriggerTrainingRequest& request,
                                          const std::string& trigger, storage::Store& store);
  absl::StatusOr<v1::TrainingJob> Get(const std::string& job_id);
  // Newest first.
  std::vector<v1::TrainingJob> List(v1::JobState state, uint32_t limit);
  // FAILED_PRECONDITION when the job has finished, NOT_FOUND when unknown.
  absl::StatusOr<v1::TrainingJob> Cancel(const std::string& job_id);

  // Calls `on_change` with the job now and after every change (under the manager's lock: it
  // must only queue). Returns 0 and calls nothing for an unknown job.
  uint64_t Watch(const std::string& job_id, std::function<void(const v1::TrainingJob&)> on_change);
  void Unwatch(uint64_t watch_id);

  // Called (from the store writer's thread) when a corrected episode of `task` has ended.
  void OnCorrectedEpisodeEnded(const std::string& task);

  // Stores a policy trained elsewhere (Policies.ImportPolicy) under the next free version, one
  // no training job has taken, with the artifact re-encoded to carry that version. `store` is a
  // reader connection; blocks until the write commits. DATA_LOSS or INVALID_ARGUMENT when the
  // artifact does not decode, INVALID_ARGUMENT when it already names a version or no task.
  absl::StatusOr<storage::PolicyRow> StoreImported(std::string_view artifact,
                                                   const std::string& source,
                                                   storage::Store& store);

 private:
  struct Event {
    std::string run_job_id;    // run this job
    std::string episode_task;  // or: a corrected episode of this task ended
  };
  void Loop();
  void RunJob(const std::string& job_id);
  void AutoTrigger(const std::string& task);
  // The job an automatic trigger queues for `task`: the --retrain-* options applied, its parent
  // read from `store`.
  absl::StatusOr<v1::TriggerTrainingRequest> AutoRequest(const std::string& task,
                                                         storage::Store& store) const;
  // Records the job (memory, watchers, store). Caller holds mu_.
  void UpdateLocked(const v1::TrainingJob& job, bool persist) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // "v<n>" above every stored version and every one handed out before. Caller holds mu_.
  absl::StatusOr<std::string> ReserveVersionLocked(storage::Store& store)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void PublishJobCountsLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const TrainingOptions options_;
  storage::Writer* const writer_;
  std::unique_ptr<storage::Store> store_;  // the worker's connection
  Hub* const hub_;
  Metrics* const metrics_;
  const Clock clock_;
  std::unique_ptr<v1::Trainer::Stub> stub_;

  absl::Mutex mu_;
  absl::CondVar wake_;
  std::deque<Event> events_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::map<std::string, v1::TrainingJob> jobs_ ABSL_GUARDED_BY(mu_);
  uint64_t next_job_number_ ABSL_GUARDED_BY(mu_) = 1;
  // The highest version number ReserveVersionLocked has handed out.
  int reserved_version_number_ ABSL_GUARDED_BY(mu_) = 0;
  struct Watcher {
    std::string job_id;
    std::function<void(const v1::TrainingJob&)> on_change;
  };
  std::map<uint64_t, Watcher> watchers_ ABSL_GUARDED_BY(mu_);
  uint64_t next_watch_id_ ABSL_GUARDED_BY(mu_) = 1;
  std::string running_job_ ABSL_GUARDED_BY(mu_);
  grpc::ClientContext* running_context_ ABSL_GUARDED_BY(mu_) = nullptr;
  bool cancel_running_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_TRAINING_H_
