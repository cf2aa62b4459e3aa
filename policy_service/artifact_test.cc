#include "policy_service/artifact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "common/sha256.h"
#include "policy_service/dataset.h"

namespace drc::policy {
namespace {

ArtifactMetadata SampleMetadata() {
  ArtifactMetadata m;
  m.version = "v7";
  m.parent_version = "v6";
  m.task = "harvest";
  m.job_id = "job-3";
  m.spec = PolicySpec{
      .model = "diffusion", .image_feature_count = 2, .prediction_horizon = 16, .action_dim = 7};
  m.model_config.hidden_dim = 64;
  m.model_config.action_frame = kGripperFrame;
  m.normalization.observation_min = std::vector<float>(FrameDim(2), -1.5f);
  m.normalization.observation_max = std::vector<float>(FrameDim(2), 2.25f);
  m.normalization.action_min = std::vector<float>(kActionDim, 0.125f);
  m.normalization.action_max = std::vector<float>(kActionDim, 0.75f);
  m.normalization.sample_min = std::vector<float>(kActionDim, -1.0f);
  m.normalization.sample_min[0] = -1.75f;
  m.normalization.sample_max = std::vector<float>(kActionDim, 1.25f);
  m.demo_episode_ids = {"a-1", "a-2"};
  m.corrected_episode_ids = {"b-1"};
  m.loss_curve = {0.9, 0.5, 0.123456789012345};
  m.seed = 18446744073709551615ull;
  m.epochs = 3;
  m.batch_size = 256;
  m.learning_rate = 1e-3;
  m.train_seconds = 1.5;
  m.train_samples = 1200;
  return m;
}

TEST(ArtifactTest, RoundTripKeepsEveryField) {
  const ArtifactMetadata m = SampleMetadata();
  const std::string payload(
      "weights\0with\xff"
      "binary",
      19);
  const std::string bytes = EncodeArtifact(m, payload);
  absl::StatusOr<Artifact> decoded = DecodeArtifact(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  const ArtifactMetadata& d = decoded->metadata;
  EXPECT_EQ(decoded->payload, payload);
  EXPECT_EQ(d.payload_sha256, common::Sha256Hex(payload));
  EXPECT_EQ(d.version, "v7");
  EXPECT_EQ(d.parent_version, "v6");
  EXPECT_EQ(d.task, "harvest");
  EXPECT_EQ(d.job_id, "job-3");
  EXPECT_EQ(d.spec.model, "diffusion");
  EXPECT_EQ(d.spec.image_feature_count, 2);
  EXPECT_EQ(d.model_config.hidden_dim, 64);
  EXPECT_EQ(d.model_config.action_frame, "gripper");
  EXPECT_EQ(d.normalization.observation_min, m.normalization.observation_min);
  EXPECT_EQ(d.normalization.action_max, m.normalization.action_max);
  EXPECT_EQ(d.normalization.sample_min, m.normalization.sample_min);
  EXPECT_EQ(d.normalization.sample_max, m.normalization.sample_max);
  EXPECT_EQ(d.demo_episode_ids, m.demo_episode_ids);
  EXPECT_EQ(d.corrected_episode_ids, m.corrected_episode_ids);
  EXPECT_EQ(d.loss_curve, m.loss_curve);
  EXPECT_EQ(d.seed, m.seed);
  EXPECT_EQ(d.epochs, 3);
  EXPECT_EQ(d.batch_size, 256);
  EXPECT_EQ(d.train_samples, 1200);
}

TEST(ArtifactTest, EverySingleCorruptedByteIsRefusedAsDataLoss) {
  const std::string bytes = EncodeArtifact(SampleMetadata(), std::string(300, 'w'));
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string corrupt = bytes;
    corrupt[i] = static_cast<char>(corrupt[i] ^ 0x01);
    const absl::Status status = DecodeArtifact(corrupt).status();
    ASSERT_EQ(status.code(), absl::StatusCode::kDataLoss) << "byte " << i << ": " << status;
  }
}

TEST(ArtifactTest, TruncatedOrForeignBytesAreRefused) {
  const std::string bytes = EncodeArtifact(SampleMetadata(), "payload");
  EXPECT_EQ(DecodeArtifact(bytes.substr(0, bytes.size() - 1)).status().code(),
            absl::StatusCode::kDataLoss);
  EXPECT_EQ(DecodeArtifact("").status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(DecodeArtifact(std::string(100, 'x')).status().code(), absl::StatusCode::kDataLoss);
}

TEST(ArtifactTest, IntactButMalformedMetadataIsInvalidArgument) {
  ArtifactMetadata m = SampleMetadata();
  m.spec.model = "transformer";
  EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
            absl::StatusCode::kInvalidArgument);
  m = SampleMetadata();
  m.normalization.action_min.pop_back();
  EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
            absl::StatusCode::kInvalidArgument);
  // A sample box must give every action dimension a finite range that contains [-1, 1].
  for (const auto& [dimension, low, high] : std::vector<std::tuple<size_t, float, float>>{
           {0, -0.5f, 1.0f}, {3, -1.0f, 0.9f}, {6, -1.0f, INFINITY}}) {
    m = SampleMetadata();
    m.normalization.sample_min[dimension] = low;
    m.normalization.sample_max[dimension] = high;
    EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
              absl::StatusCode::kInvalidArgument)
        << dimension;
  }
  m = SampleMetadata();
  m.normalization.sample_max.pop_back();
  EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
            absl::StatusCode::kInvalidArgument);
  m = SampleMetadata();
  m.model_config.action_frame = "camera";
  EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
            absl::StatusCode::kInvalidArgument);
  m = SampleMetadata();
  m.format_version = 2;
  EXPECT_EQ(DecodeArtifact(EncodeArtifact(m, "p")).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ArtifactTest, SpecMismatchIsFailedPrecondition) {
  const ArtifactMetadata m = SampleMetadata();
  ExpectedSpec expected;
  expected.image_feature_count = 2;
  EXPECT_TRUE(CheckSpec(m, expected).ok());
  expected.model = "diffusion";
  expected.version = "v7";
  EXPECT_TRUE(CheckSpec(m, expected).ok());

  ExpectedSpec features = expected;
  features.image_feature_count = 20;
  const absl::Status status = CheckSpec(m, features);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(status.message().find("reads 2 image features, this arm provides 20"),
            std::string::npos)
      << status;
  ExpectedSpec horizon = expected;
  horizon.prediction_horizon = 8;
  EXPECT_EQ(CheckSpec(m, horizon).code(), absl::StatusCode::kFailedPrecondition);
  ExpectedSpec model = expected;
  model.model = "mlp";
  EXPECT_EQ(CheckSpec(m, model).code(), absl::StatusCode::kFailedPrecondition);
  ExpectedSpec version = expected;
  version.version = "v8";
  EXPECT_EQ(CheckSpec(m, version).code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace drc::policy
