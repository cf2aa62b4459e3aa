// Prints the learned policies' figures: 16-step chunk inference latency at batch 1 (diffusion,
// mlp, and the same mlp imported as TorchScript, with how far its chunks are from the native
// ones), training time per epoch on 20 harvest-like demonstrations of 400 steps with 20
// features, the extrapolated (and optionally measured) time for 1500 epochs, and peak RSS.
//
//   policy_bench [--threads 1] [--timing-epochs 5] [--full-epochs 1500] [--hidden 128] ...

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "CLI/CLI.hpp"
#include "policy_service/learned_policy.h"
#include "policy_service/models.h"
#include "policy_service/synthetic_demos.h"
#include "policy_service/torchscript_import.h"
#include "policy_service/trainer.h"

namespace drc::policy {
namespace {

using Clock = std::chrono::steady_clock;

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

struct Flags {
  int threads = 1;
  int timing_epochs = 5;
  int full_epochs = 0;
  int inference_calls = 1000;
  int demos = 20;
  int steps = 400;
  int features = 20;
  TrainingOptions options;
};

struct EpochTiming {
  double per_epoch_s = 0.0;
  double total_s = 0.0;
  TrainingResult result;
};

EpochTiming TimeTraining(const Dataset& dataset, TrainingOptions options, int epochs) {
  options.epochs = epochs;
  std::vector<double> stamps;
  const auto start = Clock::now();
  const ProgressCallback progress = [&](const TrainingProgress&) {
    stamps.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  };
  absl::StatusOr<TrainingResult> result = TrainPolicy(dataset, options, "", progress, nullptr);
  if (!result.ok()) {
    std::fprintf(stderr, "training failed: %s\n", result.status().ToString().c_str());
    std::exit(1);
  }
  EpochTiming timing;
  timing.total_s = std::chrono::duration<double>(Clock::now() - start).count();
  // Epochs after the first (which includes building the tensors and warming up).
  timing.per_epoch_s =
      stamps.size() > 1 ? (stamps.back() - stamps.front()) / (stamps.size() - 1) : stamps.back();
  timing.result = std::move(*result);
  return timing;
}

void TimeInference(const std::string& name, const std::string& artifact, const Dataset& dataset,
                   int calls) {
  ExpectedSpec spec;
  spec.image_feature_count = dataset.demos[0].steps[0].observation.feature_count;
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(artifact, spec);
  if (!policy.ok()) {
    std::fprintf(stderr, "load failed: %s\n", policy.status().ToString().c_str());
    std::exit(1);
  }
  auto episode = (*policy)->NewEpisode(1);
  const auto& steps = dataset.demos[0].steps;
  std::vector<double> latencies_ms;
  for (int i = 0; i < calls + 20; ++i) {
    const core::Observation& observation = steps[(i * 8) % steps.size()].observation;
    const auto start = Clock::now();
    absl::StatusOr<core::ActionChunk> chunk = (*policy)->Infer(observation, *episode);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!chunk.ok()) std::exit(1);
    if (i >= 20) latencies_ms.push_back(ms);  // after warm-up
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  const auto at = [&](double q) {
    return latencies_ms[static_cast<size_t>(q * (latencies_ms.size() - 1))];
  };
  std::printf(
      "inference %-9s 16-step chunk, batch 1: p50 %.3f ms  p99 %.3f ms  max %.3f ms (%d calls)\n",
      name.c_str(), at(0.5), at(0.99), latencies_ms.back(), calls);
}

// The trained mlp rewritten as a TorchScript module with the same weights (what a lab that
// trained the same network in PyTorch would import), wrapped by the import path.
std::string TorchScriptTwin(const std::string& mlp_artifact) {
  absl::StatusOr<Artifact> artifact = DecodeArtifact(mlp_artifact);
  if (!artifact.ok()) std::exit(1);
  const ArtifactMetadata& m = artifact->metadata;
  internal::Networks networks = internal::MakeNetworks(m.spec, m.model_config);
  if (!internal::LoadWeights(networks, artifact->payload).ok()) std::exit(1);
  torch::jit::Module twin("MlpTwin");
  std::string forward = "def forward(self, x):\n  h = x\n";
  const auto parameters = networks.mlp->named_parameters();
  const int layers = static_cast<int>(parameters.size()) / 2;
  for (int k = 0; k < layers; ++k) {
    twin.register_parameter("w" + std::to_string(k), parameters[2 * k].value().detach(), false);
    twin.register_parameter("b" + std::to_string(k), parameters[2 * k + 1].value().detach(), false);
    const std::string n = std::to_string(k);
    forward += "  h = torch.matmul(h, self.w" + n + ".t()) + self.b" + n + "\n";
    if (k + 1 < layers) forward += "  h = h * torch.sigmoid(h)\n";
  }
  forward += "  return h\n";
  twin.define(forward);
  std::ostringstream bytes;
  twin.save(bytes);
  const nlohmann::json spec = {{"task", m.task.empty() ? "harvest" : m.task},
                               {"image_feature_count", m.spec.image_feature_count},
                               {"prediction_horizon", m.spec.prediction_horizon},
                               {"history", m.model_config.history},
                               {"history_lag", m.model_config.history_lag},
                               {"normalization",
                                {{"observation_min", m.normalization.observation_min},
                                 {"observation_max", m.normalization.observation_max},
                                 {"action_min", m.normalization.action_min},
                                 {"action_max", m.normalization.action_max}}}};
  absl::StatusOr<std::string> wrapped = WrapTorchScript(bytes.str(), spec.dump(), "");
  if (!wrapped.ok()) {
    std::fprintf(stderr, "torchscript import failed: %s\n", wrapped.status().ToString().c_str());
    std::exit(1);
  }
  return *wrapped;
}

// Largest difference between the chunks of two policies over the same observations, metres.
double MaxChunkDifference(const std::string& a, const std::string& b, const Dataset& dataset) {
  ExpectedSpec spec;
  spec.image_feature_count = dataset.demos[0].steps[0].observation.feature_count;
  auto first = LoadPolicy(a, spec), second = LoadPolicy(b, spec);
  if (!first.ok() || !second.ok()) std::exit(1);
  auto first_state = (*first)->NewEpisode(1), second_state = (*second)->NewEpisode(1);
  double worst = 0.0;
  const auto& steps = dataset.demos[0].steps;
  for (size_t i = 0; i < steps.size(); i += 8) {
    auto x = (*first)->Infer(steps[i].observation, *first_state);
    auto y = (*second)->Infer(steps[i].observation, *second_state);
    if (!x.ok() || !y.ok()) std::exit(1);
    for (int k = 0; k < x->length; ++k) {
      worst = std::max(worst, (x->actions[k].pose.translation_m - y->actions[k].pose.translation_m)
                                  .cwiseAbs()
                                  .maxCoeff());
    }
  }
  return worst;
}

int Run(const Flags& flags) {
  SetTorchThreads(flags.threads);
  HarvestLikeTask task;
  task.feature_count = flags.features;
  task.steps = flags.steps;
  Dataset dataset;
  dataset.demos = MakeEpisodes(task, flags.demos, 1);
  std::printf("dataset: %d harvest-like demos x %d steps, %d features; torch threads %d\n",
              flags.demos, flags.steps, flags.features, flags.threads);

  for (const std::string model : {"diffusion", "mlp"}) {
    TrainingOptions options = flags.options;
    options.model = model;
    PolicySpec spec{.model = model,
                    .image_feature_count = flags.features,
                    .prediction_horizon = options.prediction_horizon,
                    .action_dim = 7};
    const EpochTiming timing = TimeTraining(dataset, options, flags.timing_epochs);
    const int64_t batches = (dataset.SampleCount() + options.batch_size - 1) / options.batch_size;
    std::printf(
        "train %-9s %lld params, hidden %d x %d blocks, cond %d, batch %d: %.3f s/epoch (%lld "
        "batches, %.2f ms/batch) -> 1500 epochs extrapolated %.1f s\n",
        model.c_str(), static_cast<long long>(ParameterCount(spec, options.model_config)),
        options.model_config.hidden_dim, options.model_config.blocks,
        options.model_config.condition_dim, options.batch_size, timing.per_epoch_s,
        static_cast<long long>(batches), 1000.0 * timing.per_epoch_s / batches,
        1500.0 * timing.per_epoch_s);
    std::printf("artifact  %-9s %zu bytes\n", model.c_str(), timing.result.artifact.size());
    TimeInference(model, timing.result.artifact, dataset, flags.inference_calls);
    if (model == "mlp") {
      const std::string twin = TorchScriptTwin(timing.result.artifact);
      TimeInference("torchscript", twin, dataset, flags.inference_calls);
      std::printf("torchscript twin of the mlp: largest chunk difference %.2e m\n",
                  MaxChunkDifference(timing.result.artifact, twin, dataset));
    }
    if (model == "diffusion" && flags.full_epochs > 0) {
      const EpochTiming full = TimeTraining(dataset, options, flags.full_epochs);
      std::printf("train %-9s %d epochs measured: %.1f s, loss %.5f -> %.5f\n", model.c_str(),
                  flags.full_epochs, full.total_s, full.result.metadata.loss_curve.front(),
                  full.result.metadata.loss_curve.back());
      TimeInference(model + "-full", full.result.artifact, dataset, flags.inference_calls);
    }
  }
  std::printf("peak RSS %.1f MiB\n", PeakRssMiB());
  return 0;
}

}  // namespace
}  // namespace drc::policy

int main(int argc, char** argv) {
  drc::policy::ExecWithThreadEnvironment(argv);
  drc::policy::Flags flags;
  CLI::App app{"policy_bench: learned policy latency, training time and memory"};
  app.add_option("--threads", flags.threads)->capture_default_str();
  app.add_option("--timing-epochs", flags.timing_epochs)->capture_default_str();
  app.add_option("--full-epochs", flags.full_epochs, "also train this many epochs, measured")
      ->capture_default_str();
  app.add_option("--inference-calls", flags.inference_calls)->capture_default_str();
  app.add_option("--demos", flags.demos)->capture_default_str();
  app.add_option("--steps", flags.steps)->capture_default_str();
  app.add_option("--features", flags.features)->capture_default_str();
  app.add_option("--batch", flags.options.batch_size)->capture_default_str();
  app.add_option("--hidden", flags.options.model_config.hidden_dim)->capture_default_str();
  app.add_option("--blocks", flags.options.model_config.blocks)->capture_default_str();
  app.add_option("--cond", flags.options.model_config.condition_dim)->capture_default_str();
  app.add_option("--inference-steps", flags.options.model_config.inference_steps)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return drc::policy::Run(flags);
}
