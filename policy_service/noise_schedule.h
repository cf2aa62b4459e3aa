#ifndef DRC_POLICY_SERVICE_NOISE_SCHEDULE_H_
#define DRC_POLICY_SERVICE_NOISE_SCHEDULE_H_

// The DDPM noise schedule and the DDIM step sequence, as plain numbers (no torch), so they can be
// checked against closed forms and shared by training and sampling.

#include <vector>

namespace drc::policy {

// The squared-cosine schedule of Nichol & Dhariwal ("squaredcos_cap_v2" in the diffusion policy
// code): alpha_bar(t) = cos^2(((t / T) + s) / (1 + s) * pi / 2) with s = 0.008, and
// beta_t = min(1 - alpha_bar(t + 1) / alpha_bar(t), max_beta). Immutable value; thread-safe.
class NoiseSchedule {
 public:
  // `train_timesteps` >= 1. Aborts on a non-positive count (a programming error).
  static NoiseSchedule SquaredCosine(int train_timesteps, double max_beta = 0.999);

  int train_timesteps() const { return static_cast<int>(betas_.size()); }
  // Index t in [0, train_timesteps).
  const std::vector<double>& betas() const { return betas_; }
  // alphas_cumprod[t] = prod_{i <= t} (1 - beta_i).
  const std::vector<double>& alphas_cumprod() const { return alphas_cumprod_; }

  // The timesteps DDIM visits with `inference_steps` steps, from noisiest to cleanest, with the
  // "leading" spacing of the reference implementation: step_ratio = T / steps and timesteps
  // (steps - 1) * ratio, ..., ratio, 0. `inference_steps` in [1, T].
  std::vector<int> DdimTimesteps(int inference_steps) const;

 private:
  std::vector<double> betas_;
  std::vector<double> alphas_cumprod_;
};

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_NOISE_SCHEDULE_H_
