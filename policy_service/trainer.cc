#include "policy_service/trainer.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>

#include "absl/strings/str_cat.h"
#include "common/log.h"
#include "common/sha256.h"
#include "core/status_macros.h"
#include "policy_service/batch_sampler.h"
#include "policy_service/models.h"
#include "spdlog/spdlog.h"

namespace drc::policy {
namespace {

std::shared_ptr<spdlog::logger> Logger() { return common::ComponentLogger("policy"); }

absl::Status ValidateOptions(const TrainingOptions& o) {
  if (o.model != "diffusion" && o.model != "mlp") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown model \"", o.model, "\" (diffusion or mlp)"));
  }
  if (o.epochs < kDefaultEpochs || o.batch_size < 1 || !(o.learning_rate > 0.0) ||
      o.weight_decay < 0.0 || o.prediction_horizon < 1 ||
      o.prediction_horizon > core::kMaxPredictionHorizon || o.threads < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "training options out of range: epochs ", o.epochs, ", batch ", o.batch_size, ", lr ",
        o.learning_rate, ", horizon ", o.prediction_horizon, ", threads ", o.threads));
  }
  const ModelConfig& c = o.model_config;
  if (c.history < 1 || c.history > 2 || c.history_lag < 1 || c.hidden_dim < 1 || c.blocks < 1 ||
      c.condition_dim < 1 || c.train_timesteps < 1 || c.inference_steps < 1 ||
      c.inference_steps > c.train_timesteps ||
      (c.prediction != "epsilon" && c.prediction != "sample") || !(c.ema_max_decay >= 0.0) ||
      c.ema_max_decay >= 1.0) {
    return absl::InvalidArgumentError("model_config out of range");
  }
  if (!o.action_frame.empty() && !IsActionFrame(o.action_frame)) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown action frame \"", o.action_frame, "\" (base or gripper)"));
  }
  return absl::OkStatus();
}

// Min and max of each frame dimension over every step of the dataset, and of each action
// dimension over every action of the chunk cut at every step (in the layout's frame; in the
// base frame that is every step's executed action).
Normalization ComputeNormalization(const Dataset& dataset, const SampleLayout& layout) {
  const int feature_count = layout.feature_count;
  const int frame_dim = FrameDim(feature_count);
  Normalization n;
  n.observation_min.assign(frame_dim, std::numeric_limits<float>::infinity());
  n.observation_max.assign(frame_dim, -std::numeric_limits<float>::infinity());
  n.action_min.assign(kActionDim, std::numeric_limits<float>::infinity());
  n.action_max.assign(kActionDim, -std::numeric_limits<float>::infinity());
  std::vector<float> frame(frame_dim);
  std::array<float, kActionDim> action{};
  for (const auto* pool : {&dataset.demos, &dataset.corrected}) {
    for (const TrainingEpisode& episode : *pool) {
      const int64_t steps = static_cast<int64_t>(episode.steps.size());
      for (int64_t t = 0; t < steps; ++t) {
        ObservationToVector(episode.steps[t].observation, feature_count, frame.data());
        for (int i = 0; i < frame_dim; ++i) {
          n.observation_min[i] = std::min(n.observation_min[i], frame[i]);
          n.observation_max[i] = std::max(n.observation_max[i], frame[i]);
        }
        // In the base frame the chunk's actions are later steps' own actions: one is enough.
        const int chunk_actions = layout.gripper_frame ? layout.horizon : 1;
        for (int k = 0; k < chunk_actions; ++k) {
          ChunkActionToVector(episode, t, k, layout, action.data());
          for (int i = 0; i < kActionDim; ++i) {
            n.action_min[i] = std::min(n.action_min[i], action[i]);
            n.action_max[i] = std::max(n.action_max[i], action[i]);
          }
        }
      }
    }
  }
  return n;
}

// One pool's samples as normalised tensors.
struct PoolTensors {
  torch::Tensor observations;  // [N, observation_dim]
  torch::Tensor actions;       // [N, horizon * 7]
  int64_t count = 0;
};

