#include "policy_service/models.h"

#include <cmath>
#include <random>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "policy_service/dataset.h"
#include "policy_service/learned_policy.h"

namespace drc::policy {
namespace internal {
namespace {

constexpr int kTimeEmbeddingDim = 32;
constexpr float kConstantRange = 1e-3f;

}  // namespace

torch::Tensor TimestepEmbedding(const torch::Tensor& timesteps, int dim) {
  const int half = dim / 2;
  const torch::Tensor frequencies =
      torch::exp(torch::arange(half, torch::kFloat32) * (-std::log(10000.0) / (half - 1)));
  const torch::Tensor angles =
      timesteps.to(torch::kFloat32).unsqueeze(1) * frequencies.unsqueeze(0);
  return torch::cat({angles.sin(), angles.cos()}, 1);
}

DenoiserImpl::DenoiserImpl(int sample_dim, int observation_dim, const ModelConfig& config)
    : time_embedding_dim(kTimeEmbeddingDim) {
  const int c = config.condition_dim;
  const int h = config.hidden_dim;
  observation_encoder = register_module(
      "observation_encoder", torch::nn::Sequential(torch::nn::Linear(observation_dim, c),
                                                   torch::nn::SiLU(), torch::nn::Linear(c, c)));
  time_encoder = register_module("time_encoder",
                                 torch::nn::Sequential(torch::nn::Linear(kTimeEmbeddingDim, c),
                                                       torch::nn::SiLU(), torch::nn::Linear(c, c)));
  input = register_module("input", torch::nn::Linear(sample_dim + c, h));
  for (int b = 0; b < config.blocks; ++b) {
    const std::string suffix = std::to_string(b);
    norms.push_back(
        register_module("norm" + suffix, torch::nn::LayerNorm(torch::nn::LayerNormOptions({h}))));
    first.push_back(register_module("first" + suffix, torch::nn::Linear(h, h)));
    second.push_back(register_module("second" + suffix, torch::nn::Linear(h, h)));
    film.push_back(register_module("film" + suffix, torch::nn::Linear(c, 2 * h)));
  }
  output_norm =
      register_module("output_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({h})));
  output = register_module("output", torch::nn::Linear(h, sample_dim));
}

torch::Tensor DenoiserImpl::EncodeObservation(const torch::Tensor& observation) {
  return observation_encoder->forward(observation);
}

torch::Tensor DenoiserImpl::forward(const torch::Tensor& x, const torch::Tensor& timesteps,
                                    const torch::Tensor& observation_embedding) {
  const torch::Tensor condition =
      torch::silu(observation_embedding +
                  time_encoder->forward(TimestepEmbedding(timesteps, time_embedding_dim)));
  torch::Tensor h = input->forward(torch::cat({x, observation_embedding}, 1));
  for (size_t b = 0; b < first.size(); ++b) {
    const auto scale_shift = film[b]->forward(condition).chunk(2, 1);
    torch::Tensor y = first[b]->forward(norms[b]->forward(h));
    y = torch::silu(y * (1 + scale_shift[0]) + scale_shift[1]);
    h = h + second[b]->forward(y);
  }
  return output->forward(torch::silu(output_norm->forward(h)));
}

MlpActorImpl::MlpActorImpl(int sample_dim, int observation_dim, const ModelConfig& config) {
  torch::nn::Sequential sequential;
  sequential->push_back(torch::nn::Linear(observation_dim, config.hidden_dim));
  sequential->push_back(torch::nn::SiLU());
  for (int b = 0; b < config.blocks; ++b) {
    sequential->push_back(torch::nn::Linear(config.hidden_dim, config.hidden_dim));
    sequential->push_back(torch::nn::SiLU());
  }
  sequential->push_back(torch::nn::Linear(config.hidden_dim, sample_dim));
  layers = register_module("layers", sequential);
}

torch::Tensor MlpActorImpl::forward(const torch::Tensor& observation) {
  return layers->forward(observation);
}

Diffusion::Diffusion(const NoiseSchedule& schedule, bool predict_sample)
    : schedule_(schedule),
      predict_sample_(predict_sample),
      alphas_cumprod_(torch::tensor(std::vector<float>(schedule.alphas_cumprod().begin(),
                                                       schedule.alphas_cumprod().end()))) {}

torch::Tensor Diffusion::TrainingLoss(Denoiser& denoiser, const torch::Tensor& clean,
                                      const torch::Tensor& observation) const {
  const int64_t batch = clean.size(0);
  const torch::Tensor timesteps =
      torch::randint(schedule_.train_timesteps(), {batch}, torch::kInt64);
  const torch::Tensor noise = torch::randn_like(clean);
  const torch::Tensor alpha_bar = alphas_cumprod_.index_select(0, timesteps).unsqueeze(1);
  const torch::Tensor noisy = alpha_bar.sqrt() * clean + (1 - alpha_bar).sqrt() * noise;
  const torch::Tensor predicted =
      denoiser->forward(noisy, timesteps, denoiser->EncodeObservation(observation));
  return torch::mse_loss(predicted, predict_sample_ ? clean : noise);
}

torch::Tensor Diffusion::Sample(Denoiser& denoiser, const torch::Tensor& observation,
                                const torch::Tensor& noise, int inference_steps,
                                const torch::Tensor& box_min, const torch::Tensor& box_max) const {
  const std::vector<int> steps = schedule_.DdimTimesteps(inference_steps);
  const int ratio = schedule_.train_timesteps() / static_cast<int>(steps.size());
  const std::vector<double>& alphas_cumprod = schedule_.alphas_cumprod();
  const torch::Tensor embedding = denoiser->EncodeObservation(observation);
  torch::Tensor x = noise;
  for (int t : steps) {
    const double alpha_bar = alphas_cumprod[t];
    const double alpha_bar_prev = t - ratio >= 0 ? alphas_cumprod[t - ratio] : 1.0;
    const torch::Tensor timesteps = torch::full({x.size(0)}, t, torch::kInt64);
    const torch::Tensor predicted = denoiser->forward(x, timesteps, embedding);
    const torch::Tensor estimate =
        (predict_sample_ ? predicted
                         : (x - std::sqrt(1.0 - alpha_bar) * predicted) / std::sqrt(alpha_bar));
    const torch::Tensor clean = box_min.defined()
                                    ? torch::max(torch::min(estimate, box_max), box_min)
                                    : estimate.clamp(-1.0, 1.0);
    // The noise re-derived from the clipped estimate keeps the step on the DDIM path.
    const torch::Tensor epsilon = (x - std::sqrt(alpha_bar) * clean) / std::sqrt(1.0 - alpha_bar);
    x = std::sqrt(alpha_bar_prev) * clean + std::sqrt(1.0 - alpha_bar_prev) * epsilon;
  }
  return x;
}

std::shared_ptr<torch::nn::Module> Networks::module() const {
  if (denoiser) return denoiser.ptr();
  if (mlp) return mlp.ptr();
  return nullptr;
}

absl::StatusOr<std::shared_ptr<torch::jit::Module>> LoadScriptModule(std::string_view payload,
                                                                     const PolicySpec& spec,
                                                                     const ModelConfig& config) {
  auto module = std::make_shared<torch::jit::Module>();
  try {
    std::istringstream stream{std::string(payload)};
    *module = torch::jit::load(stream, torch::kCPU);
  } catch (const c10::Error& e) {
    return absl::InvalidArgumentError(absl::StrCat(
        "not a TorchScript module (save it with torch.jit.save of a traced or scripted module): ",
        e.what_without_backtrace()));
  }
  module->eval();
  const int64_t observation_dim = config.history * FrameDim(spec.image_feature_count);
  const int64_t chunk_values = static_cast<int64_t>(spec.prediction_horizon) * spec.action_dim;
  const std::string wanted =
      absl::StrCat("it must map a [1, ", observation_dim, "] float tensor (", config.history,
                   " frames of ", FrameDim(spec.image_feature_count), ") to [1, ",
                   spec.prediction_horizon, ", ", spec.action_dim, "] or [1, ", chunk_values, "]");
  try {
    c10::InferenceMode guard;
    const torch::IValue output = module->forward({torch::zeros({1, observation_dim})});
    if (!output.isTensor()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "the TorchScript module returns a ", output.tagKind(), ", not a tensor; ", wanted));
    }
    const torch::Tensor tensor = output.toTensor();
    if (tensor.numel() != chunk_values || tensor.dim() < 2 || tensor.size(0) != 1 ||
        !tensor.is_floating_point()) {
      std::string shape;
      for (int64_t size : tensor.sizes()) absl::StrAppend(&shape, shape.empty() ? "" : ", ", size);
      return absl::FailedPreconditionError(
          absl::StrCat("the TorchScript module returns a [", shape, "] tensor; ", wanted));
    }
  } catch (const c10::Error& e) {
    return absl::FailedPreconditionError(
        absl::StrCat("the TorchScript module fails on a zero observation; ", wanted, ": ",
                     e.what_without_backtrace()));
  } catch (const std::exception& e) {
    return absl::FailedPreconditionError(absl::StrCat(
        "the TorchScript module fails on a zero observation; ", wanted, ": ", e.what()));
  }
  return module;
}

Networks MakeNetworks(const PolicySpec& spec, const ModelConfig& config) {
  const int sample_dim = spec.prediction_horizon * spec.action_dim;
  const int observation_dim = config.history * FrameDim(spec.image_feature_count);
  Networks networks;
  if (spec.model == "diffusion") {
    networks.denoiser = Denoiser(sample_dim, observation_dim, config);
  } else {
    networks.mlp = MlpActor(sample_dim, observation_dim, config);
  }
  return networks;
}

std::string SaveWeights(const Networks& networks) {
  std::ostringstream stream;
  torch::serialize::OutputArchive archive;
  networks.module()->save(archive);
  archive.save_to(stream);
  return stream.str();
}

absl::Status LoadWeights(Networks& networks, std::string_view payload) {
  const std::shared_ptr<torch::nn::Module> module = networks.module();
  // Module::load replaces each tensor with the stored one whatever its shape, so the shapes are
  // checked here, against the network the metadata describes.
  std::vector<std::pair<std::string, std::vector<int64_t>>> expected;
  for (const auto& item : module->named_parameters()) {
    expected.emplace_back(item.key(), item.value().sizes().vec());
  }
  try {
    std::istringstream stream{std::string(payload)};
    torch::serialize::InputArchive archive;
    archive.load_from(stream);
    module->load(archive);
  } catch (const c10::Error& e) {
    return absl::DataLossError(
        absl::StrCat("policy weights do not fit the network: ", e.what_without_backtrace()));
  }
  const auto loaded = module->named_parameters();
  for (const auto& [name, sizes] : expected) {
    const torch::Tensor* tensor = loaded.find(name);
    if (tensor == nullptr || tensor->sizes().vec() != sizes ||
        tensor->scalar_type() != torch::kFloat32) {
      return absl::DataLossError(
          absl::StrCat("policy weights do not fit the network: parameter ", name));
    }
  }
  return absl::OkStatus();
}

AffineMap AffineMap::FromMinMax(const std::vector<float>& min, const std::vector<float>& max) {
  AffineMap map;
  for (size_t i = 0; i < min.size(); ++i) {
    const float half = 0.5f * (max[i] - min[i]);
    map.centre.push_back(0.5f * (max[i] + min[i]));
    map.half_range.push_back(half < kConstantRange ? 1.0f : half);
  }
  return map;
}

void AffineMap::Normalize(float* values, int count) const {
  const int n = static_cast<int>(centre.size());
  for (int i = 0; i < count; ++i) values[i] = (values[i] - centre[i % n]) / half_range[i % n];
}

void AffineMap::Denormalize(float* values, int count) const {
  const int n = static_cast<int>(centre.size());
  for (int i = 0; i < count; ++i) values[i] = values[i] * half_range[i % n] + centre[i % n];
}

}  // namespace internal

