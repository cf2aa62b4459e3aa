// The real drc-server binary, killed with SIGKILL while fake arms stream steps, restarted on the
// same database: after the arms re-send what was not acknowledged, every step is stored exactly
// once and the database is intact.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "common/child_process.h"
#include "storage/store.h"
#include "tests/server/fake_clients.h"

namespace drc {
namespace {

using testing::FakeArm;
using testing::MakeStep;

constexpr char kArmToken[] = "arm-token-crash";

// A drc-server child process; its first stdout line names the port.
class ServerProcess {
 public:
  ServerProcess(const std::string& db, const std::string& tokens) {
    absl::StatusOr<common::ChildProcess> child = common::ChildProcess::StartCapturingStdout(
        {DRC_SERVER_BINARY, "--listen", "127.0.0.1:0", "--db", db, "--tokens", tokens});
    if (!child.ok()) return;
    child_.emplace(std::move(*child));
    port_ = child_->ReadListeningPort(20.0);
  }
  int port() const { return port_; }
  // Sends `signal` and returns the exit status (or the signal number + 128).
  int Kill(int signal) { return child_ ? child_->Signal(signal) : -1; }

 private:
  std::optional<common::ChildProcess> child_;
  int port_ = 0;
};

// An arm with a spool: every step stays until the server acknowledges it, and a reconnect
// re-sends the spool.
class SpoolingArm {
 public:
  SpoolingArm(std::string arm_id, std::function<int()> port)
      : arm_id_(std::move(arm_id)), port_(std::move(port)) {}

  void Run(std::atomic<bool>* generating) {
    uint32_t step = 0;
    int episode = 0;
    while (generating->load()) {
      EnsureConnected();
      std::vector<v1::StepRecord> batch;
      for (int i = 0; i < 20; ++i) {
        std::string id = arm_id_ + "-ep" + std::to_string(episode);
        v1::StepRecord s = MakeStep(id, step, step % 7 == 0);
        spool_[{id, step}] = s;
        batch.push_back(s);
        ++generated_;
        if (++step == 200) {
          step = 0;
          ++episode;
        }
      }
      if (link_) link_->SendSteps(seq_++, batch);
      DropAcked();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  // Re-sends until the spool is empty or the time is up.
  bool Drain(double timeout_s) {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      DropAcked();
      if (spool_.empty()) return true;
      if (!link_ || !link_->connected()) {
        EnsureConnected();
      } else {
        ResendSpool();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return spool_.empty();
  }

  uint64_t generated() const { return generated_; }
  int reconnects() const { return reconnects_; }

 private:
  void EnsureConnected() {
    if (link_ && link_->connected()) return;
    if (link_) DropAcked();
    link_.reset();
    auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port_()),
                                       grpc::InsecureChannelCredentials());
    auto arm = std::make_unique<FakeArm>(channel, kArmToken, arm_id_);
    if (!arm->Connect().ok()) return;  // ALREADY_EXISTS until the old link is dropped, or down
    link_ = std::move(arm);
    ++reconnects_;
    ResendSpool();
  }
  void ResendSpool() {
    std::vector<v1::StepRecord> batch;
    for (const auto& [key, s] : spool_) {
      batch.push_back(s);
      if (batch.size() == 200) {
        link_->SendSteps(seq_++, batch);
        batch.clear();
      }
    }
    if (!batch.empty()) link_->SendSteps(seq_++, batch);
  }
  void DropAcked() {
    if (!link_) return;
    for (const auto& key : link_->acked()) spool_.erase(key);
  }

  std::string arm_id_;
  std::function<int()> port_;
  std::unique_ptr<FakeArm> link_;
  std::map<std::pair<std::string, uint32_t>, v1::StepRecord> spool_;
  uint64_t seq_ = 0;
  uint64_t generated_ = 0;
  int reconnects_ = 0;
};

TEST(CrashRestartTest, EveryStepLandsExactlyOnceThroughASigkill) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("drc_crash_test_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string db = (dir / "drc.db").string();
  std::string tokens = (dir / "tokens").string();
  std::ofstream(tokens) << "arm " << kArmToken << "\n";

  auto server = std::make_unique<ServerProcess>(db, tokens);
  ASSERT_GT(server->port(), 0);
  std::atomic<int> port{server->port()};
  std::atomic<bool> generating{true};
  std::vector<std::unique_ptr<SpoolingArm>> arms;
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i) {
    arms.push_back(
        std::make_unique<SpoolingArm>("arm-" + std::to_string(i), [&] { return port.load(); }));
  }
  for (auto& arm : arms) threads.emplace_back([&, a = arm.get()] { a->Run(&generating); });

  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(server->Kill(SIGKILL), 128 + SIGKILL);  // mid-stream, mid-transaction
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server = std::make_unique<ServerProcess>(db, tokens);
  ASSERT_GT(server->port(), 0);
  port = server->port();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  generating = false;
  for (auto& t : threads) t.join();
  uint64_t generated = 0;
  for (auto& arm : arms) {
    EXPECT_TRUE(arm->Drain(20)) << "unacknowledged steps remain";
    EXPECT_GE(arm->reconnects(), 2);
    generated += arm->generated();
  }
  EXPECT_EQ(server->Kill(SIGTERM), 0);  // a clean stop exits 0

  auto store = *storage::Store::Open({.path = db});
  EXPECT_EQ(*store->IntegrityCheck(), "ok");
  EXPECT_EQ(*store->QueryInt("SELECT COUNT(*) FROM steps"), static_cast<int64_t>(generated));
  EXPECT_EQ(
      *store->QueryInt("SELECT COUNT(*) FROM (SELECT DISTINCT episode_id, step_index FROM steps)"),
      static_cast<int64_t>(generated));
  EXPECT_GT(generated, 1000u);
  store.reset();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace drc
