#include "policy_service/torchscript_import.h"

#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "policy_service/artifact.h"
#include "policy_service/dataset.h"
#include "policy_service/learned_policy.h"

namespace drc::policy {
namespace {

// Throws nlohmann::json::exception on a missing or mistyped field.
ArtifactMetadata MetadataFromSpec(const nlohmann::json& spec, const std::string& task) {
  ArtifactMetadata m;
  m.task = task.empty() ? spec.at("task").get<std::string>() : task;
  m.job_id = "import";
  m.spec.model = "torchscript";
  m.spec.image_feature_count = spec.at("image_feature_count").get<int>();
  m.spec.prediction_horizon = spec.at("prediction_horizon").get<int>();
  m.spec.action_dim = spec.value("action_dim", kActionDim);
  m.model_config.history = spec.at("history").get<int>();
  m.model_config.history_lag = spec.at("history_lag").get<int>();
  const nlohmann::json& n = spec.at("normalization");
  m.normalization.observation_min = n.at("observation_min").get<std::vector<float>>();
  m.normalization.observation_max = n.at("observation_max").get<std::vector<float>>();
  m.normalization.action_min = n.at("action_min").get<std::vector<float>>();
  m.normalization.action_max = n.at("action_max").get<std::vector<float>>();
  m.epochs = spec.value("epochs", 0);
  m.seed = spec.value("seed", uint64_t{0});
  m.loss_curve = spec.value("loss_curve", std::vector<double>{});
  return m;
}

}  // namespace

absl::StatusOr<std::string> WrapTorchScript(std::string_view module_bytes,
                                            std::string_view spec_json, const std::string& task) {
  ArtifactMetadata metadata;
  try {
    metadata = MetadataFromSpec(nlohmann::json::parse(spec_json), task);
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("import spec: ", e.what()));
  }
  if (metadata.task.empty()) return absl::InvalidArgumentError("import spec: the task is empty");
  const std::string artifact = EncodeArtifact(metadata, module_bytes);
  // Decoding checks the metadata as any reader of the artifact will (shapes, ranges).
  DRC_RETURN_IF_ERROR(DecodeArtifact(artifact).status());
  ExpectedSpec expected;
  expected.image_feature_count = metadata.spec.image_feature_count;
  expected.prediction_horizon = metadata.spec.prediction_horizon;
  expected.action_dim = metadata.spec.action_dim;
  expected.model = "torchscript";
  DRC_RETURN_IF_ERROR(LoadPolicy(artifact, expected).status());
  return artifact;
}

}  // namespace drc::policy