PoolTensors MakePoolTensors(const std::vector<TrainingEpisode>& episodes,
                            const SampleLayout& layout, const internal::AffineMap& observation_map,
                            const internal::AffineMap& action_map) {
  SampleSet samples = BuildSamples(episodes, layout);
  observation_map.Normalize(samples.observations.data(),
                            static_cast<int>(samples.observations.size()));
  action_map.Normalize(samples.actions.data(), static_cast<int>(samples.actions.size()));
  PoolTensors tensors;
  tensors.count = samples.count;
  tensors.observations = torch::from_blob(samples.observations.data(),
                                          {samples.count, layout.ObservationDim()}, torch::kFloat32)
                             .clone();
  tensors.actions = torch::from_blob(samples.actions.data(),
                                     {samples.count, layout.ActionChunkDim()}, torch::kFloat32)
                        .clone();
  return tensors;
}

// Widens the sample box the artifact inherited from its parent (empty = [-1, 1]) to every
// normalised action of the training data: under the parent's normalisation, data outside the
// parent's range lies beyond [-1, 1], and a sampler clipped there could never learn to reach it.
void WidenSampleBox(const PoolTensors& demo, const PoolTensors& corrected, Normalization& n) {
  if (n.sample_min.empty()) {
    n.sample_min.assign(kActionDim, -1.0f);
    n.sample_max.assign(kActionDim, 1.0f);
  }
  for (const PoolTensors* pool : {&demo, &corrected}) {
    if (pool->count == 0) continue;
    const torch::Tensor per_dimension = pool->actions.reshape({-1, kActionDim});
    const torch::Tensor low = std::get<0>(per_dimension.min(0));
    const torch::Tensor high = std::get<0>(per_dimension.max(0));
    for (int i = 0; i < kActionDim; ++i) {
      n.sample_min[i] = std::min(n.sample_min[i], low[i].item<float>());
      n.sample_max[i] = std::max(n.sample_max[i], high[i].item<float>());
    }
  }
}

torch::Tensor Gather(const torch::Tensor& demo, const std::vector<int64_t>& demo_indices,
                     const torch::Tensor& corrected,
                     const std::vector<int64_t>& corrected_indices) {
  std::vector<torch::Tensor> parts;
  auto take = [&parts](const torch::Tensor& source, const std::vector<int64_t>& indices) {
    if (indices.empty()) return;
    const torch::Tensor index =
        torch::from_blob(const_cast<int64_t*>(indices.data()),
                         {static_cast<int64_t>(indices.size())}, torch::kInt64);
    parts.push_back(source.index_select(0, index));
  };
  take(demo, demo_indices);
  take(corrected, corrected_indices);
  return parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
}

}  // namespace

void ExecWithThreadEnvironment(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr && std::getenv("OPENBLAS_NUM_THREADS") != nullptr) {
    return;
  }
  setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  execv("/proc/self/exe", argv);
}

int64_t ParameterCount(const PolicySpec& spec, const ModelConfig& config) {
  const internal::Networks networks = internal::MakeNetworks(spec, config);
  int64_t count = 0;
  for (const torch::Tensor& p : networks.module()->parameters()) count += p.numel();
  return count;
}

void SetTorchThreads(int threads) {
  if (threads <= 0) return;
  at::set_num_threads(threads);
  // OpenBLAS reads OPENBLAS_NUM_THREADS when it is loaded, before main can set it, so tell it
  // directly (when the BLAS behind libblas.so.3 is OpenBLAS) that torch does the parallelism.
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set(1);
  }
}

