#include <gtest/gtest.h>
#include <torch/script.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "policy_service/learned_policy.h"
#include "policy_service/torchscript_import.h"

namespace drc::policy {
namespace {

constexpr int kFeatures = 3;
constexpr int kHorizon = 4;
constexpr int kChunkValues = kHorizon * 7;

// A TorchScript module built in C++ (as torch.jit.script would in Python), saved to bytes.
// It has `scale` and `bias` parameters of kChunkValues each and the given forward.
std::string ModuleBytes(const std::string& forward) {
  torch::jit::Module module("Policy");
  module.register_parameter("scale", torch::full({1, kChunkValues}, 0.5), false);
  module.register_parameter("bias", torch::linspace(-0.5, 0.5, kChunkValues).view({1, -1}), false);
  module.define(forward);
  std::ostringstream out;
  module.save(out);
  return out.str();
}

// Reads the first observation value: a chunk that moves with it.
std::string GoodModule() {
  return ModuleBytes(
      "def forward(self, x):\n"
      "  return (x[:, 0:1] * self.scale + self.bias).view(1, 4, 7)\n");
}

// Observation frame values in [-1, 3] (centre 1, half range 2); actions in [0, 2] (centre 1,
// half range 1).
nlohmann::json Spec() {
  const int frame = kFeatures + 7;
  return {{"task", "harvest"},
          {"image_feature_count", kFeatures},
          {"prediction_horizon", kHorizon},
          {"history", 2},
          {"history_lag", 8},
          {"normalization",
           {{"observation_min", std::vector<float>(frame, -1.0f)},
            {"observation_max", std::vector<float>(frame, 3.0f)},
            {"action_min", std::vector<float>(7, 0.0f)},
            {"action_max", std::vector<float>(7, 2.0f)}}},
          {"epochs", 12}};
}

ExpectedSpec ArmSpec() {
  ExpectedSpec expected;
  expected.image_feature_count = kFeatures;
  expected.prediction_horizon = kHorizon;
  return expected;
}

TEST(TorchScriptTest, TheArmRunsTheModuleBetweenTheSpecsNormalisation) {
  absl::StatusOr<std::string> artifact = WrapTorchScript(GoodModule(), Spec().dump(), "");
  ASSERT_TRUE(artifact.ok()) << artifact.status();
  absl::StatusOr<std::unique_ptr<Policy>> policy = LoadPolicy(*artifact, ArmSpec());
  ASSERT_TRUE(policy.ok()) << policy.status();
  EXPECT_EQ((*policy)->spec().model, "torchscript");

  core::Observation observation;
  observation.feature_count = kFeatures;
  observation.image_features[0] = 2.0f;  // normalised: (2 - 1) / 2 = 0.5
  auto state = (*policy)->NewEpisode(1);
  absl::StatusOr<core::ActionChunk> chunk = (*policy)->Infer(observation, *state);
  ASSERT_TRUE(chunk.ok()) << chunk.status();
  ASSERT_EQ(chunk->length, kHorizon);
  const torch::Tensor bias = torch::linspace(-0.5, 0.5, kChunkValues);
  for (int k = 0; k < kHorizon; ++k) {
    // Denormalised: 1 + 1 * (0.5 * 0.5 + bias).
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(chunk->actions[k].pose.translation_m[axis],
                  1.25 + bias[k * 7 + axis].item<float>(), 1e-5)
          << "step " << k << " axis " << axis;
    }
  }
  observation.image_features[0] = -1.0f;  // normalised -1: the chunk moves with the input
  absl::StatusOr<core::ActionChunk> moved = (*policy)->Infer(observation, *state);
  ASSERT_TRUE(moved.ok());
  EXPECT_NEAR(moved->actions[0].pose.translation_m.x(), 0.5 + bias[0].item<float>(), 1e-5);
}

TEST(TorchScriptTest, AModuleOfTheWrongShapeIsRefusedNamingTheShapes) {
  const std::string module = ModuleBytes("def forward(self, x):\n  return x[:, :5]\n");
  absl::StatusOr<std::string> artifact = WrapTorchScript(module, Spec().dump(), "");
  ASSERT_FALSE(artifact.ok());
  EXPECT_EQ(artifact.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(artifact.status().message().find("returns a [1, 5] tensor"), std::string::npos)
      << artifact.status();
  EXPECT_NE(artifact.status().message().find("[1, 20]"), std::string::npos) << artifact.status();

  const std::string failing = ModuleBytes("def forward(self, x):\n  return x.view(7, 7)\n");
  EXPECT_EQ(WrapTorchScript(failing, Spec().dump(), "").status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(TorchScriptTest, TruncatedOrForeignBytesAreNotTorchScript) {
  const std::string good = GoodModule();
  for (const std::string& bytes :
       {good.substr(0, good.size() / 2), std::string("not a model"), std::string()}) {
    absl::StatusOr<std::string> artifact = WrapTorchScript(bytes, Spec().dump(), "");
    ASSERT_FALSE(artifact.ok());
    EXPECT_EQ(artifact.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(artifact.status().message().find("not a TorchScript module"), std::string::npos)
        << artifact.status();
  }
}

TEST(TorchScriptTest, ASpecThatDoesNotDescribeTheModuleIsRefused) {
  nlohmann::json no_normalisation = Spec();
  no_normalisation.erase("normalization");
  absl::Status status = WrapTorchScript(GoodModule(), no_normalisation.dump(), "").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("import spec"), std::string::npos) << status;

  nlohmann::json short_range = Spec();
  short_range["normalization"]["action_min"] = std::vector<float>(6, 0.0f);
  EXPECT_EQ(WrapTorchScript(GoodModule(), short_range.dump(), "").status().code(),
            absl::StatusCode::kInvalidArgument);

  nlohmann::json no_task = Spec();
  no_task.erase("task");
  EXPECT_EQ(WrapTorchScript(GoodModule(), no_task.dump(), "").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(WrapTorchScript(GoodModule(), no_task.dump(), "wipe").ok());

  EXPECT_EQ(WrapTorchScript(GoodModule(), "{not json", "").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TorchScriptTest, AnArmThatProvidesOtherFeaturesRefusesTheArtifact) {
  absl::StatusOr<std::string> artifact = WrapTorchScript(GoodModule(), Spec().dump(), "");
  ASSERT_TRUE(artifact.ok());
  ExpectedSpec other = ArmSpec();
  other.image_feature_count = kFeatures + 1;
  EXPECT_EQ(LoadPolicy(*artifact, other).status().code(), absl::StatusCode::kFailedPrecondition);
  other = ArmSpec();
  other.model = "mlp";
  EXPECT_EQ(LoadPolicy(*artifact, other).status().code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace drc::policy
