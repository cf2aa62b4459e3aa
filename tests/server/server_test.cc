// The hub in-process on 127.0.0.1 with fake arms, consoles and a fake trainer.
#include "server/server.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/server_client.h"
#include "common/sha256.h"
#include "drc/v1/episodes.grpc.pb.h"
#include "drc/v1/policies.grpc.pb.h"
#include "drc/v1/trainer.grpc.pb.h"
#include "drc/v1/training.grpc.pb.h"
#include "policy_service/artifact.h"
#include "policy_service/dataset.h"
#include "proto/limits.h"
#include "storage/store.h"
#include "tests/server/fake_clients.h"

namespace drc {
namespace {

using testing::AuthedContext;
using testing::FakeArm;
using testing::FakeConsole;
using testing::MakeStep;

constexpr char kOperator[] = "operator-token-1";
constexpr char kOperator2[] = "operator-token-2";
constexpr char kArm[] = "arm-token-0001";
constexpr char kBoundArm[] = "arm-token-bound-7";  // named: it may be arm-7 only
constexpr char kViewer[] = "viewer-token-1";
constexpr char kTrainer[] = "trainer-token-1";

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("drc_server_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "tokens") << "operator " << kOperator << " alice\n"
                                   << "operator " << kOperator2 << " bob\n"
                                   << "arm " << kArm << "\n"
                                   << "arm " << kBoundArm << " arm-7\n"
                                   << "viewer " << kViewer << "\n"
                                   << "trainer " << kTrainer << "\n";
    options_.listen = "127.0.0.1:0";
    options_.db_path = (dir_ / "drc.db").string();
    options_.tokens_file = (dir_ / "tokens").string();
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void StartServer() {
    auto server = server::Server::Start(options_);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                   grpc::InsecureChannelCredentials());
  }
  std::unique_ptr<storage::Store> OpenDb() {
    return std::move(*storage::Store::Open({.path = options_.db_path}));
  }

  std::filesystem::path dir_;
  server::ServerOptions options_;
  std::unique_ptr<server::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
};

// A TCP connection to 127.0.0.1:port whose reads give up after timeout_s; -1 on failure.
int ConnectLoopback(int port, int timeout_s) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval timeout{.tv_sec = timeout_s, .tv_usec = 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// The body of GET /metrics on 127.0.0.1:port, with the status line ("" on failure).
std::string ScrapeMetrics(int port) {
  const int fd = ConnectLoopback(port, 10);
  if (fd < 0) return "";
  const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  std::string response;
  if (::send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
    char buffer[4096];
    for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) response.append(buffer, n);
  }
  ::close(fd);
  return response;
}

// Idle connections and requests sent in part must not stall a scrape: with civetweb's defaults
// two of them held /metrics for about 30 s (issue 14). The bound below is a third of that, so
// the test fails on the old behaviour and not on a slow machine.
TEST_F(ServerTest, IdleAndHalfSentConnectionsDoNotStallMetrics) {
  options_.metrics_address = "127.0.0.1:0";
  StartServer();
  const int port = server_->metrics_port();
  ASSERT_GT(port, 0);
  std::vector<int> held;
  for (int i = 0; i < 12; ++i) {
    const int fd = ConnectLoopback(port, 1);
    ASSERT_GE(fd, 0);
    if (i % 2 == 1) {
      const std::string part = "GET /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\n";
      ASSERT_EQ(::send(fd, part.data(), part.size(), 0), static_cast<ssize_t>(part.size()));
    }
    held.push_back(fd);
  }
  const auto started = std::chrono::steady_clock::now();
  const int fd = ConnectLoopback(port, 20);
  ASSERT_GE(fd, 0);
  const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) response.append(buffer, n);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ::close(fd);
  for (const int idle : held) ::close(idle);
  EXPECT_THAT(response, ::testing::HasSubstr("200 OK"));
  EXPECT_THAT(response, ::testing::HasSubstr("drc_arms_connected"));
  // The queues fleet_bench watches (issue 17).
  EXPECT_THAT(response, ::testing::HasSubstr("\ndrc_arm_link_queued_messages_max 0"));
  EXPECT_THAT(response, ::testing::HasSubstr("\ndrc_writer_queued_weight 0"));
  // Where the memory is (issue 17), sampled as the server starts and then every second.
  for (const char* gauge :
       {"drc_heap_in_use_bytes", "drc_heap_free_bytes", "drc_sqlite_memory_bytes"}) {
    const size_t at = response.find(absl::StrCat("\n", gauge, " "));
    ASSERT_NE(at, std::string::npos) << gauge;
    if (std::string(gauge) != "drc_heap_free_bytes") {
      EXPECT_GT(std::atof(response.c_str() + at + std::strlen(gauge) + 2), 0.0) << gauge;
    }
  }
  EXPECT_LT(seconds, 10.0);
}

TEST_F(ServerTest, ANegativeHeapTrimPeriodIsRefusedAtStart) {
  options_.heap_trim_period_s = -1;
  absl::StatusOr<std::unique_ptr<server::Server>> server = server::Server::Start(options_);
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(server.status().message()), ::testing::HasSubstr("--heap-trim-period-s"));
}

TEST_F(ServerTest, BadRetrainOptionsAreRefusedAtStartNamingTheFlag) {
  const std::vector<std::pair<std::function<void(server::ServerOptions&)>, std::string>> cases = {
      {[](server::ServerOptions& o) { o.retraining.corrections = "best"; },
       "--retrain-corrections"},
      {[](server::ServerOptions& o) { o.retraining.action_frame = "camera"; },
       "--retrain-action-frame"},
      {[](server::ServerOptions& o) { o.retraining.from = "oldest"; }, "--retrain-from"},
      {[](server::ServerOptions& o) { o.retraining.exclude_before_press_steps = 1001; },
       "--retrain-exclude-before-press-steps"},
      {[](server::ServerOptions& o) { o.retraining.relabel_before_press_steps = 1001; },
       "--retrain-relabel-before-press-steps"},
      {[](server::ServerOptions& o) {
         o.retraining.exclude_before_press_steps = 13;
         o.retraining.relabel_before_press_steps = 13;
       },
       "both"}};
  for (const auto& [change, flag] : cases) {
    server::ServerOptions options = options_;
    change(options);
    absl::StatusOr<std::unique_ptr<server::Server>> server = server::Server::Start(options);
    ASSERT_FALSE(server.ok()) << flag;
    EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument) << flag;
    EXPECT_THAT(std::string(server.status().message()), ::testing::HasSubstr(flag));
  }
}

TEST_F(ServerTest, ADatabaseInAMissingDirectoryIsNamed) {
  options_.db_path = (dir_ / "missing" / "drc.db").string();
  absl::StatusOr<std::unique_ptr<server::Server>> server = server::Server::Start(options_);
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(server.status().message()),
              ::testing::HasSubstr((dir_ / "missing").string() + " does not exist"));
}

