#include "policy_service/artifact.h"

#include <array>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "common/sha256.h"
#include "core/status_macros.h"
#include "policy_service/dataset.h"

namespace drc::policy {
namespace {

constexpr std::string_view kMagic = "DRCPOLv1";
constexpr size_t kHeaderBytes = 8 + 8 + 8;
constexpr size_t kDigestBytes = common::kSha256Bytes;
constexpr int kFormatVersion = 1;

void PutU64(std::string& out, uint64_t value) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

uint64_t GetU64(std::string_view bytes, size_t at) {
  uint64_t value = 0;
  for (int i = 0; i < 8; ++i) {
    value |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  }
  return value;
}

nlohmann::json ToJson(const ArtifactMetadata& m) {
  const ModelConfig& c = m.model_config;
  const Normalization& n = m.normalization;
  return nlohmann::json{
      {"format_version", m.format_version},
      {"version", m.version},
      {"parent_version", m.parent_version},
      {"task", m.task},
      {"job_id", m.job_id},
      {"spec",
       {{"model", m.spec.model},
        {"image_feature_count", m.spec.image_feature_count},
        {"prediction_horizon", m.spec.prediction_horizon},
        {"action_dim", m.spec.action_dim}}},
      {"model_config",
       {{"history", c.history},
        {"history_lag", c.history_lag},
        {"hidden_dim", c.hidden_dim},
        {"blocks", c.blocks},
        {"condition_dim", c.condition_dim},
        {"train_timesteps", c.train_timesteps},
        {"inference_steps", c.inference_steps},
        {"prediction", c.prediction},
        {"ema_max_decay", c.ema_max_decay},
        {"action_frame", c.action_frame}}},
      {"normalization",
       {{"observation_min", n.observation_min},
        {"observation_max", n.observation_max},
        {"action_min", n.action_min},
        {"action_max", n.action_max},
        {"sample_min", n.sample_min},
        {"sample_max", n.sample_max}}},
      {"demo_episode_ids", m.demo_episode_ids},
      {"corrected_episode_ids", m.corrected_episode_ids},
      {"loss_curve", m.loss_curve},
      {"seed", m.seed},
      {"epochs", m.epochs},
      {"batch_size", m.batch_size},
      {"learning_rate", m.learning_rate},
      {"train_seconds", m.train_seconds},
      {"train_samples", m.train_samples},
      {"payload_sha256", m.payload_sha256},
  };
}

// Throws nlohmann::json::exception on a missing or mistyped field; the caller turns that into
// INVALID_ARGUMENT.
ArtifactMetadata FromJson(const nlohmann::json& j) {
  ArtifactMetadata m;
  m.format_version = j.at("format_version").get<int>();
  m.version = j.at("version").get<std::string>();
  m.parent_version = j.at("parent_version").get<std::string>();
  m.task = j.at("task").get<std::string>();
  m.job_id = j.at("job_id").get<std::string>();
  const nlohmann::json& spec = j.at("spec");
  m.spec.model = spec.at("model").get<std::string>();
  m.spec.image_feature_count = spec.at("image_feature_count").get<int>();
  m.spec.prediction_horizon = spec.at("prediction_horizon").get<int>();
  m.spec.action_dim = spec.at("action_dim").get<int>();
  const nlohmann::json& c = j.at("model_config");
  m.model_config.history = c.at("history").get<int>();
  m.model_config.history_lag = c.at("history_lag").get<int>();
  m.model_config.hidden_dim = c.at("hidden_dim").get<int>();
  m.model_config.blocks = c.at("blocks").get<int>();
  m.model_config.condition_dim = c.at("condition_dim").get<int>();
  m.model_config.train_timesteps = c.at("train_timesteps").get<int>();
  m.model_config.inference_steps = c.at("inference_steps").get<int>();
  m.model_config.prediction = c.at("prediction").get<std::string>();
  m.model_config.ema_max_decay = c.at("ema_max_decay").get<double>();
  m.model_config.action_frame = c.value("action_frame", std::string(kBaseFrame));
  const nlohmann::json& n = j.at("normalization");
  m.normalization.observation_min = n.at("observation_min").get<std::vector<float>>();
  m.normalization.observation_max = n.at("observation_max").get<std::vector<float>>();
  m.normalization.action_min = n.at("action_min").get<std::vector<float>>();
  m.normalization.action_max = n.at("action_max").get<std::vector<float>>();
  // Absent from artifacts written before 2026-12-23: the [-1, 1] box.
  m.normalization.sample_min = n.value("sample_min", std::vector<float>{});
  m.normalization.sample_max = n.value("sample_max", std::vector<float>{});
  m.demo_episode_ids = j.at("demo_episode_ids").get<std::vector<std::string>>();
  m.corrected_episode_ids = j.at("corrected_episode_ids").get<std::vector<std::string>>();
  m.loss_curve = j.at("loss_curve").get<std::vector<double>>();
  m.seed = j.at("seed").get<uint64_t>();
  m.epochs = j.at("epochs").get<int>();
  m.batch_size = j.at("batch_size").get<int>();
  m.learning_rate = j.at("learning_rate").get<double>();
  m.train_seconds = j.at("train_seconds").get<double>();
  m.train_samples = j.at("train_samples").get<int64_t>();
  m.payload_sha256 = j.at("payload_sha256").get<std::string>();
  return m;
}

absl::Status ValidateMetadata(const ArtifactMetadata& m) {
  if (m.format_version != kFormatVersion) {
    return absl::InvalidArgumentError(absl::StrCat("artifact metadata revision ", m.format_version,
                                                   " is not supported (", kFormatVersion, " is)"));
  }
  if (m.spec.model != "diffusion" && m.spec.model != "mlp" && m.spec.model != "torchscript") {
    return absl::InvalidArgumentError(
        absl::StrCat("artifact holds an unknown model \"", m.spec.model, "\""));
  }
  if (m.spec.action_dim != kActionDim || m.spec.prediction_horizon < 1 ||
      m.spec.prediction_horizon > core::kMaxPredictionHorizon || m.spec.image_feature_count < 0 ||
      m.spec.image_feature_count > core::kMaxImageFeatures) {
    return absl::InvalidArgumentError(
        absl::StrCat("artifact spec out of range: action_dim ", m.spec.action_dim, ", horizon ",
                     m.spec.prediction_horizon, ", image features ", m.spec.image_feature_count));
  }
  const ModelConfig& c = m.model_config;
  if (c.history < 1 || c.history > 2 || c.history_lag < 1 || c.hidden_dim < 1 || c.blocks < 1 ||
      c.condition_dim < 1 || c.train_timesteps < 1 || c.inference_steps < 1 ||
      c.inference_steps > c.train_timesteps ||
      (c.prediction != "epsilon" && c.prediction != "sample") || !(c.ema_max_decay >= 0.0) ||
      c.ema_max_decay >= 1.0) {
    return absl::InvalidArgumentError("artifact model_config out of range");
  }
  if (!IsActionFrame(c.action_frame)) {
    return absl::InvalidArgumentError(
        absl::StrCat("artifact action_frame \"", c.action_frame, "\" is not base or gripper"));
  }
  const size_t frame = FrameDim(m.spec.image_feature_count);
  const Normalization& n = m.normalization;
  if (n.observation_min.size() != frame || n.observation_max.size() != frame ||
      n.action_min.size() != static_cast<size_t>(kActionDim) ||
      n.action_max.size() != static_cast<size_t>(kActionDim)) {
    return absl::InvalidArgumentError("artifact normalisation does not match its spec");
  }
  if (n.sample_min.size() != n.sample_max.size() ||
      (!n.sample_min.empty() && n.sample_min.size() != static_cast<size_t>(kActionDim))) {
    return absl::InvalidArgumentError("artifact sample box does not match its spec");
  }
  for (size_t i = 0; i < n.sample_min.size(); ++i) {
    if (!(n.sample_min[i] <= -1.0f && n.sample_max[i] >= 1.0f) || !std::isfinite(n.sample_min[i]) ||
        !std::isfinite(n.sample_max[i])) {
      return absl::InvalidArgumentError("artifact sample box must be finite and contain [-1, 1]");
    }
  }
  return absl::OkStatus();
}

}  // namespace

bool IsActionFrame(const std::string& frame) {
  return frame == kBaseFrame || frame == kGripperFrame;
}

std::string EncodeArtifact(const ArtifactMetadata& metadata, std::string_view payload) {
  ArtifactMetadata written = metadata;
  written.payload_sha256 = common::Sha256Hex(payload);
  const std::string json = ToJson(written).dump();
  std::string out;
  out.reserve(kHeaderBytes + json.size() + payload.size() + kDigestBytes);
  out.append(kMagic);
  PutU64(out, json.size());
  PutU64(out, payload.size());
  out.append(json);
  out.append(payload);
  const auto digest = common::Sha256Digest(out);
  out.append(reinterpret_cast<const char*>(digest.data()), digest.size());
  return out;
}

absl::StatusOr<Artifact> DecodeArtifact(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes + kDigestBytes) {
    return absl::DataLossError(absl::StrCat("policy artifact truncated: ", bytes.size(), " bytes"));
  }
  if (bytes.substr(0, kMagic.size()) != kMagic) {
    return absl::DataLossError("not a drc policy artifact (bad magic)");
  }
  const std::string_view body = bytes.substr(0, bytes.size() - kDigestBytes);
  const auto digest = common::Sha256Digest(body);
  if (std::memcmp(digest.data(), bytes.data() + body.size(), kDigestBytes) != 0) {
    return absl::DataLossError("policy artifact checksum mismatch (corrupt or truncated)");
  }
  const uint64_t metadata_length = GetU64(bytes, 8);
  const uint64_t payload_length = GetU64(bytes, 16);
  if (metadata_length > body.size() || payload_length > body.size() ||
      kHeaderBytes + metadata_length + payload_length != body.size()) {
    return absl::DataLossError("policy artifact section lengths do not add up");
  }
  Artifact artifact;
  const std::string_view json_text = body.substr(kHeaderBytes, metadata_length);
  try {
    artifact.metadata = FromJson(nlohmann::json::parse(json_text));
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("policy artifact metadata: ", e.what()));
  }
  DRC_RETURN_IF_ERROR(ValidateMetadata(artifact.metadata));
  artifact.payload = std::string(body.substr(kHeaderBytes + metadata_length, payload_length));
  if (common::Sha256Hex(artifact.payload) != artifact.metadata.payload_sha256) {
    return absl::DataLossError("policy artifact payload sha256 does not match its metadata");
  }
  return artifact;
}

