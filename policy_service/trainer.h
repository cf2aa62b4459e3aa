#ifndef DRC_POLICY_SERVICE_TRAINER_H_
#define DRC_POLICY_SERVICE_TRAINER_H_

// Training a learned policy from an in-memory dataset into an artifact. No torch in this header.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "policy_service/artifact.h"
#include "policy_service/batch_sampler.h"
#include "policy_service/dataset.h"

namespace drc::policy {

inline constexpr int kDefaultPretrainEpochs = 1500;
inline constexpr int kDefaultUpdateEpochs = 500;
// TrainingOptions::epochs value that picks the default for the job (pretrain or update).
inline constexpr int kDefaultEpochs = -1;

struct TrainingOptions {
  // "diffusion" or "mlp". A warm start keeps the parent's model and network shape.
  std::string model = "diffusion";
  // kDefaultEpochs = kDefaultPretrainEpochs from scratch, kDefaultUpdateEpochs warm-started.
  // 0 trains nothing: the artifact holds the initial (or the parent's) weights.
  int epochs = kDefaultEpochs;
  int batch_size = 256;
  // AdamW; the rate follows a cosine from this value down to 10 % of it over the run. A warm
  // start runs the same schedule again from this rate (docs/policy.md, "Warm start").
  double learning_rate = 1e-3;
  double weight_decay = 1e-6;
  uint64_t seed = 0;
  int prediction_horizon = 16;
  // How each batch mixes D_P and D_H when both have samples.
  BatchMixing mixing = BatchMixing::kEqual;
  // Network shape and observation history for training from scratch (its action_frame is
  // ignored: see action_frame below).
  ModelConfig model_config;
  // The frame the policy's targets are predicted in (ModelConfig::action_frame): "" = the
  // parent's, or kBaseFrame from scratch. A warm start cannot change it (INVALID_ARGUMENT).
  std::string action_frame;
  // torch intra-op threads for this job; 0 leaves torch's setting alone.
  int threads = 0;
  // Stored in the artifact's metadata.
  std::string version;
  std::string parent_version;
  std::string task;
  std::string job_id;
};

struct TrainingProgress {
  int epoch = 0;  // epochs finished, 1-based
  int total_epochs = 0;
  double loss = 0.0;  // mean loss of that epoch
  double eta_s = 0.0;
};

using ProgressCallback = std::function<void(const TrainingProgress&)>;

struct TrainingResult {
  std::string artifact;
  ArtifactMetadata metadata;
};

// Trains a policy on the executed actions of `dataset` (D_P and D_H mixed in each batch as
// options.mixing says) and returns the encoded artifact. `parent_artifact` (empty = none)
// warm-starts from a stored policy, whose version must match options.parent_version when that is
// set. `progress` (may be empty) is called on the calling thread after every epoch. `cancel`
// (may be null) is read before every batch; once it is true training stops and CANCELLED is
// returned with nothing produced.
//
// Deterministic for a seed: same dataset, options and parent give the same weights and loss
// curve (only the metadata's train_seconds differs).
// Errors: FAILED_PRECONDITION for a dataset without steps, INVALID_ARGUMENT for bad options or
// data (non-finite, inconsistent feature counts), INVALID_ARGUMENT/DATA_LOSS for a parent that
// cannot be read or does not fit, CANCELLED. Runs one job at a time per process (torch's thread
// pool and generator are global): callers serialise.
absl::StatusOr<TrainingResult> TrainPolicy(const Dataset& dataset, const TrainingOptions& options,
                                           std::string_view parent_artifact,
                                           const ProgressCallback& progress,
                                           const std::atomic<bool>* cancel);

// Makes the process's thread pools suit a torch job on a few cores: when OMP_WAIT_POLICY or
// OPENBLAS_NUM_THREADS is unset, sets OMP_WAIT_POLICY=PASSIVE (idle OpenMP workers sleep instead
// of spinning, which costs many-fold on a shared machine) and OPENBLAS_NUM_THREADS=1, and
// re-executes /proc/self/exe with the same argv, because both libraries read them when loaded,
// before main runs. Returns (with nothing changed) when both are set or the exec fails. Call it
// first thing in main.
void ExecWithThreadEnvironment(char** argv);

// Number of trainable parameters of the network a spec and config describe.
int64_t ParameterCount(const PolicySpec& spec, const ModelConfig& config);

// Sets torch's intra-op thread count and, when OpenBLAS provides BLAS, OpenBLAS's own pool to one
// thread so the two pools do not oversubscribe the cores. No-op for threads <= 0.
void SetTorchThreads(int threads);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_TRAINER_H_
