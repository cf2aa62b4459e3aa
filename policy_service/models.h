#ifndef DRC_POLICY_SERVICE_MODELS_H_
#define DRC_POLICY_SERVICE_MODELS_H_

// Internal to drc_policy: the torch networks, normalisation and the diffusion process. Only the
// library's torch translation units (models.cc, trainer.cc) and their tests include this.

#include <torch/script.h>
#include <torch/torch.h>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "policy_service/artifact.h"
#include "policy_service/noise_schedule.h"

namespace drc::policy::internal {

// Sinusoidal embedding of integer timesteps [B] into [B, dim] (dim even).
torch::Tensor TimestepEmbedding(const torch::Tensor& timesteps, int dim);

// Epsilon-predicting denoiser: an MLP over the flattened action chunk (concatenated with the
// observation embedding) whose residual blocks are FiLM-modulated (scale and shift) by the
// observation embedding plus the timestep embedding.
struct DenoiserImpl : torch::nn::Module {
  DenoiserImpl(int sample_dim, int observation_dim, const ModelConfig& config);

  // The observation part of the conditioning, [B, observation_dim] -> [B, condition_dim]; computed
  // once per chunk and reused by every denoising step.
  torch::Tensor EncodeObservation(const torch::Tensor& observation);
  // Predicted noise for noisy samples x [B, sample_dim] at timesteps t [B] (int64).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& timesteps,
                        const torch::Tensor& observation_embedding);

  int time_embedding_dim;
  torch::nn::Sequential observation_encoder{nullptr};
  torch::nn::Sequential time_encoder{nullptr};
  torch::nn::Linear input{nullptr};
  std::vector<torch::nn::LayerNorm> norms;
  std::vector<torch::nn::Linear> first;
  std::vector<torch::nn::Linear> second;
  std::vector<torch::nn::Linear> film;
  torch::nn::LayerNorm output_norm{nullptr};
  torch::nn::Linear output{nullptr};
};
TORCH_MODULE(Denoiser);

// Behaviour-cloning baseline: observation -> normalised action chunk.
struct MlpActorImpl : torch::nn::Module {
  MlpActorImpl(int sample_dim, int observation_dim, const ModelConfig& config);
  torch::Tensor forward(const torch::Tensor& observation);
  torch::nn::Sequential layers{nullptr};
};
TORCH_MODULE(MlpActor);

// The DDPM forward process for training and the deterministic DDIM reverse process (eta = 0,
// x0 clipped to [-1, 1]) for sampling. Immutable; thread-safe.
class Diffusion {
 public:
  // `predict_sample`: the denoiser outputs the clean sample instead of the noise.
  Diffusion(const NoiseSchedule& schedule, bool predict_sample);

  // Mean squared error of the prediction (noise or clean sample) at uniformly drawn timesteps;
  // draws from torch's global generator (seeded by the trainer).
  torch::Tensor TrainingLoss(Denoiser& denoiser, const torch::Tensor& clean,
                             const torch::Tensor& observation) const;

  // Denoises `noise` [B, sample_dim] into samples with `inference_steps` DDIM steps, each step's
  // clean estimate clipped to [box_min, box_max] ([1, sample_dim] each), or to [-1, 1] when
  // they are undefined.
  torch::Tensor Sample(Denoiser& denoiser, const torch::Tensor& observation,
                       const torch::Tensor& noise, int inference_steps,
                       const torch::Tensor& box_min = {}, const torch::Tensor& box_max = {}) const;

  const NoiseSchedule& schedule() const { return schedule_; }

 private:
  NoiseSchedule schedule_;
  bool predict_sample_;
  torch::Tensor alphas_cumprod_;
};

// The network the spec's model names: one of drc's own, or a TorchScript module trained
// elsewhere (normalised observation [1, ObservationDim] in, normalised chunk of
// prediction_horizon x action_dim values out, docs/export.md).
struct Networks {
  Denoiser denoiser{nullptr};
  MlpActor mlp{nullptr};
  std::shared_ptr<torch::jit::Module> script;

  // drc's own network (nullptr for a TorchScript module).
  std::shared_ptr<torch::nn::Module> module() const;
};

// Loads a TorchScript module from `payload` and runs it once on a zero observation to check
// that it fits `spec` and `config` (the observation it reads and the chunk it returns).
// INVALID_ARGUMENT when the bytes are not a TorchScript module, FAILED_PRECONDITION (naming
// the shapes) when it does not fit.
absl::StatusOr<std::shared_ptr<torch::jit::Module>> LoadScriptModule(std::string_view payload,
                                                                     const PolicySpec& spec,
                                                                     const ModelConfig& config);

// Builds freshly initialised networks (torch's global generator decides the weights).
Networks MakeNetworks(const PolicySpec& spec, const ModelConfig& config);

std::string SaveWeights(const Networks& networks);
// DATA_LOSS when `payload` does not hold weights for exactly these networks.
absl::Status LoadWeights(Networks& networks, std::string_view payload);

// Per-dimension affine map to [-1, 1]: y = (x - centre) / half_range. A dimension whose range
// is below 1e-3 is treated as constant (half_range 1), so unseen values are not blown up.
struct AffineMap {
  std::vector<float> centre;
  std::vector<float> half_range;

  static AffineMap FromMinMax(const std::vector<float>& min, const std::vector<float>& max);
  void Normalize(float* values, int count) const;  // in place, count = a multiple of size
  void Denormalize(float* values, int count) const;
};

}  // namespace drc::policy::internal

#endif  // DRC_POLICY_SERVICE_MODELS_H_
