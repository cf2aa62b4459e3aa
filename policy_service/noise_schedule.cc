#include "policy_service/noise_schedule.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace drc::policy {
namespace {
// The offset s of the cosine schedule keeps beta_0 from being vanishingly small.
constexpr double kCosineOffset = 0.008;

double AlphaBar(double fraction) {
  const double angle = (fraction + kCosineOffset) / (1.0 + kCosineOffset) * std::numbers::pi / 2.0;
  const double c = std::cos(angle);
  return c * c;
}
}  // namespace

NoiseSchedule NoiseSchedule::SquaredCosine(int train_timesteps, double max_beta) {
  if (train_timesteps < 1) std::abort();
  NoiseSchedule schedule;
  schedule.betas_.resize(train_timesteps);
  schedule.alphas_cumprod_.resize(train_timesteps);
  double cumprod = 1.0;
  for (int t = 0; t < train_timesteps; ++t) {
    const double t1 = static_cast<double>(t) / train_timesteps;
    const double t2 = static_cast<double>(t + 1) / train_timesteps;
    const double beta = std::min(1.0 - AlphaBar(t2) / AlphaBar(t1), max_beta);
    schedule.betas_[t] = beta;
    cumprod *= 1.0 - beta;
    schedule.alphas_cumprod_[t] = cumprod;
  }
  return schedule;
}

std::vector<int> NoiseSchedule::DdimTimesteps(int inference_steps) const {
  const int total = train_timesteps();
  inference_steps = std::clamp(inference_steps, 1, total);
  const int ratio = total / inference_steps;
  std::vector<int> steps(inference_steps);
  for (int i = 0; i < inference_steps; ++i) steps[i] = (inference_steps - 1 - i) * ratio;
  return steps;
}

}  // namespace drc::policy
