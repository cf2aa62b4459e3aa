#include "arm_agent/spool.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <set>

namespace drc::arm {
namespace {

drc::v1::StepRecord Step(const std::string& episode, uint32_t index) {
  drc::v1::StepRecord step;
  step.set_episode_id(episode);
  step.set_step_index(index);
  step.mutable_offset()->set_dx_m(0.001 * index);
  return step;
}

drc::v1::StepAck Ack(const std::string& episode, uint32_t first, uint32_t last) {
  drc::v1::StepAck ack;
  drc::v1::StepRange* range = ack.add_ranges();
  range->set_episode_id(episode);
  range->set_first_step(first);
  range->set_last_step(last);
  return ack;
}

class SpoolFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("drc_spool_test_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db"))
                .string();
    Remove();
  }
  void TearDown() override { Remove(); }
  void Remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
  }
  std::string path_;
};

TEST(SpoolTest, AppendsAndReadsInOrder) {
  auto spool = *Spool::Open(":memory:");
  ASSERT_TRUE(spool->AppendSteps({Step("e1", 0), Step("e1", 1)}).ok());
  drc::v1::EpisodeEvent end;
  end.set_episode_id("e1");
  end.mutable_end()->set_score(1.0);
  ASSERT_TRUE(spool->AppendEpisodeEvent(end).ok());
  auto items = *spool->ReadAfter(0, 10);
  ASSERT_EQ(items.size(), 3u);
  EXPECT_TRUE(items[0].is_step);
  EXPECT_EQ(items[1].step.step_index(), 1u);
  EXPECT_FALSE(items[2].is_step);
  EXPECT_DOUBLE_EQ(items[2].event.end().score(), 1.0);
  EXPECT_EQ((*spool->ReadAfter(items[1].sequence, 10)).size(), 1u);
}

TEST(SpoolTest, ReappendingAStepIsIdempotent) {
  auto spool = *Spool::Open(":memory:");
  ASSERT_TRUE(spool->AppendSteps({Step("e1", 0)}).ok());
  ASSERT_TRUE(spool->AppendSteps({Step("e1", 0), Step("e1", 1)}).ok());
  EXPECT_EQ(*spool->PendingSteps(), 2);
}

TEST(SpoolTest, AckDeletesExactlyTheAcknowledgedSteps) {
  auto spool = *Spool::Open(":memory:");
  std::vector<drc::v1::StepRecord> steps;
  for (uint32_t i = 0; i < 10; ++i) steps.push_back(Step("e1", i));
  steps.push_back(Step("e2", 3));
  ASSERT_TRUE(spool->AppendSteps(steps).ok());
  ASSERT_TRUE(spool->Acknowledge(Ack("e1", 2, 5)).ok());
  std::set<uint32_t> left;
  const std::vector<SpooledItem> items = *spool->ReadAfter(0, 100);
  for (const SpooledItem& item : items) {
    if (item.step.episode_id() == "e1") left.insert(item.step.step_index());
  }
  EXPECT_EQ(left, (std::set<uint32_t>{0, 1, 6, 7, 8, 9}));
  EXPECT_EQ(*spool->PendingSteps(), 7);
}

TEST(SpoolTest, EpisodeEventsAreAcknowledgedSeparately) {
  auto spool = *Spool::Open(":memory:");
  drc::v1::EpisodeEvent start, end;
  start.set_episode_id("e1");
  start.mutable_start()->set_task("harvest");
  end.set_episode_id("e1");
  end.mutable_end()->set_score(0.5);
  ASSERT_TRUE(spool->AppendEpisodeEvent(start).ok());
  ASSERT_TRUE(spool->AppendEpisodeEvent(end).ok());
  drc::v1::StepAck ack;
  drc::v1::EpisodeEventAck* event = ack.add_episode_events();
  event->set_episode_id("e1");
  event->set_start(true);
  ASSERT_TRUE(spool->Acknowledge(ack).ok());
  auto items = *spool->ReadAfter(0, 10);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_TRUE(items[0].event.has_end());
}

