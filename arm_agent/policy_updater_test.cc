#include "arm_agent/policy_updater.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "arm_agent/counting_policy_for_test.h"
#include "common/sha256.h"
#include "policy_service/artifact.h"

namespace drc::arm {
namespace {

std::vector<drc::v1::PolicyChunk> Chunks(const std::string& version, const std::string& bytes) {
  std::vector<drc::v1::PolicyChunk> chunks;
  for (size_t offset = 0; offset < bytes.size(); offset += 4) {
    drc::v1::PolicyChunk& chunk = chunks.emplace_back();
    chunk.set_version(version);
    chunk.set_offset(offset);
    chunk.set_data(bytes.substr(offset, 4));
    chunk.set_total_bytes(bytes.size());
    chunk.set_sha256_hex(common::Sha256Hex(bytes));
  }
  return chunks;
}

class PolicyUpdaterTest : public ::testing::Test {
 protected:
  // Loads an artifact whose bytes are the version it carries.
  PolicyUpdater MakeUpdater() {
    return PolicyUpdater(
        [](const std::string& bytes) -> absl::StatusOr<std::unique_ptr<policy::Policy>> {
          return std::make_unique<CountingPolicy>(bytes);
        },
        &policies_, [this](const std::string& version) { announced_.push_back(version); },
        [this](drc::v1::PolicyAck ack) { acks_.push_back(std::move(ack)); });
  }

  PolicyHandover policies_{nullptr};
  std::vector<std::string> announced_;
  std::vector<drc::v1::PolicyAck> acks_;
};

TEST_F(PolicyUpdaterTest, AVerifiedPushIsOfferedAnnouncedAndAcknowledged) {
  PolicyUpdater updater = MakeUpdater();
  for (const drc::v1::PolicyChunk& chunk : Chunks("v2-abc", "v2-abc")) updater.OnChunk(chunk);
  updater.Join();
  ASSERT_TRUE(policies_.has_policy());
  EXPECT_EQ(policies_.Newest()->version(), "v2-abc");
  EXPECT_EQ(announced_, std::vector<std::string>{"v2-abc"});
  ASSERT_EQ(acks_.size(), 1u);
  EXPECT_TRUE(acks_[0].accepted());
  EXPECT_EQ(acks_[0].version(), "v2-abc");
}

TEST_F(PolicyUpdaterTest, APolicyCarryingAnotherVersionIsRefused) {
  PolicyUpdater updater = MakeUpdater();
  for (const drc::v1::PolicyChunk& chunk : Chunks("v3", "v2-abc")) updater.OnChunk(chunk);
  updater.Join();
  EXPECT_FALSE(policies_.has_policy());
  EXPECT_TRUE(announced_.empty());
  ASSERT_EQ(acks_.size(), 1u);
  EXPECT_FALSE(acks_[0].accepted());
  EXPECT_EQ(acks_[0].error(), "artifact carries version 'v2-abc', pushed as 'v3'");
}

TEST_F(PolicyUpdaterTest, ABadChecksumIsRefusedOnTheReaderThreadWithoutALoad) {
  PolicyUpdater updater = MakeUpdater();
  std::vector<drc::v1::PolicyChunk> chunks = Chunks("v2", "v2");
  chunks.back().set_sha256_hex(common::Sha256Hex("something else"));
  for (const drc::v1::PolicyChunk& chunk : chunks) updater.OnChunk(chunk);
  // No Join(): the refusal is immediate.
  ASSERT_EQ(acks_.size(), 1u);
  EXPECT_FALSE(acks_[0].accepted());
  EXPECT_FALSE(policies_.has_policy());
}

TEST_F(PolicyUpdaterTest, AnArmWithoutALoaderRefusesEveryPush) {
  PolicyUpdater updater(
      nullptr, &policies_, [this](const std::string& version) { announced_.push_back(version); },
      [this](drc::v1::PolicyAck ack) { acks_.push_back(std::move(ack)); });
  for (const drc::v1::PolicyChunk& chunk : Chunks("v2", "v2")) updater.OnChunk(chunk);
  updater.Join();
  ASSERT_EQ(acks_.size(), 1u);
  EXPECT_FALSE(acks_[0].accepted());
  EXPECT_EQ(acks_[0].error(), "this arm cannot load learned policies");
}

}  // namespace
}  // namespace drc::arm