absl::StatusOr<TrainingResult> TrainPolicy(const Dataset& dataset, const TrainingOptions& options,
                                           std::string_view parent_artifact,
                                           const ProgressCallback& progress,
                                           const std::atomic<bool>* cancel) {
  const auto started = std::chrono::steady_clock::now();
  DRC_ASSIGN_OR_RETURN(int feature_count, CommonFeatureCount(dataset));
  DRC_RETURN_IF_ERROR(ValidateOptions(options));

  ArtifactMetadata metadata;
  metadata.version = options.version;
  metadata.parent_version = options.parent_version;
  metadata.task = options.task;
  metadata.job_id = options.job_id;
  metadata.spec.model = options.model;
  metadata.spec.image_feature_count = feature_count;
  metadata.spec.prediction_horizon = options.prediction_horizon;
  metadata.spec.action_dim = kActionDim;
  metadata.model_config = options.model_config;
  metadata.model_config.action_frame =
      options.action_frame.empty() ? std::string(kBaseFrame) : options.action_frame;

  std::optional<Artifact> parent;
  if (!parent_artifact.empty()) {
    absl::StatusOr<Artifact> decoded = DecodeArtifact(parent_artifact);
    if (!decoded.ok()) {
      return absl::Status(decoded.status().code(),
                          absl::StrCat("parent artifact: ", decoded.status().message()));
    }
    if (!options.parent_version.empty() && decoded->metadata.version != options.parent_version) {
      return absl::InvalidArgumentError(absl::StrCat("parent artifact is version \"",
                                                     decoded->metadata.version, "\", expected \"",
                                                     options.parent_version, "\""));
    }
    const PolicySpec& parent_spec = decoded->metadata.spec;
    if (parent_spec.model != "diffusion" && parent_spec.model != "mlp") {
      return absl::FailedPreconditionError(absl::StrCat(
          "parent ", decoded->metadata.version, " is a ", parent_spec.model,
          " policy, which drc's trainer cannot warm-start from; train from scratch (base "
          "'none') or from a version drc trained"));
    }
    if (parent_spec.image_feature_count != feature_count ||
        parent_spec.prediction_horizon != options.prediction_horizon) {
      return absl::InvalidArgumentError(absl::StrCat(
          "parent ", decoded->metadata.version, " reads ", parent_spec.image_feature_count,
          " features with horizon ", parent_spec.prediction_horizon, "; the dataset has ",
          feature_count, " features and the job asks for horizon ", options.prediction_horizon));
    }
    if (!options.action_frame.empty() &&
        options.action_frame != decoded->metadata.model_config.action_frame) {
      return absl::InvalidArgumentError(
          absl::StrCat("parent ", decoded->metadata.version, " predicts targets in the ",
                       decoded->metadata.model_config.action_frame,
                       " frame and the job asks for the ", options.action_frame,
                       " frame; an update keeps its parent's frame (train from scratch "
                       "to change it)"));
    }
    metadata.spec.model = parent_spec.model;
    metadata.model_config = decoded->metadata.model_config;
    if (metadata.parent_version.empty()) metadata.parent_version = decoded->metadata.version;
    parent = std::move(*decoded);
  }
  const int epochs = options.epochs >= 0 ? options.epochs
                     : parent            ? kDefaultUpdateEpochs
                                         : kDefaultPretrainEpochs;
  const ModelConfig& config = metadata.model_config;
  const SampleLayout layout{.feature_count = feature_count,
                            .horizon = options.prediction_horizon,
                            .history = config.history,
                            .history_lag = config.history_lag,
                            .gripper_frame = config.action_frame == kGripperFrame};
  // A warm start keeps the parent's normalisation exactly: the parent's weights map the same
  // inputs to the same outputs, and new data outside its ranges lands beyond [-1, 1] (learnable
  // by the MLP; for the diffusion policy an update that trains widens the sampler's clip box to
  // it, WidenSampleBox). Widening the ranges instead would change what every weight means
  // before the first step.
  metadata.normalization =
      parent ? parent->metadata.normalization : ComputeNormalization(dataset, layout);
  for (const TrainingEpisode& e : dataset.demos) metadata.demo_episode_ids.push_back(e.episode_id);
  for (const TrainingEpisode& e : dataset.corrected) {
    metadata.corrected_episode_ids.push_back(e.episode_id);
  }
  metadata.seed = options.seed;
  metadata.epochs = epochs;
  metadata.batch_size = options.batch_size;
  metadata.learning_rate = options.learning_rate;
  metadata.train_samples = dataset.SampleCount();

  try {
    SetTorchThreads(options.threads);
    const auto observation_map = internal::AffineMap::FromMinMax(
        metadata.normalization.observation_min, metadata.normalization.observation_max);
    const auto action_map = internal::AffineMap::FromMinMax(metadata.normalization.action_min,
                                                            metadata.normalization.action_max);
    const PoolTensors demo = MakePoolTensors(dataset.demos, layout, observation_map, action_map);
    const PoolTensors corrected =
        MakePoolTensors(dataset.corrected, layout, observation_map, action_map);
    if (parent && epochs > 0) WidenSampleBox(demo, corrected, metadata.normalization);

    torch::manual_seed(options.seed);
    internal::Networks networks = internal::MakeNetworks(metadata.spec, config);
    if (parent) {
      if (absl::Status status = internal::LoadWeights(networks, parent->payload); !status.ok()) {
        return status;
      }
    }
    const std::shared_ptr<torch::nn::Module> module = networks.module();
    module->train();
    torch::optim::AdamW optimizer(
        module->parameters(),
        torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));
    const internal::Diffusion diffusion(NoiseSchedule::SquaredCosine(config.train_timesteps),
                                        config.prediction == "sample");
    // The artifact keeps an exponential moving average of the weights (as diffusion policy does),
    // with the warm-up decay 1 - (1 + step)^-0.75, bounded by ema_max_decay.
    internal::Networks averaged = internal::MakeNetworks(metadata.spec, config);
    const std::vector<torch::Tensor> parameters = module->parameters();
    const std::vector<torch::Tensor> averages = averaged.module()->parameters();
    {
      torch::NoGradGuard no_grad;
      for (size_t i = 0; i < parameters.size(); ++i) averages[i].copy_(parameters[i]);
    }
    BatchSampler sampler(demo.count, corrected.count, options.batch_size, options.seed,
                         options.mixing);
    const int64_t batches_per_epoch = sampler.BatchesPerEpoch();
    const int64_t total_batches = batches_per_epoch * epochs;
    std::vector<int64_t> demo_indices;
    std::vector<int64_t> corrected_indices;
    int64_t batches_done = 0;
    const auto loop_started = std::chrono::steady_clock::now();
    Logger()->info(
        "training {} on {} demo + {} corrected samples ({} mixing), {} epochs x {} batches of {}",
        metadata.spec.model, demo.count, corrected.count,
        options.mixing == BatchMixing::kProportional ? "proportional" : "equal", epochs,
        batches_per_epoch, options.batch_size);
    for (int epoch = 0; epoch < epochs; ++epoch) {
      double loss_sum = 0.0;
      for (int64_t b = 0; b < batches_per_epoch; ++b, ++batches_done) {
        if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
          Logger()->info("training cancelled at epoch {}", epoch);
          return absl::CancelledError(absl::StrCat("training cancelled at epoch ", epoch));
        }
        // Cosine decay from the base rate to 10 % of it over the whole run.
        const double fraction = static_cast<double>(batches_done) / total_batches;
        const double rate = options.learning_rate *
                            (0.1 + 0.9 * 0.5 * (1.0 + std::cos(std::numbers::pi * fraction)));
        for (auto& group : optimizer.param_groups()) {
          static_cast<torch::optim::AdamWOptions&>(group.options()).lr(rate);
        }
        sampler.NextBatch(demo_indices, corrected_indices);
        const torch::Tensor observations =
            Gather(demo.observations, demo_indices, corrected.observations, corrected_indices);
        const torch::Tensor actions =
            Gather(demo.actions, demo_indices, corrected.actions, corrected_indices);
        torch::Tensor loss = networks.denoiser
                                 ? diffusion.TrainingLoss(networks.denoiser, actions, observations)
                                 : torch::mse_loss(networks.mlp->forward(observations), actions);
        optimizer.zero_grad();
        loss.backward();
        optimizer.step();
        if (config.ema_max_decay > 0.0) {
          torch::NoGradGuard no_grad;
          const double decay = std::min(
              config.ema_max_decay, 1.0 - std::pow(1.0 + static_cast<double>(batches_done), -0.75));
          for (size_t i = 0; i < parameters.size(); ++i) {
            averages[i].mul_(decay).add_(parameters[i], 1.0 - decay);
          }
        }
        loss_sum += loss.item<double>();
      }
      const double epoch_loss = loss_sum / batches_per_epoch;
      if (!std::isfinite(epoch_loss)) {
        return absl::InternalError(absl::StrCat("training diverged at epoch ", epoch + 1));
      }
      metadata.loss_curve.push_back(epoch_loss);
      if (progress) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_started).count();
        progress(TrainingProgress{.epoch = epoch + 1,
                                  .total_epochs = epochs,
                                  .loss = epoch_loss,
                                  .eta_s = elapsed / (epoch + 1) * (epochs - epoch - 1)});
      }
    }
    const std::string payload =
        internal::SaveWeights(config.ema_max_decay > 0.0 ? averaged : networks);
    metadata.train_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    Logger()->info("trained {} in {:.1f} s, final loss {:.5f}", metadata.spec.model,
                   metadata.train_seconds,
                   metadata.loss_curve.empty() ? 0.0 : metadata.loss_curve.back());
    TrainingResult result;
    result.artifact = EncodeArtifact(metadata, payload);
    metadata.payload_sha256 = common::Sha256Hex(payload);
    result.metadata = std::move(metadata);
    return result;
  } catch (const c10::Error& e) {
    return absl::InternalError(absl::StrCat("training failed: ", e.what_without_backtrace()));
  }
}

}  // namespace drc::policy