// The arm dies between writing steps and receiving their ack: after a restart the steps are
// all still there to re-send, none twice, and an ack for them leaves nothing.
TEST_F(SpoolFileTest, KillBetweenWriteAndAckThenResend) {
  {
    auto spool = *Spool::Open(path_);
    std::vector<drc::v1::StepRecord> steps;
    for (uint32_t i = 0; i < 50; ++i) steps.push_back(Step("e1", i));
    ASSERT_TRUE(spool->AppendSteps(steps).ok());
    ASSERT_TRUE(spool->Acknowledge(Ack("e1", 0, 19)).ok());
    ASSERT_TRUE(spool->SetOpenEpisode("e1").ok());
    // Destroyed without further acks: the process "dies" here.
  }
  auto spool = *Spool::Open(path_);
  EXPECT_EQ(*spool->OpenEpisode(), "e1");
  auto items = *spool->ReadAfter(0, 1000);
  ASSERT_EQ(items.size(), 30u);
  std::set<uint32_t> indices;
  for (const SpooledItem& item : items) indices.insert(item.step.step_index());
  EXPECT_EQ(indices.size(), 30u);
  EXPECT_EQ(*indices.begin(), 20u);
  EXPECT_EQ(*indices.rbegin(), 49u);
  ASSERT_TRUE(spool->Acknowledge(Ack("e1", 20, 49)).ok());
  EXPECT_EQ(*spool->PendingItems(), 0);
}

drc::v1::StepAck Rejected(const std::string& episode, uint32_t index, const std::string& reason) {
  drc::v1::StepAck ack;
  drc::v1::RejectedStep* rejected = ack.add_rejected();
  rejected->set_episode_id(episode);
  rejected->set_step_index(index);
  rejected->set_reason(reason);
  return ack;
}

// A step the server rejects leaves the pending steps (so it is not sent again and the spool
// drains) for the quarantine, with the reason and the step as it was, and stays there.
TEST_F(SpoolFileTest, RejectedStepsMoveToTheQuarantineAndStayThere) {
  {
    auto spool = *Spool::Open(path_);
    std::vector<drc::v1::StepRecord> steps;
    for (uint32_t i = 0; i < 5; ++i) steps.push_back(Step("e1", i));
    ASSERT_TRUE(spool->AppendSteps(steps).ok());
    drc::v1::StepAck ack = Ack("e1", 0, 1);
    *ack.add_rejected() = Rejected("e1", 3, "offset.dx_m is not finite").rejected(0);
    ASSERT_TRUE(spool->Acknowledge(ack, 1234).ok());
    std::set<uint32_t> left;
    const std::vector<SpooledItem> items = *spool->ReadAfter(0, 100);
    for (const SpooledItem& item : items) left.insert(item.step.step_index());
    EXPECT_EQ(left, (std::set<uint32_t>{2, 4}));
    EXPECT_EQ(*spool->PendingSteps(), 2);
    EXPECT_EQ(*spool->QuarantinedItems(), 1);
    // A refusal of a step that is not pending (acknowledged, or never spooled) moves nothing.
    ASSERT_TRUE(spool->Acknowledge(Rejected("e1", 0, "late"), 1300).ok());
    ASSERT_TRUE(spool->Acknowledge(Rejected("e9", 0, "unknown"), 1300).ok());
    EXPECT_EQ(*spool->QuarantinedItems(), 1);
  }
  auto spool = *Spool::Open(path_);
  const std::vector<QuarantinedItem> quarantined = *spool->Quarantined();
  ASSERT_EQ(quarantined.size(), 1u);
  EXPECT_EQ(quarantined[0].episode_id, "e1");
  EXPECT_EQ(quarantined[0].step_index, 3u);
  EXPECT_EQ(quarantined[0].reason, "offset.dx_m is not finite");
  EXPECT_EQ(quarantined[0].quarantined_unix_ns, 1234);
  drc::v1::StepRecord kept;
  ASSERT_TRUE(kept.ParseFromString(quarantined[0].payload));
  EXPECT_DOUBLE_EQ(kept.offset().dx_m(), 0.003);
  EXPECT_EQ((*spool->ReadAfter(0, 100)).size(), 2u);
  ASSERT_TRUE(spool->Acknowledge(Ack("e1", 2, 4)).ok());
  EXPECT_EQ(*spool->PendingItems(), 0);
  EXPECT_EQ(*spool->QuarantinedItems(), 1);
}