namespace {

using internal::AffineMap;

// The episode's sampler noise and the frame kept for the two-frame observation.
class LearnedEpisodeState final : public PolicyEpisodeState {
 public:
  explicit LearnedEpisodeState(uint64_t seed) : rng(seed) {}
  std::mt19937_64 rng;
  std::normal_distribution<float> normal{0.0f, 1.0f};
  // The normalised frame of the previous Infer call (empty before the first). The arm infers once
  // per executed sub-chunk, so this is the frame history_lag steps back, as in training.
  std::vector<float> previous_frame;
};

class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy(ArtifactMetadata metadata, internal::Networks networks)
      : metadata_(std::move(metadata)),
        networks_(std::move(networks)),
        observation_map_(AffineMap::FromMinMax(metadata_.normalization.observation_min,
                                               metadata_.normalization.observation_max)),
        action_map_(AffineMap::FromMinMax(metadata_.normalization.action_min,
                                          metadata_.normalization.action_max)),
        diffusion_(NoiseSchedule::SquaredCosine(metadata_.model_config.train_timesteps),
                   metadata_.model_config.prediction == "sample") {
    if (networks_.module()) networks_.module()->eval();
  }

  const PolicySpec& spec() const override { return metadata_.spec; }
  const std::string& version() const override { return metadata_.version; }