TEST_F(ServerTest, ABusyPortAndAnAddressWithoutAPortAreRefused) {
  StartServer();
  server::ServerOptions second = options_;
  second.db_path = (dir_ / "second.db").string();
  second.listen = "127.0.0.1:" + std::to_string(server_->port());
  absl::StatusOr<std::unique_ptr<server::Server>> busy = server::Server::Start(second);
  ASSERT_FALSE(busy.ok());
  EXPECT_EQ(busy.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(std::string(busy.status().message()), ::testing::HasSubstr("another process"));
  second.listen = "127.0.0.1";
  absl::StatusOr<std::unique_ptr<server::Server>> no_port = server::Server::Start(second);
  ASSERT_FALSE(no_port.ok());
  EXPECT_EQ(no_port.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(no_port.status().message()), ::testing::HasSubstr("--listen"));
  // The first server still serves.
  FakeArm arm(channel_, kArm, "arm-1");
  EXPECT_TRUE(arm.Connect().ok());
}

TEST_F(ServerTest, InputsReachOnlyTheTargetedArmAndSwitchingReleasesTheFirst) {
  StartServer();
  FakeArm a(channel_, kArm, "arm-a"), b(channel_, kArm, "arm-b");
  ASSERT_TRUE(a.Connect().ok());
  ASSERT_TRUE(b.Connect().ok());
  FakeConsole console(channel_, kOperator);
  ASSERT_TRUE(console.Open("desk"));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(console.SendInput("arm-a", true, 0.01 * i, i + 1));
  ASSERT_TRUE(a.WaitFor([&] { return a.inputs_locked().size() == 5; }));
  // Switch to arm-b: arm-a gets a pedal release, arm-b the input.
  ASSERT_TRUE(console.SendInput("arm-b", true, 0.02, 6));
  ASSERT_TRUE(b.WaitFor([&] { return b.inputs_locked().size() == 1; }));
  ASSERT_TRUE(a.WaitFor([&] { return a.inputs_locked().size() == 6; }));
  std::vector<v1::OperatorInput> got_a = a.inputs();
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(got_a[i].arm_id(), "arm-a");
    EXPECT_TRUE(got_a[i].pedal());
    EXPECT_DOUBLE_EQ(got_a[i].handle_displacement().dx_m(), 0.01 * i);
    EXPECT_EQ(got_a[i].input_seq(), static_cast<uint64_t>(i + 1));  // numbered per arm link
    EXPECT_THAT(got_a[i].operator_id(), ::testing::HasSubstr("alice"));
  }
  EXPECT_FALSE(got_a[5].pedal());  // the release
  EXPECT_EQ(got_a[5].input_seq(), 6u);
  // Issue 14: an input older than one already routed is dropped, not renumbered and forwarded.
  ASSERT_TRUE(console.SendInput("arm-b", true, 0.05, 1000005));
  ASSERT_TRUE(console.SendInput("arm-b", true, 0.09, 1000003));
  ASSERT_TRUE(console.SendInput("arm-b", true, 0.06, 1000006));
  ASSERT_TRUE(b.WaitFor([&] { return b.inputs_locked().size() == 3; }));
  ASSERT_TRUE(console.WaitFor([&] {
    for (const auto& v : console.views_locked()) {
      if (v.notice().find("stale input dropped") != std::string::npos) return true;
    }
    return false;
  }));
  std::vector<v1::OperatorInput> latest_b = b.inputs();
  ASSERT_EQ(latest_b.size(), 3u);
  EXPECT_DOUBLE_EQ(latest_b[1].handle_displacement().dx_m(), 0.05);
  EXPECT_DOUBLE_EQ(latest_b[2].handle_displacement().dx_m(), 0.06);
  std::vector<v1::OperatorInput> got_b = b.inputs();
  EXPECT_EQ(got_b[0].arm_id(), "arm-b");
  EXPECT_EQ(got_b[0].input_seq(), 1u);
  // Views say who controls what.
  ASSERT_TRUE(console.WaitFor([&] {
    const auto& v = console.views_locked();
    return !v.empty() && v.back().controlled_arm_id() == "arm-b" && v.back().arms_size() == 2;
  }));
  // Another console cannot take arm-b while desk holds it, but can take arm-a.
  FakeConsole other(channel_, kOperator2);
  ASSERT_TRUE(other.Open("laptop"));
  ASSERT_TRUE(other.SendInput("arm-b", true, 0.05));
  ASSERT_TRUE(other.WaitFor([&] {
    for (const auto& v : other.views_locked()) {
      if (v.notice().find("controlled by desk") != std::string::npos) return true;
    }
    return false;
  }));
  ASSERT_TRUE(other.SendInput("arm-a", true, 0.07));
  ASSERT_TRUE(a.WaitFor([&] { return a.inputs_locked().size() == 7; }));
  EXPECT_THAT(a.inputs().back().operator_id(), ::testing::HasSubstr("bob"));
  EXPECT_EQ(b.inputs().size(), 3u);  // nothing from `other` reached arm-b
  // Closing desk releases arm-b.
  console.Close();
  ASSERT_TRUE(b.WaitFor(
      [&] { return b.inputs_locked().size() == 4 && !b.inputs_locked().back().pedal(); }));
  // The audit log recorded who took and corrected which arm.
  server_->Shutdown();
  auto audit = *OpenDb()->ListAudit("arm-a", 0);
  bool saw_pedal = false;
  for (const auto& row : audit) saw_pedal |= row.action == "pedal_down";
  EXPECT_TRUE(saw_pedal);
}

// The arm's answer to a policy push: the version loaded (accepted) or refused.
v1::ArmToServer PolicyAck(const std::string& version, bool accepted = true) {
  v1::ArmToServer message;
  message.mutable_policy_ack()->set_version(version);
  message.mutable_policy_ack()->set_accepted(accepted);
  return message;
}

// A lockstep arm's awaiting telemetry, as drc-arm --clock lockstep sends it.
v1::ArmToServer Awaiting(uint64_t clock_step, double arm_time_s, const std::string& episode) {
  v1::ArmToServer m;
  v1::Telemetry* t = m.mutable_telemetry();
  t->set_mode(v1::ARM_MODE_AUTONOMOUS);
  t->mutable_pose()->set_qw(1);
  t->set_episode_id(episode);
  t->set_clock_step(clock_step);
  t->set_awaiting_input(true);
  t->set_arm_time_s(arm_time_s);
  return m;
}

// Camera frames go only to a console that asked for them, only for the arm it drives, and each
// set once; the registry keeps them apart from the telemetry every view and listing copies
// (issue 17).
TEST_F(ServerTest, ViewsCarryEachNewFramesOfTheDrivenArmOnceToAConsoleThatWantsThem) {
  StartServer();
  FakeArm a(channel_, kArm, "arm-a"), b(channel_, kArm, "arm-b");
  ASSERT_TRUE(a.Connect().ok());
  ASSERT_TRUE(b.Connect().ok());
  v1::CameraFrame frame;
  frame.set_camera("wrist");
  frame.set_width_px(320);
  frame.set_height_px(240);
  frame.set_jpeg(std::string(1000, 'j'));
  ASSERT_TRUE(a.SendTelemetry(1, {frame}));
  ASSERT_TRUE(b.SendTelemetry(1, {frame}));
  FakeConsole watching(channel_, kOperator), driving(channel_, kOperator2);
  ASSERT_TRUE(watching.Open("no-frames"));
  ASSERT_TRUE(driving.Open("with-frames", false, {}, true));
  ASSERT_TRUE(driving.SendInput("arm-a", false, 0.0, 1));
  const auto frames_of = [](const v1::ArmsView& view, const std::string& arm) {
    for (const v1::ArmState& state : view.arms()) {
      if (state.arm_id() == arm) return state.telemetry().frames_size();
    }
    return -1;
  };
  // The view that carries them (the one after the console took arm-a; later ones carry none).
  const auto with_frames_in = [&](const std::vector<v1::ArmsView>& views) {
    return std::find_if(views.begin(), views.end(), [&](const v1::ArmsView& view) {
      return view.controlled_arm_id() == "arm-a" && frames_of(view, "arm-a") == 1;
    });
  };
  ASSERT_TRUE(driving.WaitFor(
      [&] { return with_frames_in(driving.views_locked()) != driving.views_locked().end(); }));
  const std::vector<v1::ArmsView> first_views = driving.views();
  const v1::ArmsView with_frames = *with_frames_in(first_views);
  EXPECT_EQ(with_frames.arms(0).telemetry().frames(0).jpeg(), frame.jpeg());
  EXPECT_EQ(frames_of(with_frames, "arm-b"), 0);
  for (const v1::ArmsView& view : watching.views()) {
    EXPECT_LE(frames_of(view, "arm-a"), 0);  // -1: not in that view yet
    EXPECT_LE(frames_of(view, "arm-b"), 0);
  }
  v1::ListArmsRequest request;
  v1::ListArmsResponse listed;
  auto context = AuthedContext(kOperator);
  ASSERT_TRUE(v1::Operator::NewStub(channel_)->ListArms(context.get(), request, &listed).ok());
  ASSERT_EQ(listed.arms_size(), 2);
  for (const v1::ArmState& state : listed.arms()) EXPECT_EQ(state.telemetry().frames_size(), 0);
  // Each set of frames goes to the console once (it keeps showing the last): later views carry
  // none, a telemetry without frames does not take them away, and the next frames arrive in a
  // view of their own. Before, frameless telemetry (18 of 20 at drc-arm's defaults) cleared
  // them, so a view carried frames only when its tick fell right after a framed telemetry.
  ASSERT_TRUE(a.SendTelemetry(2));
  const size_t seen = driving.views().size();
  ASSERT_TRUE(driving.WaitFor([&] { return driving.views_locked().size() > seen + 2; }));
  const std::vector<v1::ArmsView> later_views = driving.views();
  for (size_t i = seen; i < later_views.size(); ++i) {
    EXPECT_EQ(frames_of(later_views[i], "arm-a"), 0) << i;
  }
  frame.set_jpeg(std::string(1000, 'k'));
  ASSERT_TRUE(a.SendTelemetry(3, {frame}));
  ASSERT_TRUE(a.SendTelemetry(4));  // right after: the new frames must still reach the view
  ASSERT_TRUE(driving.WaitFor([&] {
    for (const v1::ArmsView& view : driving.views_locked()) {
      for (const v1::ArmState& state : view.arms()) {
        if (state.arm_id() == "arm-a" && state.telemetry().frames_size() == 1 &&
            state.telemetry().frames(0).jpeg() == frame.jpeg()) {
          return true;
        }
      }
    }
    return false;
  }));
}

