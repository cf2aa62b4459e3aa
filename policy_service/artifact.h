#ifndef DRC_POLICY_SERVICE_ARTIFACT_H_
#define DRC_POLICY_SERVICE_ARTIFACT_H_

// The versioned, self-checking policy artifact: what drc-policy returns, drc-server stores and
// every arm loads. No torch here: the server and tools read and verify artifacts without it.
//
// Byte layout (integers little-endian):
//   "DRCPOLv1"                         8 bytes, magic and container revision
//   metadata_length                    uint64
//   payload_length                     uint64
//   metadata                           UTF-8 JSON (ArtifactMetadata, see docs/policy.md)
//   payload                            the model weights (torch::save of the network), or for
//                                      model "torchscript" the module as torch.jit.save wrote it
//   sha256                             32 bytes over everything before it
// The metadata also carries the sha256 of the payload alone ("payload_sha256"), so a weights
// blob can be checked apart from its container. Any changed byte makes the artifact fail with
// DATA_LOSS.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "policy_service/policy.h"

namespace drc::policy {

// Network shape and observation layout of a learned model. Training fills it from
// TrainingOptions; inference rebuilds the same network from it.
struct ModelConfig {
  // Observation frames (1 or 2) and the step gap between them (the paper's "two frames"; the
  // gap equals the action horizon because the arm infers once per executed sub-chunk).
  int history = 2;
  int history_lag = 8;
  // Width of the hidden layers, residual blocks of the denoiser (hidden layers of the mlp), and
  // width of the observation/timestep conditioning embedding.
  // The defaults (about 151k parameters for the diffusion denoiser on 20 features, 55k for the
  // mlp) keep 1500 epochs on 20 demos of 400 steps near 5 minutes on two cores.
  int hidden_dim = 128;
  int blocks = 2;
  int condition_dim = 64;
  // Diffusion only: DDPM timesteps in training, DDIM steps in inference.
  int train_timesteps = 100;
  int inference_steps = 10;
  // Diffusion only: what the denoiser predicts, "sample" (the clean chunk) or "epsilon" (the
  // noise); both are DDPM-trained and DDIM-sampled. "sample" learns the reaching test's motion
  // within its small epoch budget where "epsilon" does not (docs/policy.md).
  std::string prediction = "sample";
  // Decay bound of the exponential moving average of the weights that the artifact stores
  // (0 = no averaging; see docs/policy.md).
  double ema_max_decay = 0.9999;
  // Where the predicted target positions are expressed: kBaseFrame (the arm's base frame, as
  // the steps store them) or kGripperFrame (relative to the measured gripper position of the
  // observation's current frame: the network predicts target - gripper, inference adds the
  // gripper back; rotation and opening stay absolute). In the gripper frame a few millimetres
  // of lead toward a surface is a tenth of the normalised range, not a hundredth
  // (docs/policy.md). Artifacts written before 2026-12-24 have none: the base frame.
  std::string action_frame = "base";
};

inline constexpr char kBaseFrame[] = "base";
inline constexpr char kGripperFrame[] = "gripper";

// Whether `frame` names an action frame (kBaseFrame or kGripperFrame).
bool IsActionFrame(const std::string& frame);

// Per-dimension min-max statistics; models see values mapped to [-1, 1].
struct Normalization {
  // FrameDim(image_feature_count) entries each (one observation frame).
  std::vector<float> observation_min;
  std::vector<float> observation_max;
  // kActionDim entries each.
  std::vector<float> action_min;
  std::vector<float> action_max;
  // Where the diffusion sampler clips each normalised action dimension (kActionDim entries each,
  // or both empty for [-1, 1]: a policy trained from scratch, and artifacts written before
  // 2026-12-23). A warm start keeps the parent's normalisation, which maps new data outside the
  // parent's range beyond [-1, 1]; an update that trains widens its parent's box to cover its
  // training data there, so the corrections that reach outside the demonstrations' range (a
  // stain further left than any demonstrated one) can be learned (docs/policy.md).
  std::vector<float> sample_min;
  std::vector<float> sample_max;
};

struct ArtifactMetadata {
  // Container metadata revision; this code reads 1.
  int format_version = 1;
  std::string version;
  std::string parent_version;
  std::string task;
  std::string job_id;
  PolicySpec spec;
  ModelConfig model_config;
  Normalization normalization;
  std::vector<std::string> demo_episode_ids;
  std::vector<std::string> corrected_episode_ids;
  // Mean training loss of each epoch, in order.
  std::vector<double> loss_curve;
  uint64_t seed = 0;
  int epochs = 0;
  int batch_size = 0;
  double learning_rate = 0.0;
  double train_seconds = 0.0;
  int64_t train_samples = 0;
  // Filled by EncodeArtifact.
  std::string payload_sha256;
};

struct Artifact {
  ArtifactMetadata metadata;
  std::string payload;
};

// Serialises metadata and payload; sets metadata.payload_sha256 in the written copy.
std::string EncodeArtifact(const ArtifactMetadata& metadata, std::string_view payload);

// Parses and verifies an artifact. DATA_LOSS when the bytes are truncated, not an artifact, or
// fail a checksum; INVALID_ARGUMENT when the (intact) metadata is malformed or of an unknown
// revision, model or shape.
absl::StatusOr<Artifact> DecodeArtifact(std::string_view bytes);

// What the loading side can run. Empty strings accept anything.
struct ExpectedSpec {
  // The feature count the arm provides, and the chunk it executes from.
  int image_feature_count = 0;
  int prediction_horizon = 16;
  int action_dim = 7;
  // "diffusion", "mlp" or "torchscript"; "" accepts any.
  std::string model;
  // The version the arm was told to expect; "" accepts any.
  std::string version;
};

// FAILED_PRECONDITION, naming the field, when the artifact does not fit `expected`.
absl::Status CheckSpec(const ArtifactMetadata& metadata, const ExpectedSpec& expected);

}  // namespace drc::policy

#endif  // DRC_POLICY_SERVICE_ARTIFACT_H_
