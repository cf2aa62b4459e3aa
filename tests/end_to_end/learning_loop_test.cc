// The online-learning loop with every real process: teleop demonstrations by the simulated
// expert, a first policy trained by drc-policy and deployed, then DRC-corrected episodes until
// the server's automatic trigger (--retrain-every 2) trains a new version from demos and
// corrections, pushes it to the arm, and the arm's next episode runs it. Once in plaintext and
// once under mutual TLS with the certificates deploy/make-certs.sh writes, every process on its
// own certificate and token.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "client/server_client.h"
#include "common/child_process.h"
#include "tests/end_to_end/test_dir.h"

namespace drc::e2e {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kTimeScale[] = "10";

constexpr char kServerToTrainer[] = "server-to-trainer-token";

// The parameter: mutual TLS.
class LearningLoopTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    dir_ = FreshTestDir(GetParam() ? "drc_learning_loop_tls" : "drc_learning_loop");
    // The operator's and the trainer's tokens are named after their certificates (make-certs.sh):
    // under mutual TLS the server binds them (--tls-bind-names).
    std::ofstream(dir_ / "tokens") << "admin admin-token-1\narm arm-token-12\n"
                                   << "operator operator-token drc-console\n"
                                   << "trainer trainer-token drc-policy\n";
    if (GetParam()) {
      const std::string make = std::string(DRC_SOURCE_DIR "/deploy/make-certs.sh ") +
                               (dir_ / "certs").string() + " localhost 127.0.0.1 > " +
                               (dir_ / "certs.log").string() + " 2>&1";
      ASSERT_EQ(std::system(make.c_str()), 0) << "make-certs.sh failed";
    }
  }

  // The flags that put a client on its certificate (`name`.pem) under mutual TLS; none in
  // plaintext.
  std::vector<std::string> ClientTls(const std::string& name) const {
    if (!GetParam()) return {};
    return {"--tls-ca",          Cert("ca.pem"), "--tls-cert",
            Cert(name + ".pem"), "--tls-key",    Cert(name + ".key")};
  }
  std::string Cert(const std::string& file) const { return (dir_ / "certs" / file).string(); }
  static void Append(std::vector<std::string>& to, const std::vector<std::string>& more) {
    to.insert(to.end(), more.begin(), more.end());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  ChildProcess Start(const std::vector<std::string>& argv, const std::string& log,
                     const std::string& out = "") {
    absl::StatusOr<ChildProcess> child =
        ChildProcess::Start(argv, (dir_ / log).string(), out.empty() ? "" : (dir_ / out).string());
    EXPECT_TRUE(child.ok()) << child.status();
    return std::move(*child);
  }

  // Runs drc-console to completion; returns its exit code.
  int Console(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), DRC_CONSOLE_BINARY);
    args.insert(args.end(), {"--server", address_, "--token", "operator-token"});
    Append(args, ClientTls("console"));
    ChildProcess console = Start(args, log);
    return console.Wait();
  }

  std::vector<std::string> Expert(const std::string& method, const std::string& tag) {
    return {"operate",  "--input",      "sim-expert", "--arm",     "h1",
            "--method", method,         "--episodes", "2",         "--dataset-tag",
            tag,        "--time-scale", kTimeScale,   "--rate-hz", "250",
            "--plain",  "--json",       "--label",    method};
  }

  // Waits until the arm reports `version` (or any version when empty); returns what it runs.
  std::string WaitForArmPolicy(client::ServerClient& client, const std::string& not_version,
                               double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      absl::StatusOr<drc::v1::ListArmsResponse> arms = client.ListArms();
      if (arms.ok() && arms->arms_size() > 0 && !arms->arms(0).policy_version().empty() &&
          arms->arms(0).policy_version() != not_version) {
        return arms->arms(0).policy_version();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return "";
  }

  fs::path dir_;
  std::string address_;
};

