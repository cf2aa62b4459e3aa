#include "policy_service/models.h"

#include <gtest/gtest.h>

#include "policy_service/dataset.h"

namespace drc::policy::internal {
namespace {

ModelConfig SmallConfig() {
  ModelConfig config;
  config.hidden_dim = 64;
  config.blocks = 2;
  config.condition_dim = 32;
  config.train_timesteps = 100;
  config.inference_steps = 10;
  return config;
}

TEST(ModelsTest, DenoiserAndSamplerHaveTheChunkShape) {
  torch::manual_seed(0);
  const PolicySpec spec{
      .model = "diffusion", .image_feature_count = 3, .prediction_horizon = 16, .action_dim = 7};
  Networks networks = MakeNetworks(spec, SmallConfig());
  ASSERT_TRUE(networks.denoiser);
  const int observation_dim = 2 * FrameDim(3);
  const torch::Tensor observation = torch::randn({5, observation_dim});
  const torch::Tensor x = torch::randn({5, 16 * 7});
  const torch::Tensor eps = networks.denoiser->forward(
      x, torch::full({5}, 3, torch::kInt64), networks.denoiser->EncodeObservation(observation));
  EXPECT_EQ(eps.sizes(), (std::vector<int64_t>{5, 112}));

  const Diffusion diffusion(NoiseSchedule::SquaredCosine(100), false);
  torch::NoGradGuard no_grad;
  const torch::Tensor sample = diffusion.Sample(networks.denoiser, observation, x, 10);
  EXPECT_EQ(sample.sizes(), (std::vector<int64_t>{5, 112}));
  EXPECT_LE(sample.abs().max().item<float>(), 1.0f + 1e-5f);
}

TEST(ModelsTest, SamplerIsDeterministicForTheSameNoise) {
  torch::manual_seed(1);
  const PolicySpec spec{
      .model = "diffusion", .image_feature_count = 0, .prediction_horizon = 4, .action_dim = 7};
  Networks networks = MakeNetworks(spec, SmallConfig());
  const Diffusion diffusion(NoiseSchedule::SquaredCosine(100), false);
  torch::NoGradGuard no_grad;
  const torch::Tensor observation = torch::randn({1, 2 * FrameDim(0)});
  const torch::Tensor noise_a =
      torch::randn({1, 28}, torch::make_generator<at::CPUGeneratorImpl>(5));
  const torch::Tensor noise_b =
      torch::randn({1, 28}, torch::make_generator<at::CPUGeneratorImpl>(5));
  const torch::Tensor noise_c =
      torch::randn({1, 28}, torch::make_generator<at::CPUGeneratorImpl>(6));
  const torch::Tensor a = diffusion.Sample(networks.denoiser, observation, noise_a, 8);
  const torch::Tensor b = diffusion.Sample(networks.denoiser, observation, noise_b, 8);
  const torch::Tensor c = diffusion.Sample(networks.denoiser, observation, noise_c, 8);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_FALSE(torch::equal(a, c));
}

// A denoiser trained on a bimodal 1-D distribution (two narrow modes at -0.6 and +0.6) turns
// pure noise into samples from both modes and almost nothing in between.
TEST(ModelsTest, TrainedDiffusionDenoisesABimodalToyDistribution) {
  torch::set_num_threads(1);  // the machine is shared; see trainer_test.cc
  torch::manual_seed(2);
  ModelConfig config = SmallConfig();
  config.history = 1;
  Denoiser denoiser(1, 1, config);
  const Diffusion diffusion(NoiseSchedule::SquaredCosine(100), false);
  torch::optim::AdamW optimizer(denoiser->parameters(), torch::optim::AdamWOptions(3e-3));
  const torch::Tensor condition = torch::zeros({128, 1});
  for (int step = 0; step < 600; ++step) {
    const torch::Tensor sign = torch::randint(0, 2, {128, 1}).to(torch::kFloat32) * 2 - 1;
    const torch::Tensor clean = 0.6 * sign + 0.03 * torch::randn({128, 1});
    torch::Tensor loss = diffusion.TrainingLoss(denoiser, clean, condition);
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
  }
  torch::NoGradGuard no_grad;
  denoiser->eval();
  const torch::Tensor noise = torch::randn({1000, 1});
  const torch::Tensor samples = diffusion.Sample(denoiser, torch::zeros({1000, 1}), noise, 10);
  const torch::Tensor near_high = ((samples - 0.6).abs() < 0.15).to(torch::kFloat32);
  const torch::Tensor near_low = ((samples + 0.6).abs() < 0.15).to(torch::kFloat32);
  const double high = near_high.mean().item<double>();
  const double low = near_low.mean().item<double>();
  EXPECT_GT(high + low, 0.9) << "high " << high << " low " << low;
  EXPECT_GT(high, 0.3);
  EXPECT_GT(low, 0.3);
  // The untrained starting point, pure noise, is nowhere near that.
  const double noise_near = (((noise - 0.6).abs() < 0.15) | ((noise + 0.6).abs() < 0.15))
                                .to(torch::kFloat32)
                                .mean()
                                .item<double>();
  EXPECT_LT(noise_near, 0.3);
}

TEST(ModelsTest, AffineMapSendsTheRangeToPlusMinusOneAndKeepsConstants) {
  const AffineMap map = AffineMap::FromMinMax({0.0f, 5.0f}, {2.0f, 5.0f});
  float values[4] = {0.0f, 5.0f, 2.0f, 5.5f};
  map.Normalize(values, 4);
  EXPECT_FLOAT_EQ(values[0], -1.0f);
  EXPECT_FLOAT_EQ(values[1], 0.0f);
  EXPECT_FLOAT_EQ(values[2], 1.0f);
  EXPECT_FLOAT_EQ(values[3], 0.5f);  // constant dimension: half range 1
  map.Denormalize(values, 4);
  EXPECT_FLOAT_EQ(values[2], 2.0f);
  EXPECT_FLOAT_EQ(values[3], 5.5f);
}

TEST(ModelsTest, WeightsOfAnotherShapeAreRefused) {
  torch::manual_seed(3);
  const PolicySpec spec{
      .model = "mlp", .image_feature_count = 2, .prediction_horizon = 16, .action_dim = 7};
  Networks small = MakeNetworks(spec, SmallConfig());
  ModelConfig wide = SmallConfig();
  wide.hidden_dim = 65;
  Networks other = MakeNetworks(spec, wide);
  EXPECT_EQ(LoadWeights(other, SaveWeights(small)).code(), absl::StatusCode::kDataLoss);
  Networks same = MakeNetworks(spec, SmallConfig());
  EXPECT_TRUE(LoadWeights(same, SaveWeights(small)).ok());
  EXPECT_EQ(LoadWeights(same, "not weights").code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace drc::policy::internal
