// The deployment the docs describe is the one that runs: every systemd unit in deploy/systemd is
// started as written, with its EnvironmentFile from deploy/config, under mutual TLS with the
// certificates deploy/make-certs.sh writes and the tokens of deploy/config/tokens.example. Only
// what a test must change is changed: /etc/drc and /var/lib/drc become a temporary directory,
// the example hosts and ports become 127.0.0.1 with free ports, /usr/local/bin the build tree.
// Then: the server (and its metrics endpoint) and the trainer listen with every flag their units
// pass, the arm connects, and a console on its own certificate and the example operator token
// sees it connected. (That the server reaches the trainer with the unit's token and CA is what
// tests/end_to_end/learning_loop_test.cc's mutual TLS case runs.)
#include <unistd.h>

#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "common/file.h"
#include "common/scheduling.h"
#include "gtest/gtest.h"

namespace {

namespace fs = std::filesystem;
using drc::common::ChildProcess;

// A file's text; "" when it cannot be read (a log not written yet).
std::string Slurp(const fs::path& path) {
  return drc::common::ReadFileContents(path.string(), "file").value_or("");
}

// KEY=VALUE lines of an EnvironmentFile (comments and blank lines skipped).
std::map<std::string, std::string> ReadEnvironment(const fs::path& path) {
  std::map<std::string, std::string> env;
  std::istringstream lines(Slurp(path));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t eq = line.find('=');
    if (eq != std::string::npos) env[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return env;
}

struct Unit {
  std::string environment_file;  // as the unit names it
  std::vector<std::string> exec_start;
};

// The unit's EnvironmentFile and its ExecStart split into words (continuation lines joined).
Unit ReadUnit(const fs::path& path) {
  Unit unit;
  std::istringstream lines(Slurp(path));
  std::string exec;
  bool continuing = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("EnvironmentFile=", 0) == 0) unit.environment_file = line.substr(16);
    if (line.rfind("ExecStart=", 0) == 0) {
      exec = line.substr(10);
      continuing = !exec.empty() && exec.back() == '\\';
    } else if (continuing) {
      exec += " " + line;
      continuing = !line.empty() && line.back() == '\\';
    }
  }
  std::istringstream words(exec);
  for (std::string word; words >> word;) {
    if (word != "\\") unit.exec_start.push_back(word);
  }
  return unit;
}

// Whether this process may use SCHED_FIFO (asked on a thread of its own, which then ends).
class DeployUnitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("drc_deploy_units_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "etc" / "certs");
    fs::create_directories(dir_ / "var");
    const std::string make = std::string(DRC_SOURCE_DIR "/deploy/make-certs.sh ") +
                             (dir_ / "etc" / "certs").string() + " localhost 127.0.0.1 > " +
                             (dir_ / "certs.log").string() + " 2>&1";
    ASSERT_EQ(std::system(make.c_str()), 0)
        << "make-certs.sh failed: " << Slurp(dir_ / "certs.log");
    fs::copy_file(DRC_SOURCE_DIR "/deploy/config/tokens.example", dir_ / "etc" / "tokens");
    for (int* port : {&hub_port_, &trainer_port_, &metrics_port_}) {
      absl::StatusOr<int> free = drc::common::PickFreePort();
      ASSERT_TRUE(free.ok());
      *port = *free;
    }
  }
  void TearDown() override {
    children_.clear();
    fs::remove_all(dir_);
  }

  // The unit's command line with its environment substituted and the test's paths and ports.
  std::vector<std::string> CommandOf(const std::string& unit_file, const std::string& instance) {
    const Unit unit = ReadUnit(fs::path(DRC_SOURCE_DIR) / "deploy" / "systemd" / unit_file);
    EXPECT_FALSE(unit.exec_start.empty()) << unit_file << " has no ExecStart";
    std::string env_name = fs::path(unit.environment_file).filename().string();
    // One example file serves every arm instance (arm-%i.env).
    if (env_name.rfind("arm-", 0) == 0) env_name = "arm.env";
    const std::map<std::string, std::string> env =
        ReadEnvironment(fs::path(DRC_SOURCE_DIR) / "deploy" / "config" / env_name);
    EXPECT_FALSE(env.empty()) << "no deploy/config/" << env_name << " for " << unit_file;
    const std::vector<std::pair<std::regex, std::string>> rewrites = {
        {std::regex("/usr/local/bin/"), std::string(DRC_BUILD_DIR) + "/"},
        {std::regex("/etc/drc/"), (dir_ / "etc").string() + "/"},
        {std::regex("/var/lib/drc/"), (dir_ / "var").string() + "/"},
        {std::regex("(0\\.0\\.0\\.0|hub\\.lab\\.example):7700"),
         "127.0.0.1:" + std::to_string(hub_port_)},
        {std::regex("(0\\.0\\.0\\.0|trainer\\.lab\\.example):7701"),
         "127.0.0.1:" + std::to_string(trainer_port_)},
        {std::regex("127\\.0\\.0\\.1:9464"), "127.0.0.1:" + std::to_string(metrics_port_)},
    };
    std::vector<std::string> argv;
    for (std::string word : unit.exec_start) {
      // ${VAR} from the EnvironmentFile, %i the instance.
      for (const auto& [key, value] : env) {
        for (size_t at; (at = word.find("${" + key + "}")) != std::string::npos;) {
          word.replace(at, key.size() + 3, value);
        }
      }
      for (size_t at; (at = word.find("%i")) != std::string::npos;) word.replace(at, 2, instance);
      EXPECT_EQ(word.find("${"), std::string::npos)
          << unit_file << ": " << word << " is not set by deploy/config/" << env_name;
      for (const auto& [pattern, replacement] : rewrites) {
        word = std::regex_replace(word, pattern, replacement);
      }
      argv.push_back(word);
    }
    // systemd grants the units LimitRTPRIO; a test run without that right (not root, no
    // CAP_SYS_NICE) starts them with --realtime-priority 0 instead, and says so.
    for (size_t i = 0; i + 1 < argv.size(); ++i) {
      if (argv[i] == "--realtime-priority" && argv[i + 1] != "0" &&
          !drc::common::RealtimeAllowed()) {
        std::printf("%s: no right to real-time scheduling here; --realtime-priority %s -> 0\n",
                    unit_file.c_str(), argv[i + 1].c_str());
        argv[i + 1] = "0";
      }
    }
    // The build tree keeps each binary in its component's directory.
    static const std::map<std::string, std::string> kBinaryDirs = {
        {"drc-server", "server"}, {"drc-policy", "policy_service"}, {"drc-arm", "arm_agent"}};
    const std::string binary = fs::path(argv[0]).filename().string();
    const auto dir = kBinaryDirs.find(binary);
    if (dir != kBinaryDirs.end()) {
      argv[0] = std::string(DRC_BUILD_DIR) + "/" + dir->second + "/" + binary;
    }
    return argv;
  }

  ChildProcess& Start(const std::vector<std::string>& argv, const std::string& log) {
    absl::StatusOr<ChildProcess> child = ChildProcess::Start(argv, (dir_ / log).string());
    EXPECT_TRUE(child.ok()) << child.status();
    children_.push_back(std::move(child).value());
    return children_.back();
  }

  std::string Log(const std::string& name) const { return Slurp(dir_ / name); }
  std::string Cert(const std::string& file) const {
    return (dir_ / "etc" / "certs" / file).string();
  }

  fs::path dir_;
  int hub_port_ = 0, trainer_port_ = 0, metrics_port_ = 0;
  // A deque: Start hands out references that must survive later starts.
  std::deque<ChildProcess> children_;
};