TEST_F(ServerTest, LockstepStepsAreAnsweredByTheirConsoleOrElseByTheServer) {
  StartServer();
  FakeArm arm(channel_, kArm, "arm-l");
  ASSERT_TRUE(arm.Connect().ok());
  // Nobody supervises it: the server answers "nothing" for the awaited step at once.
  ASSERT_TRUE(arm.Send(Awaiting(1, 0.0, "arm-l-ep-1")));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.inputs_locked().size() == 1; }));
  EXPECT_EQ(arm.inputs()[0].answers_step(), 1u);
  EXPECT_FALSE(arm.inputs()[0].pedal());

  // A lockstep console takes it over: a view per awaited step, and its answers reach the arm.
  FakeConsole console(channel_, kOperator);
  ASSERT_TRUE(console.Open("expert", false, {"arm-l"}));
  const size_t views_before = console.views().size();
  ASSERT_TRUE(arm.Send(Awaiting(2, 0.1, "arm-l-ep-1")));
  ASSERT_TRUE(console.WaitFor([&] {
    const auto& v = console.views_locked();
    return v.size() > views_before && v.back().arms_size() == 1 &&
           v.back().arms(0).telemetry().clock_step() == 2;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(arm.inputs().size(), 1u) << "the server must not answer for a supervised arm";
  v1::ConsoleToServer answer;
  answer.mutable_input()->set_arm_id("arm-l");
  answer.mutable_input()->set_input_seq(1);
  answer.mutable_input()->set_pedal(true);
  answer.mutable_input()->set_answers_step(2);
  ASSERT_TRUE(console.Send(answer));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.inputs_locked().size() == 2; }));
  EXPECT_EQ(arm.inputs()[1].answers_step(), 2u);
  EXPECT_TRUE(arm.inputs()[1].pedal());
  // Views are numbered in the order they were built.
  const std::vector<v1::ArmsView> views = console.views();
  for (size_t i = 1; i < views.size(); ++i) {
    EXPECT_LT(views[i - 1].sequence(), views[i].sequence());
  }

  // A second lockstep console for the same arm is refused.
  FakeConsole second(channel_, kOperator2);
  second.Open("other", false, {"arm-l"});
  EXPECT_EQ(second.WaitEnded().error_code(), grpc::StatusCode::FAILED_PRECONDITION);

  // "Stuck" is judged on the arm's clock: 3.2 s of arm time without motion since step 1, a
  // moment of wall time.
  for (int i = 3; i <= 33; ++i) {
    ASSERT_TRUE(arm.Send(Awaiting(i, 0.1 * (i - 1), "arm-l-ep-1")));
  }
  ASSERT_TRUE(console.WaitFor([&] {
    const auto& v = console.views_locked();
    if (v.empty() || v.back().arms_size() != 1) return false;
    if (v.back().arms(0).telemetry().clock_step() != 33) return false;
    for (const std::string& reason : v.back().arms(0).attention_reasons()) {
      if (reason.find("stuck 3.2 s") != std::string::npos) return true;
    }
    return false;
  }));

  // The console leaves while the arm waits: the server answers the awaited step.
  const size_t inputs_before = arm.inputs().size();
  console.Close();
  ASSERT_TRUE(arm.WaitFor([&] {
    for (size_t i = inputs_before; i < arm.inputs_locked().size(); ++i) {
      if (arm.inputs_locked()[i].answers_step() == 33) return true;
    }
    return false;
  }));
}

TEST_F(ServerTest, ASecondConnectionForAConnectedArmIsRefused) {
  StartServer();
  FakeArm first(channel_, kArm, "arm-1"), second(channel_, kArm, "arm-1");
  ASSERT_TRUE(first.Connect().ok());
  grpc::Status s = second.Connect();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::ALREADY_EXISTS) << s.error_message();
  EXPECT_TRUE(first.connected());
  first.Disconnect();
  // Once the first is gone the id is free again (the server notices the closed stream
  // asynchronously, so the reconnect is retried for up to a second).
  bool ok = false;
  for (int i = 0; i < 50 && !ok; ++i) {
    ok = second.Connect().ok();
    if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(ok);
}

// Issue 14: any arm token could claim any arm id. A named arm token is that arm only.
TEST_F(ServerTest, ANamedArmTokenConnectsOnlyAsItsArm) {
  StartServer();
  FakeArm impostor(channel_, kBoundArm, "arm-8");
  const grpc::Status refused = impostor.Connect();
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::PERMISSION_DENIED) << refused.error_message();
  EXPECT_NE(refused.error_message().find("arm-7"), std::string::npos) << refused.error_message();
  FakeArm own(channel_, kBoundArm, "arm-7");
  EXPECT_TRUE(own.Connect().ok());
  // A token without a name stays a fleet token: any id.
  FakeArm shared(channel_, kArm, "arm-8");
  EXPECT_TRUE(shared.Connect().ok());
}

// Issue 14: a small compressed request was inflated in full before its missing token was seen.
TEST_F(ServerTest, CompressedRequestsAreRefusedBeforeTheyAreInflated) {
  StartServer();
  auto policies = v1::Policies::NewStub(channel_);
  v1::ImportPolicyRequest request;
  request.set_artifact(std::string(8 << 20, '\0'));  // gzip makes this about 8 kB on the wire
  for (const std::string& token : {std::string(), std::string(kOperator)}) {
    auto context = AuthedContext(token);
    context->set_compression_algorithm(GRPC_COMPRESS_GZIP);
    v1::PolicyInfo info;
    auto writer = policies->ImportPolicy(context.get(), &info);
    writer->Write(request);
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED) << status.error_message();
  }
  v1::ListEpisodesRequest compressed;
  compressed.mutable_filter()->set_label(std::string(64, 'x'));
  auto context = AuthedContext(kViewer);
  context->set_compression_algorithm(GRPC_COMPRESS_GZIP);
  v1::ListEpisodesResponse listed;
  EXPECT_EQ(v1::Episodes::NewStub(channel_)
                ->ListEpisodes(context.get(), compressed, &listed)
                .error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
  // Uncompressed calls are unaffected.
  v1::ListArmsResponse arms;
  EXPECT_TRUE(v1::Operator::NewStub(channel_)
                  ->ListArms(AuthedContext(kViewer).get(), v1::ListArmsRequest(), &arms)
                  .ok());
}

