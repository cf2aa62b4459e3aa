// A real drc-arm that the server refuses says why (issue 18, item 2: it used to print nothing
// more than "running the sim-only scripted controller", even at --log-level debug), for each
// way a login fails: an unknown token, no token, a token of another role, a named arm token
// used for another arm id (issue 14), and an arm id another connection holds. And an address
// without a port, refused by the arm and the console at start.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "common/file.h"
#include "tests/end_to_end/test_dir.h"

namespace drc::e2e {
namespace {

class ArmLoginTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshTestDir("drc_arm_login");
    std::ofstream(dir_ / "tokens") << "operator operator-token-1 alice\n"
                                   << "arm fleet-arm-token-1\n"
                                   << "arm arm7-token-0001 arm-7\n";
    absl::StatusOr<int> port = PickFreePort();
    ASSERT_TRUE(port.ok());
    address_ = "127.0.0.1:" + std::to_string(*port);
    absl::StatusOr<ChildProcess> server =
        ChildProcess::Start({DRC_SERVER_BINARY, "--listen", address_, "--db",
                             (dir_ / "drc.db").string(), "--tokens", (dir_ / "tokens").string()},
                            (dir_ / "server.log").string());
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    ASSERT_TRUE(WaitForPort(*port, 20.0));
  }
  void TearDown() override {
    if (server_) server_->Stop();
    fs::remove_all(dir_);
  }

  ChildProcess StartArm(const std::string& name, const std::string& arm_id,
                        const std::string& token) {
    std::vector<std::string> argv = {
        DRC_ARM_BINARY, "--server", address_,
        "--arm-id",     arm_id,     "--task",
        "harvest",      "--spool",  (dir_ / (name + ".spool")).string()};
    if (!token.empty()) {
      argv.push_back("--token");
      argv.push_back(token);
    }
    absl::StatusOr<ChildProcess> arm = ChildProcess::Start(argv, Log(name));
    EXPECT_TRUE(arm.ok()) << arm.status();
    return std::move(*arm);
  }

  std::string Log(const std::string& name) const { return (dir_ / (name + ".log")).string(); }

  // The arm's log once it holds every one of `needles` (up to 15 s), else what it holds then.
  std::string WaitForLog(const std::string& name, const std::vector<std::string>& needles) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    std::string text;
    while (std::chrono::steady_clock::now() < deadline) {
      absl::StatusOr<std::string> read = common::ReadFileContents(Log(name), "arm log");
      text = read.ok() ? *read : "";
      bool all = true;
      for (const std::string& needle : needles) all &= text.find(needle) != std::string::npos;
      if (all) return text;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return text;
  }

  fs::path dir_;
  std::string address_;
  std::optional<ChildProcess> server_;
};

TEST_F(ArmLoginTest, EveryRefusedLoginIsExplainedInTheArmsLog) {
  struct Case {
    std::string name, arm_id, token;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"unknown", "arm-1", "not-a-known-token", {"UNAUTHENTICATED", "unknown token"}},
      {"missing", "arm-1", "", {"UNAUTHENTICATED", "authorization"}},
      {"operator", "arm-1", "operator-token-1", {"PERMISSION_DENIED", "operator"}},
      {"impostor", "arm-8", "arm7-token-0001", {"PERMISSION_DENIED", "belongs to arm 'arm-7'"}},
  };
  for (const Case& c : cases) {
    ChildProcess arm = StartArm(c.name, c.arm_id, c.token);
    const std::string log = WaitForLog(c.name, c.expected);
    for (const std::string& needle : c.expected) {
      EXPECT_NE(log.find(needle), std::string::npos) << c.name << ": no '" << needle << "' in\n"
                                                     << log;
    }
    arm.Stop();
  }
}

TEST_F(ArmLoginTest, ASecondArmWithAnIdInUseIsToldWhoHoldsIt) {
  ChildProcess first = StartArm("first", "arm-1", "fleet-arm-token-1");
  ASSERT_NE(WaitForLog("first", {"connected"}).find("connected"), std::string::npos);
  ChildProcess second = StartArm("second", "arm-1", "fleet-arm-token-1");
  const std::string log = WaitForLog("second", {"already connected"});
  EXPECT_NE(log.find("arm arm-1 is already connected"), std::string::npos) << log;
  second.Stop();
  first.Stop();
}

// Issue 18, item 3: `--server 127.0.0.1` used to dial port 0 (the console) or retry for ever.
TEST_F(ArmLoginTest, AServerAddressWithoutAPortIsRefusedAtStart) {
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{DRC_ARM_BINARY, "--server", "127.0.0.1", "--arm-id", "arm-1",
                                 "--token", "fleet-arm-token-1", "--task", "harvest", "--spool",
                                 (dir_ / "noport.spool").string()},
        std::vector<std::string>{DRC_CONSOLE_BINARY, "arms", "--server", "127.0.0.1", "--token",
                                 "operator-token-1"}}) {
    absl::StatusOr<ChildProcess> child = ChildProcess::Start(argv, Log("noport"));
    ASSERT_TRUE(child.ok()) << child.status();
    const std::optional<int> code = child->WaitFor(20.0);
    ASSERT_TRUE(code.has_value()) << argv[0] << " did not exit";
    EXPECT_NE(*code, 0) << argv[0];
    const std::string log = WaitForLog("noport", {"has no port"});
    EXPECT_NE(log.find("address '127.0.0.1' has no port: give HOST:PORT"), std::string::npos)
        << argv[0] << "\n"
        << log;
    std::filesystem::remove(Log("noport"));
  }
}

}  // namespace
}  // namespace drc::e2e