TEST_F(DeployUnitsTest, TheSystemdUnitsRunAsWrittenAndTheFleetComesUp) {
  ChildProcess& server = Start(CommandOf("drc-server.service", ""), "server.log");
  ASSERT_TRUE(drc::common::WaitForPort(hub_port_, 20.0)) << Log("server.log");
  ChildProcess& trainer = Start(CommandOf("drc-policy.service", ""), "trainer.log");
  ASSERT_TRUE(drc::common::WaitForPort(trainer_port_, 30.0)) << Log("trainer.log");
  ChildProcess& arm = Start(CommandOf("drc-arm@.service", "arm-1"), "arm.log");

  // A console on its own certificate and the example operator token sees the arm connected.
  const std::string operator_token = "8c1f0e6b2d4a4a7f9e3b5c6d7e8f9a0b1c2d3e4f5a6b7c8d";
  auto console = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = {DRC_BUILD_DIR "/operator_console/drc-console",
                                     "--server",
                                     "127.0.0.1:" + std::to_string(hub_port_),
                                     "--token",
                                     operator_token,
                                     "--tls-ca",
                                     Cert("ca.pem"),
                                     "--tls-cert",
                                     Cert("console.pem"),
                                     "--tls-key",
                                     Cert("console.key")};
    argv.insert(argv.end(), args.begin(), args.end());
    absl::StatusOr<ChildProcess> child =
        ChildProcess::StartCapturingStdout(argv, (dir_ / "console.log").string());
    EXPECT_TRUE(child.ok());
    const int code = child->WaitFor(30.0).value_or(-1);
    return std::make_pair(code, child->captured_stdout());
  };
  bool connected = false;
  std::string listed;
  for (int i = 0; i < 100 && !connected; ++i) {
    const auto [code, out] = console({"arms", "--json"});
    listed = out;
    const nlohmann::json arms = nlohmann::json::parse(out, nullptr, false);
    if (code == 0 && arms.is_array()) {
      for (const nlohmann::json& a : arms) {
        connected = connected || (a.value("arm_id", "") == "arm-1" && a.value("connected", false));
      }
    }
    if (!connected) ::usleep(200'000);
  }
  EXPECT_TRUE(connected) << "listed: " << listed << "\narm: " << Log("arm.log")
                         << "\nserver: " << Log("server.log")
                         << "\nconsole: " << Log("console.log");
  // The unit's --metrics endpoint is up too.
  EXPECT_TRUE(drc::common::WaitForPort(metrics_port_, 10.0)) << Log("server.log");
  EXPECT_TRUE(server.Running()) << Log("server.log");
  EXPECT_TRUE(trainer.Running()) << Log("trainer.log");
  EXPECT_TRUE(arm.Running()) << Log("arm.log");
}

}  // namespace