// Issue 14: the receive limit is the largest legitimate message (proto/limits.h), not 64 MiB.
TEST_F(ServerTest, MessagesOverTheLargestLegitimateSizeAreRefusedByTheTransport) {
  StartServer();
  auto episodes = v1::Episodes::NewStub(channel_);
  auto list_with_label_of = [&](size_t bytes) {
    v1::ListEpisodesRequest request;
    request.mutable_filter()->set_label(std::string(bytes, 'x'));
    v1::ListEpisodesResponse response;
    return episodes->ListEpisodes(AuthedContext(kViewer).get(), request, &response);
  };
  const grpc::Status over = list_with_label_of(limits::kMaxServerReceiveBytes + 1);
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << over.error_message();
  // Just under the limit the message is read, and the handler's validation refuses the label.
  const grpc::Status under = list_with_label_of(limits::kMaxServerReceiveBytes - 64);
  EXPECT_EQ(under.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << under.error_message();
}

TEST_F(ServerTest, TokensAndRolesAreEnforced) {
  StartServer();
  // Unknown and missing tokens.
  FakeArm stranger(channel_, "not-a-token-at-all", "arm-x");
  EXPECT_EQ(stranger.Connect().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  FakeArm anonymous(channel_, "", "arm-x");
  EXPECT_EQ(anonymous.Connect().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // An operator token cannot be an arm; an arm token cannot operate.
  FakeArm wrong(channel_, kOperator, "arm-x");
  EXPECT_EQ(wrong.Connect().error_code(), grpc::StatusCode::PERMISSION_DENIED);
  FakeConsole arm_console(channel_, kArm);
  arm_console.Open("nope");
  EXPECT_EQ(arm_console.WaitEnded().error_code(), grpc::StatusCode::PERMISSION_DENIED);
  // A viewer may watch, not drive.
  FakeConsole viewer(channel_, kViewer);
  viewer.Open("wall", /*watch_only=*/false);
  EXPECT_EQ(viewer.WaitEnded().error_code(), grpc::StatusCode::PERMISSION_DENIED);
  FakeConsole watcher(channel_, kViewer);
  ASSERT_TRUE(watcher.Open("wall", /*watch_only=*/true));
  watcher.SendInput("arm-x", true, 0.01);
  EXPECT_EQ(watcher.WaitEnded().error_code(), grpc::StatusCode::PERMISSION_DENIED);
  // A viewer can neither deploy nor trigger training; a trainer can read steps.
  auto policies = v1::Policies::NewStub(channel_);
  v1::DeployRequest deploy;
  deploy.set_version("v1");
  v1::DeployResponse deployed;
  EXPECT_EQ(policies->Deploy(AuthedContext(kViewer).get(), deploy, &deployed).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  auto training = v1::Training::NewStub(channel_);
  v1::TriggerTrainingRequest trigger;
  trigger.set_task("harvest");
  v1::TrainingJob job;
  EXPECT_EQ(training->TriggerTraining(AuthedContext(kViewer).get(), trigger, &job).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  auto episodes = v1::Episodes::NewStub(channel_);
  v1::ReadStepsRequest read;
  auto read_context = AuthedContext(kTrainer);
  auto reader = episodes->ReadSteps(read_context.get(), read);
  v1::StepBatch batch;
  while (reader->Read(&batch)) {
  }
  EXPECT_TRUE(reader->Finish().ok());
  v1::ListEpisodesResponse list;
  EXPECT_EQ(episodes->ListEpisodes(AuthedContext("bogus-token-123").get(), {}, &list).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

// A policy trained elsewhere (drc-console policies import): checked and named by the server,
// and refused when it already claims a version.
// What drc-console policies import sends (the server does not look inside the module).
policy::ArtifactMetadata ImportedMetadata() {
  policy::ArtifactMetadata metadata;
  metadata.task = "harvest";
  metadata.job_id = "import";
  metadata.spec.model = "torchscript";
  metadata.normalization.observation_min.assign(policy::FrameDim(0), -1.0f);
  metadata.normalization.observation_max.assign(policy::FrameDim(0), 1.0f);
  metadata.normalization.action_min.assign(7, -1.0f);
  metadata.normalization.action_max.assign(7, 1.0f);
  return metadata;
}

// An import as a client streams it: `pieces` in order, the first naming the source and
// `declared_bytes`.
grpc::Status ImportPieces(v1::Policies::Stub& policies, const std::string& token,
                          const std::vector<std::string>& pieces, uint64_t declared_bytes,
                          v1::PolicyInfo* info) {
  auto context = AuthedContext(token);
  auto writer = policies.ImportPolicy(context.get(), info);
  for (size_t i = 0; i < pieces.size(); ++i) {
    v1::ImportPolicyRequest piece;
    piece.set_artifact(pieces[i]);
    if (i == 0) {
      piece.set_source("test.pt");
      piece.set_total_bytes(declared_bytes);
    }
    if (!writer->Write(piece)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

// A whole artifact in one piece, its size not declared (as a client of the unary ImportPolicy
// before 2026-12-23 sent it).
grpc::Status ImportPolicy(v1::Policies::Stub& policies, const std::string& token,
                          const std::string& bytes, v1::PolicyInfo* info) {
  return ImportPieces(policies, token, {bytes}, 0, info);
}

// Issue 14: an import streams in pieces, and a stream that declares or sends more than the
// server takes, or other than it declared, is refused before the rest is read.
TEST_F(ServerTest, ImportsArriveInPiecesAndTheirSizeIsBoundedBeforeTheRestIsRead) {
  StartServer();
  auto policies = v1::Policies::NewStub(channel_);
  const std::string artifact = policy::EncodeArtifact(ImportedMetadata(), "module bytes");
  const size_t third = artifact.size() / 3;
  const std::vector<std::string> pieces = {artifact.substr(0, third), artifact.substr(third, third),
                                           artifact.substr(2 * third)};
  v1::PolicyInfo info;
  const grpc::Status whole = ImportPieces(*policies, kOperator, pieces, artifact.size(), &info);
  ASSERT_TRUE(whole.ok()) << whole.error_message();
  EXPECT_EQ(info.model(), "torchscript");
  // The client library streams it the same way.
  absl::StatusOr<std::unique_ptr<client::ServerClient>> client = client::ServerClient::Create(
      {.server = "127.0.0.1:" + std::to_string(server_->port()), .token = kOperator});
  ASSERT_TRUE(client.ok());
  absl::StatusOr<v1::PolicyInfo> streamed = (*client)->ImportPolicy(artifact, "client.pt");
  ASSERT_TRUE(streamed.ok()) << streamed.status();
  EXPECT_NE(streamed->version(), info.version());

  const grpc::Status too_large =
      ImportPieces(*policies, kOperator, {"x"}, limits::kMaxImportedArtifactBytes + 1, &info);
  EXPECT_EQ(too_large.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(too_large.error_message().find("over this server's limit"), std::string::npos)
      << too_large.error_message();
  const grpc::Status more_than_declared = ImportPieces(*policies, kOperator, pieces, third, &info);
  EXPECT_EQ(more_than_declared.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const grpc::Status fewer_than_declared =
      ImportPieces(*policies, kOperator, {pieces[0], pieces[1]}, artifact.size(), &info);
  EXPECT_EQ(fewer_than_declared.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(fewer_than_declared.error_message().find("ended after"), std::string::npos)
      << fewer_than_declared.error_message();
  // Refused from the caller's role before any piece is read.
  EXPECT_EQ(ImportPieces(*policies, kViewer, pieces, artifact.size(), &info).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  // Only two versions were stored.
  v1::ListPoliciesResponse listed;
  ASSERT_TRUE(
      policies->ListPolicies(AuthedContext(kViewer).get(), v1::ListPoliciesRequest(), &listed)
          .ok());
  EXPECT_EQ(listed.policies_size(), 2);
}

TEST_F(ServerTest, ImportedPoliciesAreCheckedAndNamedByTheServer) {
  StartServer();
  auto policies = v1::Policies::NewStub(channel_);
  const policy::ArtifactMetadata metadata = ImportedMetadata();
  const std::string artifact = policy::EncodeArtifact(metadata, "module bytes");
  auto import = [&](const std::string& token, const std::string& bytes, v1::PolicyInfo* info) {
    return ImportPolicy(*policies, token, bytes, info);
  };
  v1::PolicyInfo info;
  EXPECT_EQ(import(kViewer, artifact, &info).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(import(kOperator, "", &info).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(import(kOperator, artifact.substr(0, artifact.size() - 1), &info).error_code(),
            grpc::StatusCode::DATA_LOSS);
  policy::ArtifactMetadata named = metadata;
  named.version = "v9";
  EXPECT_EQ(import(kOperator, policy::EncodeArtifact(named, "x"), &info).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  policy::ArtifactMetadata no_task = metadata;
  no_task.task.clear();
  EXPECT_EQ(import(kOperator, policy::EncodeArtifact(no_task, "x"), &info).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  ASSERT_TRUE(import(kOperator, artifact, &info).ok());
  EXPECT_EQ(info.version(), "v1");
  EXPECT_EQ(info.model(), "torchscript");
  EXPECT_EQ(info.task(), "harvest");
  ASSERT_TRUE(import(kOperator, artifact, &info).ok());
  EXPECT_EQ(info.version(), "v2");

  // The stored artifact carries the version the server gave it, and the module unchanged.
  v1::GetPolicyArtifactRequest get;
  get.set_version("v1");
  auto context = AuthedContext(kViewer);
  auto reader = policies->GetPolicyArtifact(context.get(), get);
  std::string bytes;
  for (v1::ArtifactChunk chunk; reader->Read(&chunk);) bytes += chunk.data();
  ASSERT_TRUE(reader->Finish().ok());
  absl::StatusOr<policy::Artifact> stored = policy::DecodeArtifact(bytes);
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_EQ(stored->metadata.version, "v1");
  EXPECT_EQ(stored->payload, "module bytes");
  v1::ListPoliciesResponse list;
  ASSERT_TRUE(policies->ListPolicies(AuthedContext(kViewer).get(), {}, &list).ok());
  EXPECT_EQ(list.policies_size(), 2);
}

// Issue 14: an undefined enum value in a command is refused before it reaches any arm.
TEST_F(ServerTest, UndefinedCommandValuesAreInvalidArguments) {
  StartServer();
  FakeArm arm(channel_, kArm, "arm-1");
  ASSERT_TRUE(arm.Connect().ok());
  auto ops = v1::Operator::NewStub(channel_);
  v1::CommandArmResponse response;
  v1::CommandArmRequest mode;
  mode.set_arm_id("arm-1");
  mode.mutable_mode()->set_command(static_cast<v1::ModeCommand::Command>(99));
  grpc::Status refused = ops->CommandArm(AuthedContext(kOperator).get(), mode, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), ::testing::HasSubstr("99 is not defined"));
  v1::CommandArmRequest episode;
  episode.set_arm_id("arm-1");
  episode.mutable_episode()->set_command(v1::EpisodeCommand::COMMAND_START);
  episode.mutable_episode()->set_method(static_cast<v1::CorrectionMethod>(7));
  EXPECT_EQ(ops->CommandArm(AuthedContext(kOperator).get(), episode, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  episode.mutable_episode()->set_method(v1::CORRECTION_METHOD_DRC);
  episode.mutable_episode()->set_dataset_tag(static_cast<v1::DatasetTag>(42));
  EXPECT_EQ(ops->CommandArm(AuthedContext(kOperator).get(), episode, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  episode.mutable_episode()->set_command(static_cast<v1::EpisodeCommand::Command>(5));
  EXPECT_EQ(ops->CommandArm(AuthedContext(kOperator).get(), episode, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServerTest, BadStepsAreRejectedAndTheRestStoredAndAcknowledged) {
  StartServer();
  FakeArm arm(channel_, kArm, "arm-1");
  ASSERT_TRUE(arm.Connect().ok());
  std::vector<v1::StepRecord> steps;
  for (uint32_t i = 0; i < 10; ++i) steps.push_back(MakeStep("ep-1", i, i < 3));
  steps[4].mutable_offset()->set_dx_m(std::nan(""));
  steps[7].set_episode_id("bad id with spaces");
  ASSERT_TRUE(arm.SendSteps(0, steps));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.acked_locked().size() == 8; }));
  std::set<std::pair<std::string, uint32_t>> acked = arm.acked();
  EXPECT_EQ(acked.count({"ep-1", 4}), 0u);
  // The stream survived: more steps go through, duplicates are acknowledged again.
  ASSERT_TRUE(arm.SendSteps(1, {MakeStep("ep-1", 4, false), MakeStep("ep-1", 0, true)}));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.acked_locked().size() == 9; }));
  // A malformed hello on a new stream is refused, an empty message is ignored.
  FakeArm bad(channel_, kArm, "bad arm id");
  EXPECT_EQ(bad.Connect().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_TRUE(arm.Send(v1::ArmToServer()));
  ASSERT_TRUE(arm.SendSteps(2, {MakeStep("ep-1", 7, false)}));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.acked_locked().size() == 10; }));
  server_->Shutdown();
  auto db = OpenDb();
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM steps"), 10);
  EXPECT_EQ(*db->IntegrityCheck(), "ok");
}

TEST_F(ServerTest, AnArmCannotWriteIntoAnotherArmsEpisode) {
  StartServer();
  FakeArm owner(channel_, kArm, "arm-1"), intruder(channel_, kArm, "arm-2");
  ASSERT_TRUE(owner.Connect().ok());
  ASSERT_TRUE(intruder.Connect().ok());
  v1::ArmToServer start;
  start.mutable_episode()->set_episode_id("ep-1");
  start.mutable_episode()->mutable_start()->set_task("harvest");
  start.mutable_episode()->mutable_start()->set_start_ns(testing::NowNs());
  ASSERT_TRUE(owner.Send(start));
  ASSERT_TRUE(owner.SendSteps(0, {MakeStep("ep-1", 0, false)}));
  ASSERT_TRUE(owner.WaitFor(
      [&] { return owner.acked_locked().size() == 1 && owner.episode_acks_locked().size() == 1; }));
  // arm-2 sends steps and an end (failed) for arm-1's episode: neither is stored nor acked; the
  // end is answered as rejected for good, naming the owner, so arm-2 stops re-sending it.
  ASSERT_TRUE(intruder.SendSteps(0, {MakeStep("ep-1", 1, false), MakeStep("ep-1", 2, false)}));
  v1::ArmToServer end;
  end.mutable_episode()->set_episode_id("ep-1");
  end.mutable_episode()->mutable_end()->set_score(0.0);
  end.mutable_episode()->mutable_end()->set_outcome("failed");
  ASSERT_TRUE(intruder.Send(end));
  // Its own episode goes through on the same stream, after the refused messages.
  ASSERT_TRUE(intruder.SendSteps(1, {MakeStep("ep-2", 0, false)}));
  ASSERT_TRUE(intruder.WaitFor([&] { return intruder.acked_locked().size() == 1; }));
  EXPECT_EQ(intruder.acked().count({"ep-2", 0}), 1u);
  EXPECT_TRUE(intruder.episode_acks().empty());
  ASSERT_TRUE(intruder.WaitFor([&] { return intruder.rejected_events_locked().size() == 1; }));
  const v1::RejectedEpisodeEvent refused_end = intruder.rejected_events()[0];
  EXPECT_EQ(refused_end.episode_id(), "ep-1");
  EXPECT_FALSE(refused_end.start());
  EXPECT_THAT(refused_end.reason(), ::testing::HasSubstr("belongs to arm arm-1"));
  EXPECT_TRUE(owner.rejected_events().empty());
  // An invalid event (an episode start with an undefined method) is answered the same way.
  v1::ArmToServer bad_start;
  bad_start.mutable_episode()->set_episode_id("ep-3");
  bad_start.mutable_episode()->mutable_start()->set_task("harvest");
  bad_start.mutable_episode()->mutable_start()->set_method(static_cast<v1::CorrectionMethod>(99));
  ASSERT_TRUE(intruder.Send(bad_start));
  ASSERT_TRUE(intruder.WaitFor([&] { return intruder.rejected_events_locked().size() == 2; }));
  EXPECT_EQ(intruder.rejected_events()[1].episode_id(), "ep-3");
  EXPECT_TRUE(intruder.rejected_events()[1].start());
  EXPECT_FALSE(intruder.rejected_events()[1].reason().empty());
  auto episodes = v1::Episodes::NewStub(channel_);
  v1::GetEpisodeRequest get;
  get.set_episode_id("ep-1");
  v1::GetEpisodeResponse one;
  ASSERT_TRUE(episodes->GetEpisode(AuthedContext(kViewer).get(), get, &one).ok());
  EXPECT_EQ(one.steps_size(), 1);
  EXPECT_FALSE(one.episode().ended());
  EXPECT_EQ(one.episode().arm_id(), "arm-1");
  server_->Shutdown();
  EXPECT_EQ(*OpenDb()->QueryInt("SELECT COUNT(*) FROM steps WHERE episode_id = 'ep-1'"), 1);
}

// Issue 14: a step the server will never store is answered as rejected, with its reason, so
// the arm can stop re-sending it; one that is merely new (an episode never started) is stored.
// The metrics and the shutdown line count the same rejected steps.
TEST_F(ServerTest, RejectedStepsAreAnsweredWithTheirReasonAndCountedAlike) {
  options_.metrics_address = "127.0.0.1:0";
  StartServer();
  FakeArm owner(channel_, kArm, "arm-1"), intruder(channel_, kArm, "arm-2");
  ASSERT_TRUE(owner.Connect().ok());
  ASSERT_TRUE(intruder.Connect().ok());
  ASSERT_TRUE(owner.SendSteps(0, {MakeStep("ep-1", 0, false)}));
  ASSERT_TRUE(owner.WaitFor([&] { return owner.acked_locked().size() == 1; }));
  // arm-2: two steps into arm-1's episode (refused by the store), one invalid step and one
  // step of an episode it never started (stored: the episode becomes arm-2's).
  std::vector<v1::StepRecord> steps = {MakeStep("ep-1", 1, false), MakeStep("ep-1", 2, false),
                                       MakeStep("ep-2", 5, false), MakeStep("ep-2", 0, false)};
  steps[2].mutable_offset()->set_dx_m(std::nan(""));
  ASSERT_TRUE(intruder.SendSteps(0, steps));
  ASSERT_TRUE(intruder.WaitFor([&] {
    return intruder.rejected_locked().size() == 3 && intruder.acked_locked().size() == 1;
  }));
  EXPECT_EQ(intruder.acked().count({"ep-2", 0}), 1u);
  std::map<std::pair<std::string, uint32_t>, std::string> reasons;
  for (const v1::RejectedStep& r : intruder.rejected()) {
    reasons[{r.episode_id(), r.step_index()}] = r.reason();
  }
  ASSERT_EQ(reasons.size(), 3u);
  auto reason = [&](const std::string& episode, uint32_t step) { return reasons[{episode, step}]; };
  EXPECT_THAT(reason("ep-1", 1), ::testing::HasSubstr("belongs to arm arm-1"));
  EXPECT_THAT(reason("ep-1", 2), ::testing::HasSubstr("belongs to arm arm-1"));
  EXPECT_THAT(reason("ep-2", 5), ::testing::HasSubstr("offset has a non-finite value"));
  EXPECT_TRUE(owner.rejected().empty());

  const std::string metrics = ScrapeMetrics(server_->metrics_port());
  EXPECT_THAT(metrics, ::testing::HasSubstr("\ndrc_steps_ingested_total{outcome=\"rejected\"} 3"));
  EXPECT_THAT(metrics, ::testing::HasSubstr("\ndrc_steps_ingested_total{outcome=\"stored\"} 2"));
  EXPECT_THAT(metrics, ::testing::HasSubstr("\ndrc_bad_messages_total 1"));
  server_->Shutdown();
  // What the shutdown line printed.
  const server::Metrics::StepTotals totals = server_->step_totals();
  EXPECT_EQ(totals.stored, 2u);
  EXPECT_EQ(totals.rejected(), 3u);
  EXPECT_EQ(totals.invalid, 1u);
  EXPECT_EQ(totals.refused_by_store, 2u);
  EXPECT_EQ(totals.failed, 0u);
  EXPECT_EQ(*OpenDb()->QueryInt("SELECT COUNT(*) FROM steps"), 2);
}

TEST_F(ServerTest, EpisodesAreQueryableAndCountsComeFromSteps) {
  StartServer();
  FakeArm arm(channel_, kArm, "arm-1");
  ASSERT_TRUE(arm.Connect().ok());
  auto event = [&](const std::string& id, bool start, int round, double score) {
    v1::ArmToServer m;
    m.mutable_episode()->set_episode_id(id);
    if (start) {
      auto* s = m.mutable_episode()->mutable_start();
      s->set_task("harvest");
      s->set_object("raspberry");
      s->set_method(v1::CORRECTION_METHOD_DRC);
      s->set_dataset_tag(v1::DATASET_TAG_CORRECTED);
      s->set_round(round);
      s->set_decay_rate(0.1);
      s->set_policy_version("v1");
      s->set_start_ns(testing::NowNs());
    } else {
      m.mutable_episode()->mutable_end()->set_score(score);
      m.mutable_episode()->mutable_end()->set_step_count(999);  // not trusted
      m.mutable_episode()->mutable_end()->set_outcome(score == 1 ? "success" : "failed");
    }
    ASSERT_TRUE(arm.Send(m));
  };
  // Two episodes of round 1: intervention rates 0.2 and 0.4.
  for (int e = 0; e < 2; ++e) {
    std::string id = "ep-" + std::to_string(e);
    event(id, true, 1, 0);
    std::vector<v1::StepRecord> steps;
    for (uint32_t i = 0; i < 10; ++i) steps.push_back(MakeStep(id, i, i < uint32_t(2 + 2 * e)));
    ASSERT_TRUE(arm.SendSteps(e, steps));
    event(id, false, 1, e == 0 ? 1.0 : 0.0);
  }
  ASSERT_TRUE(arm.WaitFor(
      [&] { return arm.acked_locked().size() == 20 && arm.episode_acks_locked().size() == 4; }));
  auto episodes = v1::Episodes::NewStub(channel_);
  v1::ListEpisodesRequest list;
  list.mutable_filter()->set_task("harvest");
  list.mutable_filter()->set_ended_only(true);
  list.mutable_page()->set_page_size(1);
  v1::ListEpisodesResponse page;
  ASSERT_TRUE(episodes->ListEpisodes(AuthedContext(kViewer).get(), list, &page).ok());
  ASSERT_EQ(page.episodes_size(), 1);
  EXPECT_FALSE(page.next_page_token().empty());
  list.mutable_page()->set_page_token(page.next_page_token());
  v1::ListEpisodesResponse page2;
  ASSERT_TRUE(episodes->ListEpisodes(AuthedContext(kViewer).get(), list, &page2).ok());
  ASSERT_EQ(page2.episodes_size(), 1);
  EXPECT_TRUE(page2.next_page_token().empty());

  v1::GetEpisodeRequest get;
  get.set_episode_id("ep-1");
  v1::GetEpisodeResponse one;
  ASSERT_TRUE(episodes->GetEpisode(AuthedContext(kViewer).get(), get, &one).ok());
  EXPECT_EQ(one.steps_size(), 10);
  EXPECT_EQ(one.episode().step_count(), 10u);
  EXPECT_EQ(one.episode().intervention_steps(), 4u);
  EXPECT_DOUBLE_EQ(one.episode().intervention_rate(), 0.4);
  EXPECT_EQ(one.episode().arm_id(), "arm-1");
  // Segments: 4 held, then a released DRC offset at s = 0.5 (MakeStep) is still decaying.
  ASSERT_EQ(one.step_segments_size(), 10);
  EXPECT_EQ(one.step_segments(0), v1::STEP_SEGMENT_HELD);
  EXPECT_EQ(one.step_segments(4), v1::STEP_SEGMENT_DECAYING);
  EXPECT_EQ(one.episode().held_steps(), 4u);
  EXPECT_EQ(one.episode().decaying_steps(), 6u);
  EXPECT_EQ(one.episode().takeover_steps(), 0u);
  EXPECT_DOUBLE_EQ(one.episode().outcome_score(), 0.0);

  // An operator's mark wins over the score; viewers may not mark; nonsense is refused.
  v1::MarkEpisodeRequest mark;
  mark.set_episode_id("ep-1");
  mark.set_outcome("success");
  v1::EpisodeSummary marked;
  EXPECT_EQ(episodes->MarkEpisode(AuthedContext(kViewer).get(), mark, &marked).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  ASSERT_TRUE(episodes->MarkEpisode(AuthedContext(kOperator).get(), mark, &marked).ok());
  EXPECT_EQ(marked.operator_outcome(), "success");
  EXPECT_DOUBLE_EQ(marked.outcome_score(), 1.0);
  EXPECT_DOUBLE_EQ(marked.score(), 0.0);
  mark.set_outcome("brilliant");
  EXPECT_EQ(episodes->MarkEpisode(AuthedContext(kOperator).get(), mark, &marked).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  mark.set_episode_id("missing");
  mark.set_outcome("failure");
  EXPECT_EQ(episodes->MarkEpisode(AuthedContext(kOperator).get(), mark, &marked).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::ListEpisodesRequest good;
  good.mutable_filter()->set_min_outcome_score(1.0);
  v1::ListEpisodesResponse good_ones;
  ASSERT_TRUE(episodes->ListEpisodes(AuthedContext(kViewer).get(), good, &good_ones).ok());
  ASSERT_EQ(good_ones.episodes_size(), 2);  // ep-0 scored 1, ep-1 was marked a success
  get.set_episode_id("missing");
  EXPECT_EQ(episodes->GetEpisode(AuthedContext(kViewer).get(), get, &one).error_code(),
            grpc::StatusCode::NOT_FOUND);

  v1::GetStatsResponse stats;
  ASSERT_TRUE(episodes->GetStats(AuthedContext(kViewer).get(), {}, &stats).ok());
  ASSERT_EQ(stats.intervention_size(), 1);
  EXPECT_NEAR(stats.intervention(0).mean_rate(), 0.3, 1e-12);
  EXPECT_NEAR(stats.intervention(0).std_rate(), std::sqrt(0.02), 1e-12);
  ASSERT_EQ(stats.success_size(), 1);
  EXPECT_DOUBLE_EQ(stats.success(0).mean_score(), 0.5);

  v1::ReadStepsRequest read;
  read.add_episode_ids("ep-0");
  read.add_episode_ids("ep-1");
  read.set_batch_size(7);
  auto read_context = AuthedContext(kTrainer);
  auto reader = episodes->ReadSteps(read_context.get(), read);
  v1::StepBatch batch;
  std::vector<std::pair<std::string, uint32_t>> order;
  while (reader->Read(&batch)) {
    EXPECT_LE(batch.steps_size(), 7);
    for (const auto& s : batch.steps()) order.push_back({s.episode_id(), s.step_index()});
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(order.size(), 20u);
  EXPECT_TRUE(std::is_sorted(order.begin(), order.end()));

  v1::ListEpisodesRequest bad;
  bad.mutable_filter()->set_arm_id("no spaces allowed");
  EXPECT_EQ(episodes->ListEpisodes(AuthedContext(kViewer).get(), bad, &page).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServerTest, TrainingWithoutATrainerFailsWithFailedPrecondition) {
  StartServer();
  auto training = v1::Training::NewStub(channel_);
  v1::TriggerTrainingRequest trigger;
  trigger.set_task("harvest");
  v1::TrainingJob job;
  grpc::Status s = training->TriggerTraining(AuthedContext(kOperator).get(), trigger, &job);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(s.error_message(), ::testing::HasSubstr("--trainer"));
}

// A trainer that streams progress and then an artifact made from the request.
class FakeTrainer final : public v1::Trainer::Service {
 public:
  grpc::Status Train(grpc::ServerContext* context, const v1::TrainRequest* request,
                     grpc::ServerWriter<v1::TrainUpdate>* writer) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      requests_.push_back(*request);
      auto it = context->client_metadata().find("authorization");
      auth_ = it == context->client_metadata().end()
                  ? ""
                  : std::string(it->second.data(), it->second.size());
    }
    for (uint32_t epoch = 1; epoch <= 3; ++epoch) {
      v1::TrainUpdate u;
      u.mutable_progress()->set_epoch(epoch);
      u.mutable_progress()->set_total_epochs(3);
      u.mutable_progress()->set_loss(1.0 / epoch);
      writer->Write(u);
    }
    std::string artifact(3 * 1000 * 1000 + 17, 'w');
    artifact += request->version();
    std::string sha = common::Sha256Hex(artifact);
    for (size_t off = 0; off < artifact.size(); off += 1 << 20) {
      v1::TrainUpdate u;
      auto* c = u.mutable_artifact();
      c->set_offset(off);
      c->set_data(artifact.substr(off, 1 << 20));
      c->set_total_bytes(artifact.size());
      c->set_sha256_hex(sha);
      c->set_last(off + (1 << 20) >= artifact.size());
      writer->Write(u);
    }
    return grpc::Status::OK;
  }
  std::mutex mu_;
  std::vector<v1::TrainRequest> requests_;
  std::string auth_;
};

// Serves `trainer` on a free loopback port and points `options` at it; null if it could not bind.
std::unique_ptr<grpc::Server> ServeTrainer(v1::Trainer::Service& trainer,
                                           server::ServerOptions& options) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&trainer);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (port == 0) return nullptr;
  options.trainer_address = "127.0.0.1:" + std::to_string(port);
  return server;
}

// One DRC-corrected harvest episode of two steps (the first with the pedal down) that fully
// succeeded, sent as the arm's `index`-th batch.
bool SendCorrectedEpisode(FakeArm& arm, const std::string& id, int index) {
  v1::ArmToServer start;
  start.mutable_episode()->set_episode_id(id);
  start.mutable_episode()->mutable_start()->set_task("harvest");
  start.mutable_episode()->mutable_start()->set_dataset_tag(v1::DATASET_TAG_CORRECTED);
  start.mutable_episode()->mutable_start()->set_method(v1::CORRECTION_METHOD_DRC);
  v1::ArmToServer end;
  end.mutable_episode()->set_episode_id(id);
  end.mutable_episode()->mutable_end()->set_score(1);
  return arm.Send(start) && arm.SendSteps(index, {MakeStep(id, 0, true), MakeStep(id, 1, false)}) &&
         arm.Send(end);
}

TEST_F(ServerTest, AutoTriggerTrainsStoresAndDeploysToArmsOfTheTask) {
  FakeTrainer trainer;
  std::unique_ptr<grpc::Server> trainer_server = ServeTrainer(trainer, options_);
  ASSERT_NE(trainer_server, nullptr);
  options_.trainer_token = "secret-for-trainer";
  options_.retrain_every = 2;
  StartServer();

  FakeArm arm(channel_, kArm, "arm-1"), wiper(channel_, kArm, "arm-w", "wipe");
  ASSERT_TRUE(arm.Connect().ok());
  ASSERT_TRUE(wiper.Connect().ok());
  for (int e = 0; e < 2; ++e) {
    std::string id = "c-" + std::to_string(e);
    ASSERT_TRUE(SendCorrectedEpisode(arm, id, e));
  }
  // The second corrected episode triggers a job; its policy is pushed to the harvest arm only.
  ASSERT_TRUE(arm.WaitFor(
      [&] {
        const auto& c = arm.chunks_locked();
        return !c.empty() && c.back().offset() + c.back().data().size() == c.back().total_bytes();
      },
      20));
  std::vector<v1::PolicyChunk> chunks = arm.policy_chunks();
  std::string assembled;
  for (const auto& c : chunks) {
    EXPECT_EQ(c.offset(), assembled.size());
    EXPECT_LE(c.data().size(), 1u << 20);
    assembled += c.data();
  }
  EXPECT_EQ(common::Sha256Hex(assembled), chunks[0].sha256_hex());
  EXPECT_EQ(chunks[0].version(), "v1");
  EXPECT_TRUE(wiper.policy_chunks().empty());
  {
    std::lock_guard<std::mutex> lock(trainer.mu_);
    ASSERT_EQ(trainer.requests_.size(), 1u);
    EXPECT_EQ(trainer.requests_[0].dataset().corrected_episode_ids_size(), 2);
    EXPECT_EQ(trainer.requests_[0].version(), "v1");
    EXPECT_EQ(trainer.auth_, "Bearer secret-for-trainer");
  }
  // An ack for a version never pushed to the arm is ignored; the pushed one counts.
  ASSERT_TRUE(arm.Send(PolicyAck("v9")));
  auto ops = v1::Operator::NewStub(channel_);
  v1::ListArmsResponse arms;
  for (int i = 0; i < 25; ++i) {  // the old server took it as the arm's version within ms
    arms.Clear();
    ASSERT_TRUE(ops->ListArms(AuthedContext(kViewer).get(), {}, &arms).ok());
    for (const v1::ArmState& state : arms.arms()) {
      ASSERT_NE(state.policy_version(), "v9") << state.arm_id();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(arm.Send(PolicyAck("v1")));

  auto training = v1::Training::NewStub(channel_);
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(training->ListJobs(AuthedContext(kViewer).get(), {}, &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 1);
  EXPECT_EQ(jobs.jobs(0).state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(jobs.jobs(0).result_policy_version(), "v1");
  EXPECT_THAT(jobs.jobs(0).trigger(), ::testing::HasSubstr("auto"));
  // A misspelt task is named as unknown, with the tasks the store does have.
  v1::TriggerTrainingRequest misspelt;
  misspelt.set_task("harvst");
  v1::TrainingJob misspelt_job;
  const grpc::Status misspelt_status =
      training->TriggerTraining(AuthedContext(kOperator).get(), misspelt, &misspelt_job);
  EXPECT_EQ(misspelt_status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(misspelt_status.error_message(),
              ::testing::HasSubstr("unknown task: the stored episodes are of harvest"));
  // An undefined batch mixing is refused, naming the ones there are.
  v1::TriggerTrainingRequest undefined_mixing;
  undefined_mixing.set_task("harvest");
  undefined_mixing.mutable_config()->set_mixing(static_cast<v1::TrainingConfig::Mixing>(7));
  const grpc::Status mixing_status =
      training->TriggerTraining(AuthedContext(kOperator).get(), undefined_mixing, &misspelt_job);
  EXPECT_EQ(mixing_status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(mixing_status.error_message(),
              ::testing::HasSubstr("mixing 7 is not DEFAULT, EQUAL or PROPORTIONAL"));
  // So is an action frame other than base and gripper.
  v1::TriggerTrainingRequest undefined_frame;
  undefined_frame.set_task("harvest");
  undefined_frame.mutable_config()->set_action_frame("camera");
  const grpc::Status frame_status =
      training->TriggerTraining(AuthedContext(kOperator).get(), undefined_frame, &misspelt_job);
  EXPECT_EQ(frame_status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(frame_status.error_message(),
              ::testing::HasSubstr("action_frame 'camera' is not base or gripper"));

  auto policies = v1::Policies::NewStub(channel_);
  v1::ListPoliciesResponse list;
  bool acked = false;
  for (int i = 0; i < 100 && !acked; ++i) {
    list.Clear();
    ASSERT_TRUE(policies->ListPolicies(AuthedContext(kViewer).get(), {}, &list).ok());
    acked = list.policies_size() == 1 && list.policies(0).arms_size() == 1;
    if (!acked) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(acked);
  EXPECT_EQ(list.policies(0).sha256_hex(), chunks[0].sha256_hex());
  EXPECT_DOUBLE_EQ(list.policies(0).metrics().at("final_loss"), 1.0 / 3);

  // An explicit dataset must hold stored episodes of the job's task.
  v1::TriggerTrainingRequest mixed;
  mixed.set_task("wipe");
  mixed.mutable_dataset()->add_corrected_episode_ids("c-0");
  v1::TrainingJob refused;
  grpc::Status wrong_task =
      training->TriggerTraining(AuthedContext(kOperator).get(), mixed, &refused);
  EXPECT_EQ(wrong_task.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(wrong_task.error_message(), ::testing::HasSubstr("'harvest' episode"));
  mixed.set_task("harvest");
  mixed.mutable_dataset()->add_corrected_episode_ids("never-recorded");
  EXPECT_EQ(training->TriggerTraining(AuthedContext(kOperator).get(), mixed, &refused).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // A manual trigger with watch; then rollback returns the arm to v1.
  v1::TriggerTrainingRequest trigger;
  trigger.set_task("harvest");
  v1::TrainingJob job;
  ASSERT_TRUE(training->TriggerTraining(AuthedContext(kOperator).get(), trigger, &job).ok());
  EXPECT_EQ(job.base_policy_version(), "v1");
  v1::GetJobRequest watch;
  watch.set_job_id(job.job_id());
  auto watch_context = AuthedContext(kViewer);
  auto watcher = training->WatchJob(watch_context.get(), watch);
  v1::TrainingJob seen;
  v1::JobState last = v1::JOB_STATE_UNSPECIFIED;
  while (watcher->Read(&seen)) last = seen.state();
  ASSERT_TRUE(watcher->Finish().ok());
  EXPECT_EQ(last, v1::JOB_STATE_SUCCEEDED);
  v1::DeployRequest deploy;
  deploy.set_version("v2");
  deploy.add_arm_ids("arm-1");
  v1::DeployResponse deployed;
  ASSERT_TRUE(policies->Deploy(AuthedContext(kOperator).get(), deploy, &deployed).ok());
  EXPECT_THAT(deployed.arm_ids(), ::testing::ElementsAre("arm-1"));
  ASSERT_TRUE(arm.WaitFor([&] {
    const auto& c = arm.chunks_locked();
    return c.back().version() == "v2" &&
           c.back().offset() + c.back().data().size() == c.back().total_bytes();
  }));
  ASSERT_TRUE(arm.Send(PolicyAck("v2")));
  deploy.set_version("v9");
  EXPECT_EQ(policies->Deploy(AuthedContext(kOperator).get(), deploy, &deployed).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::RollbackRequest rollback;
  rollback.add_arm_ids("arm-1");
  for (int i = 0; i < 100; ++i) {  // wait until the server has seen the v2 ack
    v1::ListPoliciesResponse l;
    ASSERT_TRUE(policies->ListPolicies(AuthedContext(kViewer).get(), {}, &l).ok());
    if (l.rollout_size() > 0 && l.rollout(0).acked_version() == "v2") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(policies->Rollback(AuthedContext(kOperator).get(), rollback, &deployed).ok());
  EXPECT_THAT(deployed.arm_ids(), ::testing::ElementsAre("arm-1"));
  ASSERT_TRUE(arm.WaitFor([&] { return arm.chunks_locked().back().version() == "v1"; }));
  // The trainer can fetch an artifact back.
  v1::GetPolicyArtifactRequest get;
  get.set_version("v2");
  auto artifact_context = AuthedContext(kTrainer);
  auto artifact = policies->GetPolicyArtifact(artifact_context.get(), get);
  v1::ArtifactChunk chunk;
  std::string bytes;
  bool saw_last = false;
  while (artifact->Read(&chunk)) {
    bytes += chunk.data();
    saw_last = chunk.last();
  }
  ASSERT_TRUE(artifact->Finish().ok());
  EXPECT_TRUE(saw_last);
  EXPECT_EQ(common::Sha256Hex(bytes), chunk.sha256_hex());

  // The correction selection's episode choice: refused when it is malformed or leaves nothing,
  // and an operator's mark decides an outcome threshold.
  v1::TriggerTrainingRequest selective;
  selective.set_task("harvest");
  selective.mutable_dataset()->add_corrected_episode_ids("c-0");
  selective.mutable_dataset()->add_corrected_episode_ids("c-1");
  v1::CorrectionSelection* selection = selective.mutable_config()->mutable_corrections();
  selection->add_methods(v1::CORRECTION_METHOD_ABSOLUTE);  // c-0 and c-1 are not absolute
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::FAILED_PRECONDITION);
  selection->clear_methods();
  selection->add_methods(v1::CORRECTION_METHOD_TELEOP);
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::INVALID_ARGUMENT);
  selection->clear_methods();
  selection->set_exclude_before_press_steps(1001);
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::INVALID_ARGUMENT);
  selection->set_exclude_before_press_steps(13);
  selection->set_relabel_before_press_steps(13);
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::INVALID_ARGUMENT);  // both set
  selection->set_exclude_before_press_steps(0);
  selection->set_relabel_before_press_steps(1001);
  const grpc::Status too_many =
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused);
  EXPECT_EQ(too_many.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(too_many.error_message(),
              ::testing::HasSubstr("corrections.relabel_before_press_steps must be at most 1000"));
  selection->clear_relabel_before_press_steps();
  selection->clear_exclude_before_press_steps();
  selection->set_min_outcome_score(1.5);
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::INVALID_ARGUMENT);
  auto episodes = v1::Episodes::NewStub(channel_);
  v1::MarkEpisodeRequest mark;
  mark.set_episode_id("c-1");
  mark.set_outcome("failure");
  v1::EpisodeSummary marked;
  ASSERT_TRUE(episodes->MarkEpisode(AuthedContext(kOperator).get(), mark, &marked).ok());
  selection->set_min_outcome_score(1.0);
  v1::TrainingJob selected;
  ASSERT_TRUE(training->TriggerTraining(AuthedContext(kOperator).get(), selective, &selected).ok());
  EXPECT_THAT(selected.dataset().corrected_episode_ids(), ::testing::ElementsAre("c-0"));

  // An imported TorchScript policy takes the next version (none a job has taken) and is never
  // the default parent: drc's trainer cannot continue from it.
  v1::PolicyInfo imported;
  ASSERT_TRUE(ImportPolicy(*policies, kOperator,
                           policy::EncodeArtifact(ImportedMetadata(), "module"), &imported)
                  .ok());
  EXPECT_EQ(imported.model(), "torchscript");
  v1::TrainingJob after_import;
  ASSERT_TRUE(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &after_import).ok());
  EXPECT_EQ(after_import.base_policy_version(), selected.base_policy_version());
  selective.set_base_policy_version(imported.version());
  EXPECT_EQ(
      training->TriggerTraining(AuthedContext(kOperator).get(), selective, &refused).error_code(),
      grpc::StatusCode::FAILED_PRECONDITION);
  trainer_server->Shutdown();
}

// An automatic job trains drc-experiment's main protocol: the task's own corrections (with
// the exclusion before presses asked for), the gripper frame, the trainer's epochs, and every
// update from the policy trained from scratch (not the newest).
TEST_F(ServerTest, AutoTriggerTrainsTheMainProtocolFromThePretrainedPolicy) {
  FakeTrainer trainer;
  std::unique_ptr<grpc::Server> trainer_server = ServeTrainer(trainer, options_);
  ASSERT_NE(trainer_server, nullptr);
  options_.retrain_every = 1;
  options_.retraining.exclude_before_press_steps = 13;
  StartServer();
  FakeArm arm(channel_, kArm, "arm-1");
  ASSERT_TRUE(arm.Connect().ok());
  auto training = v1::Training::NewStub(channel_);
  for (int e = 0; e < 3; ++e) {
    const std::string id = "c-" + std::to_string(e);
    ASSERT_TRUE(SendCorrectedEpisode(arm, id, e));
    // Each job finishes before the next episode, so each has the policies before it.
    bool done = false;
    for (int i = 0; i < 500 && !done; ++i) {
      v1::ListJobsResponse jobs;
      ASSERT_TRUE(training->ListJobs(AuthedContext(kViewer).get(), {}, &jobs).ok());
      // ListJobs gives the newest first: the job just queued is jobs(0).
      done = jobs.jobs_size() == e + 1 && jobs.jobs(0).state() == v1::JOB_STATE_SUCCEEDED;
      if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(done) << "job " << e + 1;
  }
  std::lock_guard<std::mutex> lock(trainer.mu_);
  ASSERT_EQ(trainer.requests_.size(), 3u);
  absl::StatusOr<v1::CorrectionSelection> harvest_mode =
      convert::CorrectionSelectionNamed("all-successful");
  ASSERT_TRUE(harvest_mode.ok());
  harvest_mode->set_exclude_before_press_steps(13);
  // The first from scratch in the gripper frame; the updates keep their parent's frame.
  EXPECT_EQ(trainer.requests_[0].config().action_frame(), "gripper");
  EXPECT_EQ(trainer.requests_[1].config().action_frame(), "");
  for (const v1::TrainRequest& request : trainer.requests_) {
    EXPECT_EQ(request.config().epochs(), 0u);  // the trainer's: 1500 from scratch, 500 after
    EXPECT_EQ(request.config().corrections().SerializeAsString(),
              harvest_mode->SerializeAsString());
  }
  EXPECT_EQ(trainer.requests_[0].parent_version(), "");
  EXPECT_EQ(trainer.requests_[1].parent_version(), "v1");
  EXPECT_EQ(trainer.requests_[2].parent_version(), "v1");  // "newest" would be v2
}

TEST_F(ServerTest, KeepalivesMeasureRoundTripAndSilentArmsAreDropped) {
  StartServer();
  FakeArm arm(channel_, kArm, "arm-1");
  ASSERT_TRUE(arm.Connect().ok());
  // Keepalives come every 250 ms: two within a few seconds, or the server sends none.
  ASSERT_TRUE(arm.WaitFor([&] { return arm.pings_locked() >= 2; }, 5)) << arm.pings();
  auto ops = v1::Operator::NewStub(channel_);
  v1::ListArmsResponse arms;
  ASSERT_TRUE(ops->ListArms(AuthedContext(kViewer).get(), {}, &arms).ok());
  ASSERT_EQ(arms.arms_size(), 1);
  EXPECT_TRUE(arms.arms(0).connected());
  EXPECT_GT(arms.arms(0).round_trip_s(), 0);
  EXPECT_LT(arms.arms(0).round_trip_s(), 0.1);
  // An arm that stops answering is closed within about a second.
  arm.set_auto_pong(false);
  ASSERT_TRUE(arm.WaitFor([&] { return !arm.connected_locked(); }, 3));
  arms.Clear();
  ASSERT_TRUE(ops->ListArms(AuthedContext(kViewer).get(), {}, &arms).ok());
  EXPECT_FALSE(arms.arms(0).connected());
}

}  // namespace
}  // namespace drc