absl::Status CheckSpec(const ArtifactMetadata& metadata, const ExpectedSpec& expected) {
  const PolicySpec& spec = metadata.spec;
  const std::string name = metadata.version.empty() ? "the policy" : "policy " + metadata.version;
  if (!expected.version.empty() && metadata.version != expected.version) {
    return absl::FailedPreconditionError(absl::StrCat("artifact is version \"", metadata.version,
                                                      "\", expected \"", expected.version, "\""));
  }
  if (!expected.model.empty() && spec.model != expected.model) {
    return absl::FailedPreconditionError(
        absl::StrCat(name, " is a ", spec.model, " model, expected ", expected.model));
  }
  if (spec.image_feature_count != expected.image_feature_count) {
    return absl::FailedPreconditionError(absl::StrCat(name, " reads ", spec.image_feature_count,
                                                      " image features, this arm provides ",
                                                      expected.image_feature_count));
  }
  if (spec.prediction_horizon != expected.prediction_horizon) {
    return absl::FailedPreconditionError(absl::StrCat(name, " predicts ", spec.prediction_horizon,
                                                      "-step chunks, expected ",
                                                      expected.prediction_horizon));
  }
  if (spec.action_dim != expected.action_dim) {
    return absl::FailedPreconditionError(absl::StrCat(
        name, " outputs ", spec.action_dim, "-D actions, expected ", expected.action_dim));
  }
  return absl::OkStatus();
}

}  // namespace drc::policy