TEST_P(LearningLoopTest, AutomaticRetrainingReachesTheArm) {
  absl::StatusOr<int> port = PickFreePort();
  absl::StatusOr<int> trainer_port = PickFreePort();
  ASSERT_TRUE(port.ok() && trainer_port.ok());
  address_ = "127.0.0.1:" + std::to_string(*port);
  const std::string trainer = "127.0.0.1:" + std::to_string(*trainer_port);
  std::vector<std::string> server_argv = {DRC_SERVER_BINARY,
                                          "--listen",
                                          address_,
                                          "--db",
                                          (dir_ / "drc.db").string(),
                                          "--tokens",
                                          (dir_ / "tokens").string(),
                                          "--trainer",
                                          trainer,
                                          "--trainer-token",
                                          kServerToTrainer,
                                          "--retrain-every",
                                          "2",
                                          "--view-period-ms",
                                          "5"};
  if (GetParam()) {
    Append(server_argv,
           {"--tls-cert", Cert("server.pem"), "--tls-key", Cert("server.key"), "--tls-client-ca",
            Cert("ca.pem"), "--trainer-ca", Cert("ca.pem"), "--tls-bind-names"});
  }
  ChildProcess server = Start(server_argv, "server.log");
  std::vector<std::string> policy_argv = {DRC_POLICY_BINARY, "--listen",       trainer,
                                          "--server",        address_,         "--token",
                                          "trainer-token",   "--accept-token", kServerToTrainer};
  Append(policy_argv, ClientTls("trainer"));
  ChildProcess policy = Start(policy_argv, "policy.log");
  ASSERT_TRUE(WaitForPort(*port, 20.0));
  ASSERT_TRUE(WaitForPort(*trainer_port, 20.0));
  std::vector<std::string> arm_argv = {DRC_ARM_BINARY,
                                       "--server",
                                       address_,
                                       "--arm-id",
                                       "h1",
                                       "--token",
                                       "arm-token-12",
                                       "--task",
                                       "harvest",
                                       "--time-scale",
                                       kTimeScale,
                                       "--telemetry-hz",
                                       "200",
                                       "--policy",
                                       "none",
                                       "--spool",
                                       (dir_ / "h1.spool").string()};
  Append(arm_argv, ClientTls("arm"));
  ChildProcess arm = Start(arm_argv, "arm.log");
  client::ConnectionOptions connection;
  connection.server = address_;
  connection.token = "admin-token-1";
  if (GetParam()) {
    connection.tls_ca_file = Cert("ca.pem");
    connection.tls_cert_file = Cert("console.pem");
    connection.tls_key_file = Cert("console.key");
    // Without a client certificate, or in plaintext, nothing gets through.
    for (const std::vector<std::string>& flags :
         {std::vector<std::string>{"--tls-ca", Cert("ca.pem")}, std::vector<std::string>{}}) {
      std::vector<std::string> argv = {DRC_CONSOLE_BINARY, "arms",    "--server",
                                       address_,           "--token", "operator-token",
                                       "--deadline-s",     "3"};
      Append(argv, flags);
      ChildProcess refused = Start(argv, "refused.log");
      EXPECT_EQ(refused.Wait(), 1);
    }
  }
  {
    // A client without a known token: under TLS it is refused from its metadata, before its
    // request is read (server/auth.h, TokenMetadataProcessor); in plaintext by the handler.
    client::ConnectionOptions stranger = connection;
    stranger.token = "not-a-token-of-this-server";
    absl::StatusOr<std::unique_ptr<client::ServerClient>> unknown =
        client::ServerClient::Create(stranger);
    ASSERT_TRUE(unknown.ok()) << unknown.status();
    const absl::Status refused = (*unknown)->ListArms().status();
    EXPECT_TRUE(absl::IsUnauthenticated(refused)) << refused;
    EXPECT_EQ(refused.message().find("before its request") != std::string::npos, GetParam())
        << refused;
  }
  if (GetParam()) {
    // The operator's token on the arm's certificate: the token is bound to drc-console's.
    client::ConnectionOptions borrowed = connection;
    borrowed.token = "operator-token";
    borrowed.tls_cert_file = Cert("arm.pem");
    borrowed.tls_key_file = Cert("arm.key");
    absl::StatusOr<std::unique_ptr<client::ServerClient>> other =
        client::ServerClient::Create(borrowed);
    ASSERT_TRUE(other.ok()) << other.status();
    const absl::Status refused = (*other)->ListArms().status();
    EXPECT_TRUE(absl::IsPermissionDenied(refused)) << refused;
    EXPECT_NE(refused.message().find("must come with a client certificate for 'drc-console'; "
                                     "this connection's certificate is for 'drc-arm'"),
              std::string::npos)
        << refused;
  }
  absl::StatusOr<std::unique_ptr<client::ServerClient>> made =
      client::ServerClient::Create(connection);
  ASSERT_TRUE(made.ok()) << made.status();
  client::ServerClient& client = **made;

  ASSERT_EQ(Console(Expert("teleop", "demo"), "demos.log"), 0);
  ASSERT_EQ(Console({"train", "--task", "harvest", "--base", "none", "--epochs", "20", "--deploy",
                     "--wait", "--json"},
                    "train.log"),
            0);
  const std::string first = WaitForArmPolicy(client, "", 60.0);
  ASSERT_FALSE(first.empty()) << "the first policy never reached the arm";

  // Two corrected episodes make the server queue a job by itself (deployed on success).
  ASSERT_EQ(Console(Expert("drc", "corrected"), "corrected.log"), 0);
  const std::string second = WaitForArmPolicy(client, first, 240.0);
  ASSERT_FALSE(second.empty()) << "no automatic retraining reached the arm";

  drc::v1::EpisodeFilter corrected;
  corrected.set_label("drc");
  absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> episodes =
      client.ListEpisodes(corrected, /*limit=*/0);
  ASSERT_TRUE(episodes.ok());
  ASSERT_EQ(episodes->size(), 2u);
  for (const drc::v1::EpisodeSummary& e : *episodes) EXPECT_EQ(e.policy_version(), first);

  // The arm's next episode runs, and records, the new version.
  drc::v1::EpisodeCommand next;
  next.set_command(drc::v1::EpisodeCommand::COMMAND_START);
  next.set_dataset_tag(drc::v1::DATASET_TAG_EVALUATION);
  next.set_label("after");
  next.set_seed(99);
  drc::v1::CommandArmRequest start;
  start.set_arm_id("h1");
  *start.mutable_episode() = next;
  ASSERT_TRUE(client.CommandArm(start).ok());
  drc::v1::EpisodeFilter after;
  after.set_label("after");
  after.set_ended_only(true);
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> ended;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ended = client.ListEpisodes(after, /*limit=*/0);
  } while (Clock::now() < deadline && (!ended.ok() || ended->empty()));
  ASSERT_TRUE(ended.ok());
  ASSERT_EQ(ended->size(), 1u);
  EXPECT_EQ((*ended)[0].policy_version(), second);
  absl::StatusOr<drc::v1::GetEpisodeResponse> full =
      client.GetEpisode((*ended)[0].episode_id(), /*include_images=*/false);
  ASSERT_TRUE(full.ok());
  ASSERT_GT(full->steps_size(), 0);
  EXPECT_EQ(full->steps(full->steps_size() - 1).policy_version(), second);
}

INSTANTIATE_TEST_SUITE_P(Transport, LearningLoopTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "MutualTls" : "Plaintext";
                         });

}  // namespace
}  // namespace drc::e2e
