#ifndef DRC_ARM_AGENT_SERVER_LINK_H_
#define DRC_ARM_AGENT_SERVER_LINK_H_

// The arm's side of the ArmLink stream: connects to drc-server, says hello, uploads everything in
// the spool that the server has not acknowledged, sends telemetry, and hands what the server sends
// (operator input, mode and episode commands, policy chunks) to callbacks. A link with no message
// from the server for `dead_after_s` is cut; the link then reconnects with capped exponential
// backoff, and on every new connection re-sends whatever is still spooled.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "arm_agent/spool.h"
#include "drc/v1/arm_link.grpc.pb.h"

namespace drc::arm {

struct LinkConfig {
  // host:port of drc-server.
  std::string server_address;
  // Bearer token with the `arm` role.
  std::string token;
  // TLS: the CA that signed the server's certificate; empty = plaintext. For mutual TLS, also the
  // arm's own certificate and key.
  std::string tls_ca_file;
  std::string tls_cert_file;
  std::string tls_key_file;
  double dead_after_s = 1.0;
  double initial_backoff_s = 0.05;
  double max_backoff_s = 1.0;
  // Spooled items sent per StepBatch at most.
  int max_batch = 256;
};

// Called on the link's reader thread; they must not block for long.
struct LinkCallbacks {
  std::function<void(const drc::v1::HelloAck&)> on_connected;
  std::function<void(const std::string& why)> on_disconnected;
  std::function<void(const drc::v1::OperatorInput&)> on_input;
  std::function<void(const drc::v1::ModeCommand&)> on_mode;
  std::function<void(const drc::v1::EpisodeCommand&)> on_episode;
  std::function<void(const drc::v1::PolicyChunk&)> on_policy_chunk;
};

// Thread-safety: all public methods may be called from any thread.
class ServerLink {
 public:
  // `spool` and `spool_mutex` are borrowed and must outlive the link; every spool access holds
  // the mutex.
  ServerLink(LinkConfig config, drc::v1::ArmHello hello, Spool* spool, absl::Mutex* spool_mutex,
             LinkCallbacks callbacks);
  ~ServerLink();

  void Start();
  // Closes the stream and joins the threads.
  void Stop();

  bool connected() const { return connected_.load(); }
  uint32_t reconnects() const { return reconnects_.load(); }
  double round_trip_s() const { return round_trip_s_.load(); }

  // The newest telemetry; older unsent telemetry is replaced (telemetry is a state, not a log).
  void SendTelemetry(drc::v1::Telemetry telemetry);
  // A policy acknowledgement, sent once; while offline it waits for the next connection (a newer
  // acknowledgement replaces it, and the next hello carries the running version anyway).
  void SendPolicyAck(drc::v1::PolicyAck ack);
  // The policy version later hellos announce.
  void SetPolicyVersion(const std::string& version);
  // Wakes the sender because the spool has new items.
  void NotifySpoolChanged();
  // Blocks until the spool is empty or the timeout passes; true when empty.
  bool WaitUntilDrained(double timeout_s);

 private:
  void Run();
  // One connection: returns when it ends, with the reason.
  std::string RunConnection();
  void Reader(grpc::ClientReaderWriter<drc::v1::ArmToServer, drc::v1::ServerToArm>* stream);
  // Applies the step acknowledgements the reader queued to the spool (on the sender's thread).
  void ApplyStepAcks();
  void Wake();

  const LinkConfig config_;
  drc::v1::ArmHello hello_ ABSL_GUARDED_BY(mutex_);
  Spool* spool_ ABSL_PT_GUARDED_BY(spool_mutex_);
  absl::Mutex* spool_mutex_;
  const LinkCallbacks callbacks_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<drc::v1::ArmLink::Stub> stub_;

  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> connected_{false};
  std::atomic<uint32_t> reconnects_{0};
  std::atomic<double> round_trip_s_{0.0};
  std::atomic<int64_t> last_receive_ns_{0};

  absl::Mutex mutex_;
  absl::CondVar wake_;
  bool woken_ ABSL_GUARDED_BY(mutex_) = false;
  std::optional<drc::v1::Telemetry> telemetry_ ABSL_GUARDED_BY(mutex_);
  std::optional<drc::v1::PolicyAck> policy_ack_ ABSL_GUARDED_BY(mutex_);
  std::optional<uint64_t> pong_nonce_ ABSL_GUARDED_BY(mutex_);
  // Received by the reader, applied by the sender: a spool transaction (a disk write) must never
  // delay the operator input the reader delivers next.
  std::vector<drc::v1::StepAck> step_acks_ ABSL_GUARDED_BY(mutex_);
  grpc::ClientContext* context_ ABSL_GUARDED_BY(mutex_) = nullptr;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_SERVER_LINK_H_
