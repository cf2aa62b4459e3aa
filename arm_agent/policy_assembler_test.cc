#include "arm_agent/policy_assembler.h"

#include <gtest/gtest.h>

#include "common/sha256.h"
#include "policy_service/artifact.h"

namespace drc::arm {
namespace {

std::vector<drc::v1::PolicyChunk> Split(const std::string& version, const std::string& bytes,
                                        size_t chunk_size, const std::string& sha) {
  std::vector<drc::v1::PolicyChunk> chunks;
  for (size_t offset = 0; offset < bytes.size(); offset += chunk_size) {
    drc::v1::PolicyChunk chunk;
    chunk.set_version(version);
    chunk.set_offset(offset);
    chunk.set_data(bytes.substr(offset, chunk_size));
    chunk.set_total_bytes(bytes.size());
    chunk.set_sha256_hex(sha);
    chunks.push_back(chunk);
  }
  return chunks;
}

const std::string kBytes(10000, 'x');

TEST(PolicyAssemblerTest, ReassemblesAndVerifies) {
  PolicyAssembler assembler;
  auto chunks = Split("v1", kBytes, 3000, common::Sha256Hex(kBytes));
  for (size_t i = 0; i + 1 < chunks.size(); ++i) {
    auto out = assembler.Add(chunks[i]);
    ASSERT_TRUE(out.ok());
    EXPECT_FALSE(out->has_value());
  }
  auto done = assembler.Add(chunks.back());
  ASSERT_TRUE(done.ok());
  ASSERT_TRUE(done->has_value());
  EXPECT_EQ((*done)->version, "v1");
  EXPECT_EQ((*done)->bytes, kBytes);
}

TEST(PolicyAssemblerTest, RefusesAChecksumMismatch) {
  PolicyAssembler assembler;
  std::string corrupted = kBytes;
  corrupted[1234] = 'y';
  auto chunks = Split("v1", corrupted, 4000, common::Sha256Hex(kBytes));
  absl::StatusOr<std::optional<AssembledPolicy>> out;
  for (const auto& chunk : chunks) out = assembler.Add(chunk);
  EXPECT_EQ(out.status().code(), absl::StatusCode::kDataLoss);
}

TEST(PolicyAssemblerTest, RefusesAGapAndRecoversOnANewPush) {
  PolicyAssembler assembler;
  auto chunks = Split("v2", kBytes, 3000, common::Sha256Hex(kBytes));
  ASSERT_TRUE(assembler.Add(chunks[0]).ok());
  EXPECT_EQ(assembler.Add(chunks[2]).status().code(), absl::StatusCode::kInvalidArgument);
  absl::StatusOr<std::optional<AssembledPolicy>> out;
  for (const auto& chunk : chunks) out = assembler.Add(chunk);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->has_value());
}

TEST(PolicyAssemblerTest, RefusesAbsurdSizes) {
  PolicyAssembler assembler;
  drc::v1::PolicyChunk chunk;
  chunk.set_version("v3");
  chunk.set_total_bytes(PolicyAssembler::kMaxArtifactBytes + 1);
  EXPECT_FALSE(assembler.Add(chunk).ok());
}

}  // namespace
}  // namespace drc::arm
