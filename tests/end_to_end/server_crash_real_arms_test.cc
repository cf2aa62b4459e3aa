// The real drc-server is killed with SIGKILL while two real drc-arm (sim, scripted baseline) are
// mid-episode, then restarted on the same database. After the arms reconnect and finish, every
// step they recorded is in the database exactly once, every episode has ended, and SQLite's
// integrity check passes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/child_process.h"
#include "tests/end_to_end/test_dir.h"

namespace drc::e2e {
namespace {

int64_t QueryInt(sqlite3* db, const char* sql) {
  sqlite3_stmt* statement = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &statement, nullptr), SQLITE_OK) << sql;
  int64_t value = -1;
  if (sqlite3_step(statement) == SQLITE_ROW) value = sqlite3_column_int64(statement, 0);
  sqlite3_finalize(statement);
  return value;
}

class ServerCrashRealArmsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshTestDir("drc_crash_real");
    std::ofstream(dir_ / "tokens") << "admin admin-token-1\narm arm-token-12\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  ChildProcess StartServer(const std::string& address, const std::string& log) {
    absl::StatusOr<ChildProcess> server =
        ChildProcess::Start({DRC_SERVER_BINARY, "--listen", address, "--db",
                             (dir_ / "drc.db").string(), "--tokens", (dir_ / "tokens").string()},
                            (dir_ / log).string());
    EXPECT_TRUE(server.ok()) << server.status();
    return std::move(*server);
  }

  fs::path dir_;
};

TEST_F(ServerCrashRealArmsTest, EveryStepStoredExactlyOnceAcrossASigkill) {
  absl::StatusOr<int> port = PickFreePort();
  ASSERT_TRUE(port.ok());
  const std::string address = "127.0.0.1:" + std::to_string(*port);
  ChildProcess server = StartServer(address, "server-1.log");
  ASSERT_TRUE(WaitForPort(*port, 20.0));

  std::vector<ChildProcess> arms;
  for (const auto& [id, task, episodes] :
       {std::tuple{"h1", "harvest", "3"}, std::tuple{"w1", "wipe", "2"}}) {
    absl::StatusOr<ChildProcess> arm =
        ChildProcess::Start({DRC_ARM_BINARY, "--server", address, "--arm-id", id, "--token",
                             "arm-token-12", "--task", task, "--time-scale", "5", "--episodes",
                             episodes, "--spool", (dir_ / (std::string(id) + ".spool")).string()},
                            (dir_ / (std::string(id) + ".log")).string());
    ASSERT_TRUE(arm.ok()) << arm.status();
    arms.push_back(std::move(*arm));
  }
  // Mid-episode: the first episodes last several seconds of wall time at this time scale.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ::kill(server.pid(), SIGKILL);
  EXPECT_EQ(server.Wait(), 128 + SIGKILL);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ChildProcess restarted = StartServer(address, "server-2.log");

  // Each arm exits 0 only when all its episodes ran and the server acknowledged every step.
  for (ChildProcess& arm : arms) EXPECT_EQ(arm.Wait(), 0) << "see " << arm.log_path();
  EXPECT_EQ(restarted.Stop(), 0);  // SIGTERM: flush, commit, exit 0

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir_ / "drc.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM episodes"), 5);
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM episodes WHERE ended = 1"), 5);
  const int64_t reported = QueryInt(db, "SELECT SUM(reported_step_count) FROM episodes");
  EXPECT_GT(reported, 0);
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM steps"), reported);
  // No gaps: every episode's indices run 0..n-1.
  EXPECT_EQ(QueryInt(db,
                     "SELECT COUNT(*) FROM (SELECT episode_id, MAX(step_index) + 1 AS n, COUNT(*) "
                     "AS c FROM steps GROUP BY episode_id) WHERE n != c"),
            0);
  sqlite3_stmt* check = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &check, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(check), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(check, 0)), "ok");
  sqlite3_finalize(check);
  sqlite3_close(db);
}

}  // namespace
}  // namespace drc::e2e
