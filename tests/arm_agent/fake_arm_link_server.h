#ifndef DRC_TESTS_ARM_AGENT_FAKE_ARM_LINK_SERVER_H_
#define DRC_TESTS_ARM_AGENT_FAKE_ARM_LINK_SERVER_H_

// An in-process stand-in for drc-server's ArmLink side, for tests of drc-arm's agent. It listens
// on 127.0.0.1 only, accepts the hello of one arm at a time, answers with a HelloAck, pings every
// `ping_period_s`, stores the StepBatch steps it receives keyed by (episode_id, step_index) and
// counts duplicates, stores episode events, and acknowledges both after storing (unless acks are
// switched off). It can send the connected arm operator input, episode commands, policy chunks.
//
// The store outlives the gRPC server, so a test can Stop() the server mid-episode and Start() it
// again on the same port: the store then holds what both incarnations received.
//
// Thread-safety: every public method may be called from any thread.

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "drc/v1/arm_link.grpc.pb.h"

namespace drc::testing {

// Everything the fake server received, across restarts.
struct ArmLinkRecord {
  using StepKey = std::pair<std::string, uint32_t>;
  std::map<StepKey, drc::v1::StepRecord> steps;
  // Steps received again after they were stored (kept as first stored).
  int64_t duplicate_steps = 0;
  std::map<std::string, drc::v1::EpisodeStart> episode_starts;
  std::map<std::string, drc::v1::EpisodeEnd> episode_ends;
  int64_t duplicate_events = 0;
  std::vector<drc::v1::ArmHello> hellos;
  std::vector<drc::v1::Telemetry> telemetry;
  std::vector<drc::v1::PolicyAck> policy_acks;
  int64_t pongs = 0;
  int64_t batches = 0;
  size_t largest_batch_bytes = 0;
  // When each stream ended (steady clock), in order.
  std::vector<std::chrono::steady_clock::time_point> stream_ends;

  // Steps of one episode, in step order.
  std::vector<drc::v1::StepRecord> EpisodeSteps(const std::string& episode_id) const;
  // The episode whose start event arrived last, "" before any.
  std::string latest_episode_id;
};

struct FakeArmLinkOptions {
  double ping_period_s = 0.15;
  // Sent in every HelloAck.
  drc::v1::ArmParameters parameters;
};

class FakeArmLinkServer {
 public:
  explicit FakeArmLinkServer(FakeArmLinkOptions options = {});
  ~FakeArmLinkServer();
  FakeArmLinkServer(const FakeArmLinkServer&) = delete;
  FakeArmLinkServer& operator=(const FakeArmLinkServer&) = delete;

  // Listens on 127.0.0.1:`port` (0 = any free port, the first time). UNAVAILABLE when it cannot
  // bind; FAILED_PRECONDITION when already running.
  absl::Status Start(int port = 0);
  // Cancels the open stream (the arm sees the link drop at once) and stops listening. The store
  // is kept.
  void Stop();
  // The port of the last successful Start().
  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

  // Queues a message for the connected arm; false when no arm is connected.
  bool Send(drc::v1::ServerToArm message);
  // Queues an operator sample numbered as the server numbers them (strictly increasing per
  // stream, overwriting input.input_seq); false when no arm is connected.
  bool SendInput(drc::v1::OperatorInput input);
  // Acknowledge stored steps and events (default on). Off, what arrives is stored but never
  // acknowledged, so the arm keeps it spooled and sends it again on its next connection.
  void SetAcking(bool acking);
  // Silent, the server sends nothing at all (no pings, acks or queued messages; they wait) but
  // keeps the stream open and keeps reading: a server that hangs.
  void SetSilent(bool silent);
  bool connected() const;

  // Calls `read` with the record under the lock.
  template <typename F>
  auto Read(F read) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return read(record_);
  }
  // Waits until `predicate(record)` holds or `timeout_s` passes; returns the last result.
  bool WaitFor(const std::function<bool(const ArmLinkRecord&)>& predicate, double timeout_s) const;

 private:
  class Service;
  struct Session;

  // Called by the service.
  std::shared_ptr<Session> Attach(const drc::v1::ArmHello& hello);
  void Detach(const std::shared_ptr<Session>& session);
  void OnMessage(Session& session, const drc::v1::ArmToServer& message);

  const FakeArmLinkOptions options_;
  std::unique_ptr<Service> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  ArmLinkRecord record_;
  std::shared_ptr<Session> session_;
  bool acking_ = true;
  std::atomic<bool> silent_{false};
};

}  // namespace drc::testing

#endif  // DRC_TESTS_ARM_AGENT_FAKE_ARM_LINK_SERVER_H_