// An episode event the server refuses for good leaves the pending items for the quarantine, with
// its reason, beside the steps; the other event of the episode stays pending.
TEST_F(SpoolFileTest, RejectedEpisodeEventsMoveToTheQuarantine) {
  {
    auto spool = *Spool::Open(path_);
    drc::v1::EpisodeEvent start, end;
    start.set_episode_id("e1");
    start.mutable_start()->set_task("harvest");
    end.set_episode_id("e1");
    end.mutable_end()->set_score(0.25);
    ASSERT_TRUE(spool->AppendEpisodeEvent(start).ok());
    ASSERT_TRUE(spool->AppendSteps({Step("e1", 0)}).ok());
    ASSERT_TRUE(spool->AppendEpisodeEvent(end).ok());
    drc::v1::StepAck ack = Rejected("e1", 0, "a step of arm b's episode");
    drc::v1::RejectedEpisodeEvent* refused = ack.add_rejected_episode_events();
    refused->set_episode_id("e1");
    refused->set_start(false);
    refused->set_reason("episode e1 belongs to arm b");
    ASSERT_TRUE(spool->Acknowledge(ack, 2000).ok());
    // Refusing an event that is not pending (already moved) moves nothing.
    ASSERT_TRUE(spool->Acknowledge(ack, 3000).ok());
    const std::vector<SpooledItem> left = *spool->ReadAfter(0, 10);
    ASSERT_EQ(left.size(), 1u);
    EXPECT_TRUE(left[0].event.has_start());
  }
  auto spool = *Spool::Open(path_);
  EXPECT_EQ(*spool->QuarantinedItems(), 2);
  const std::vector<QuarantinedItem> quarantined = *spool->Quarantined();
  ASSERT_EQ(quarantined.size(), 2u);
  const QuarantinedItem& event =
      quarantined[0].kind == QuarantinedItem::Kind::kEpisodeEnd ? quarantined[0] : quarantined[1];
  EXPECT_EQ(event.kind, QuarantinedItem::Kind::kEpisodeEnd);
  EXPECT_EQ(event.episode_id, "e1");
  EXPECT_EQ(event.reason, "episode e1 belongs to arm b");
  EXPECT_EQ(event.quarantined_unix_ns, 2000);
  drc::v1::EpisodeEvent kept;
  ASSERT_TRUE(kept.ParseFromString(event.payload));
  EXPECT_DOUBLE_EQ(kept.end().score(), 0.25);
}

// A spool written before the quarantine existed (schema version 1 without the table) opens,
// keeps its pending steps and quarantines.
TEST_F(SpoolFileTest, ASpoolFromBeforeTheQuarantineOpensAndQuarantines) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "CREATE TABLE spool_meta (key TEXT PRIMARY KEY, value INTEGER NOT NULL);"
                           "INSERT INTO spool_meta VALUES ('schema_version', 1);"
                           "CREATE TABLE open_episode (slot INTEGER PRIMARY KEY CHECK (slot = 0),"
                           "  episode_id TEXT NOT NULL);"
                           "CREATE TABLE pending (sequence INTEGER PRIMARY KEY AUTOINCREMENT,"
                           "  kind INTEGER NOT NULL, episode_id TEXT NOT NULL,"
                           "  step_index INTEGER NOT NULL, payload BLOB NOT NULL,"
                           "  UNIQUE (episode_id, kind, step_index));",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    ASSERT_EQ(sqlite3_close(db), SQLITE_OK);
  }
  auto spool = *Spool::Open(path_);
  ASSERT_TRUE(spool->AppendSteps({Step("e1", 0), Step("e1", 1)}).ok());
  ASSERT_TRUE(spool->Acknowledge(Rejected("e1", 1, "episode e1 belongs to arm a"), 7).ok());
  EXPECT_EQ(*spool->PendingSteps(), 1);
  ASSERT_EQ((*spool->Quarantined()).size(), 1u);
}

TEST_F(SpoolFileTest, RefusesAFileThatIsNotASpool) {
  {
    std::FILE* file = std::fopen(path_.c_str(), "wb");
    std::fputs("this is not a database", file);
    std::fclose(file);
  }
  EXPECT_FALSE(Spool::Open(path_).ok());
}

}  // namespace
}  // namespace drc::arm
