#include "storage/writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <future>
#include <thread>

namespace drc::storage {
namespace {

std::string TempDb(const std::string& name) {
  std::filesystem::path p =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + suffix);
  return p.string();
}

std::vector<StepRow> Steps(const std::string& episode, uint32_t first, uint32_t count) {
  std::vector<StepRow> steps;
  for (uint32_t i = first; i < first + count; ++i) {
    StepRow s;
    s.episode_id = episode;
    s.step_index = i;
    s.pedal_held = i % 2 == 0;
    steps.push_back(s);
  }
  return steps;
}

class WriterTest : public ::testing::Test {
 protected:
  void SetUp() override { path_ = TempDb("drc_writer"); }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string path_;
};

TEST_F(WriterTest, AcknowledgedStepsAreVisibleToAnotherConnection) {
  auto writer = *Writer::Open({.path = path_});
  auto reader = *Store::Open({.path = path_});
  std::promise<std::pair<absl::Status, StepInsertResult>> done;
  ASSERT_TRUE(writer
                  ->SubmitSteps(Steps("ep", 0, 50),
                                [&](const absl::Status& s, StepInsertResult r) {
                                  done.set_value({s, std::move(r)});
                                })
                  .ok());
  auto [status, result] = done.get_future().get();
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(result.inserted, 50u);
  EXPECT_EQ(result.durable.size(), 50u);
  // The done callback runs after COMMIT: a separate connection sees every acknowledged step.
  EXPECT_EQ(*reader->QueryInt("SELECT COUNT(*) FROM steps"), 50);
  EXPECT_EQ(*reader->QueryInt("PRAGMA synchronous"), 2);  // FULL
}

TEST_F(WriterTest, GroupsWorkThatArrivesWhileATransactionIsOpen) {
  auto writer = *Writer::Open({.path = path_});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> entered;
  // The first item holds the writer inside its transaction until the others are queued.
  ASSERT_TRUE(writer
                  ->Submit(
                      [&](Store&) {
                        entered.set_value();
                        released.wait();
                      },
                      nullptr)
                  .ok());
  entered.get_future().wait();
  std::atomic<int> acked{0};
  for (int b = 0; b < 10; ++b) {
    ASSERT_TRUE(writer
                    ->SubmitSteps(Steps("ep", b * 10, 10),
                                  [&](const absl::Status& s, StepInsertResult r) {
                                    if (s.ok()) acked += static_cast<int>(r.durable.size());
                                  })
                    .ok());
  }
  release.set_value();
  writer->Flush();
  EXPECT_EQ(acked.load(), 100);
  // One transaction for the blocker, one for all ten batches, one for the flush marker at most.
  EXPECT_LE(writer->counters().transactions, 3u);
  EXPECT_EQ(writer->counters().steps_inserted, 100u);
}

TEST_F(WriterTest, AFailedCommitAcknowledgesNothing) {
  auto writer = *Writer::Open({.path = path_, .busy_timeout_ms = 20});
  // Another connection holds the write lock, so the writer cannot begin its transaction.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::promise<std::pair<absl::Status, size_t>> done;
  ASSERT_TRUE(writer
                  ->SubmitSteps(Steps("ep", 0, 5),
                                [&](const absl::Status& s, StepInsertResult r) {
                                  done.set_value({s, r.durable.size()});
                                })
                  .ok());
  auto [status, durable] = done.get_future().get();
  EXPECT_FALSE(status.ok());
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  auto reader = *Store::Open({.path = path_});
  EXPECT_EQ(*reader->QueryInt("SELECT COUNT(*) FROM steps"), 0);
  EXPECT_EQ(writer->counters().failed_transactions, 1u);
  // The writer recovers once the lock is gone.
  std::promise<absl::Status> retry;
  ASSERT_TRUE(writer
                  ->SubmitSteps(Steps("ep", 0, 5), [&](const absl::Status& s,
                                                       StepInsertResult) { retry.set_value(s); })
                  .ok());
  EXPECT_TRUE(retry.get_future().get().ok());
}

TEST_F(WriterTest, StopCommitsWhatIsQueuedAndRefusesMore) {
  auto writer = *Writer::Open({.path = path_});
  std::atomic<int> committed{0};
  std::vector<std::thread> producers;
  for (int t = 0; t < 4; ++t) {
    producers.emplace_back([&, t] {
      for (int b = 0; b < 20; ++b) {
        absl::Status s = writer->SubmitSteps(Steps("ep-" + std::to_string(t), b * 5, 5),
                                             [&](const absl::Status& s, StepInsertResult r) {
                                               if (s.ok()) {
                                                 committed += static_cast<int>(r.inserted);
                                               }
                                             });
        EXPECT_TRUE(s.ok());
      }
    });
  }
  for (auto& p : producers) p.join();
  writer->Stop();
  EXPECT_EQ(committed.load(), 400);
  EXPECT_TRUE(absl::IsFailedPrecondition(writer->Submit([](Store&) {}, nullptr)));
  auto reader = *Store::Open({.path = path_});
  EXPECT_EQ(*reader->QueryInt("SELECT COUNT(*) FROM steps"), 400);
  EXPECT_EQ(*reader->IntegrityCheck(), "ok");
}

}  // namespace
}  // namespace drc::storage