  std::unique_ptr<PolicyEpisodeState> NewEpisode(uint64_t seed) const override {
    return std::make_unique<LearnedEpisodeState>(seed);
  }

  absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                          PolicyEpisodeState& state) const override {
    auto* episode = dynamic_cast<LearnedEpisodeState*>(&state);
    if (episode == nullptr) {
      return absl::InvalidArgumentError("episode state was not made by this policy");
    }
    const int features = metadata_.spec.image_feature_count;
    if (observation.feature_count != features) {
      return absl::InvalidArgumentError(absl::StrCat("observation has ", observation.feature_count,
                                                     " image features, policy ", metadata_.version,
                                                     " reads ", features));
    }
    const int frame_dim = FrameDim(features);
    std::vector<float> frame(frame_dim);
    ObservationToVector(observation, features, frame.data());
    for (float v : frame) {
      if (!std::isfinite(v)) return absl::InvalidArgumentError("observation is not finite");
    }
    observation_map_.Normalize(frame.data(), frame_dim);
    const int history = metadata_.model_config.history;
    std::vector<float> input(frame);
    if (history == 2) {
      // The first chunk of an episode sees its current frame twice, as training pads it.
      const std::vector<float>& previous =
          episode->previous_frame.empty() ? frame : episode->previous_frame;
      input.insert(input.end(), previous.begin(), previous.end());
    }
    const int horizon = metadata_.spec.prediction_horizon;
    const int sample_dim = horizon * kActionDim;
    std::vector<float> chunk(sample_dim);
    try {
      c10::InferenceMode guard;
      const torch::Tensor observation_tensor =
          torch::from_blob(input.data(), {1, static_cast<int64_t>(input.size())}, torch::kFloat32);
      torch::Tensor result;
      if (networks_.denoiser) {
        std::vector<float> noise(sample_dim);
        for (float& v : noise) v = episode->normal(episode->rng);
        const torch::Tensor noise_tensor =
            torch::from_blob(noise.data(), {1, sample_dim}, torch::kFloat32);
        internal::Denoiser denoiser = networks_.denoiser;
        result = diffusion_.Sample(denoiser, observation_tensor, noise_tensor,
                                   metadata_.model_config.inference_steps, box_min_, box_max_);
      } else if (networks_.mlp) {
        internal::MlpActor mlp = networks_.mlp;
        result = mlp->forward(observation_tensor);
      } else {
        // Checked at load to return chunk_values floats; a module may still fail or change
        // its answer's shape on other inputs.
        result = networks_.script->forward({observation_tensor}).toTensor();
        if (result.numel() != sample_dim) {
          return absl::InternalError(absl::StrCat("the TorchScript module returned ",
                                                  result.numel(), " values, expected ",
                                                  sample_dim));
        }
      }
      result = result.to(torch::kFloat32).reshape({1, sample_dim}).contiguous();
      std::copy(result.data_ptr<float>(), result.data_ptr<float>() + sample_dim, chunk.begin());
    } catch (const c10::Error& e) {
      return absl::InternalError(absl::StrCat("inference failed: ", e.what_without_backtrace()));
    } catch (const std::exception& e) {
      return absl::InternalError(absl::StrCat("inference failed: ", e.what()));
    }
    episode->previous_frame = std::move(frame);
    action_map_.Denormalize(chunk.data(), sample_dim);
    core::ActionChunk out;
    out.length = horizon;
    for (int k = 0; k < horizon; ++k) {
      out.actions[k] = VectorToAction(&chunk[k * kActionDim]);
      // Targets predicted relative to the gripper: the gripper this observation measured.
      if (gripper_frame_)
        out.actions[k].pose.translation_m += observation.gripper_pose.translation_m;
    }
    return out;
  }

 private:
  const ArtifactMetadata metadata_;
  // Forward passes do not change the networks; concurrent Infer calls only read them.
  const internal::Networks networks_;
  const AffineMap observation_map_;
  const AffineMap action_map_;
  const internal::Diffusion diffusion_;
  const bool gripper_frame_ = metadata_.model_config.action_frame == kGripperFrame;
  // The artifact's sample box over a whole chunk ([1, horizon * kActionDim] each); undefined
  // for [-1, 1].
  const torch::Tensor box_min_ = ChunkBox(metadata_.normalization.sample_min);
  const torch::Tensor box_max_ = ChunkBox(metadata_.normalization.sample_max);

  torch::Tensor ChunkBox(const std::vector<float>& per_dimension) const {
    if (per_dimension.empty()) return {};
    return torch::tensor(per_dimension)
        .repeat({metadata_.spec.prediction_horizon})
        .reshape({1, metadata_.spec.prediction_horizon * kActionDim});
  }
};

}  // namespace

absl::StatusOr<std::unique_ptr<Policy>> LoadPolicy(std::string_view artifact_bytes,
                                                   const ExpectedSpec& expected) {
  DRC_ASSIGN_OR_RETURN(Artifact artifact, DecodeArtifact(artifact_bytes));
  DRC_RETURN_IF_ERROR(CheckSpec(artifact.metadata, expected));
  internal::Networks networks;
  if (artifact.metadata.spec.model == "torchscript") {
    DRC_ASSIGN_OR_RETURN(networks.script,
                         internal::LoadScriptModule(artifact.payload, artifact.metadata.spec,
                                                    artifact.metadata.model_config));
  } else {
    // The initial values drawn here are overwritten by the stored weights.
    networks = internal::MakeNetworks(artifact.metadata.spec, artifact.metadata.model_config);
    DRC_RETURN_IF_ERROR(internal::LoadWeights(networks, artifact.payload));
  }
  return std::make_unique<LearnedPolicy>(std::move(artifact.metadata), std::move(networks));
}

}  // namespace drc::policy
