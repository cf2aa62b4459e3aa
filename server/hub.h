#ifndef DRC_SERVER_HUB_H_
#define DRC_SERVER_HUB_H_

// The hub's live state: the arm registry, operator routing, the consoles' view, keepalives and
// policy rollout. The gRPC reactors (arm_link_service, operator_service) are thin adapters over
// it.
//
// Thread-safety: every public method is thread-safe and returns quickly (one short lock; it never
// waits on I/O). Messages to streams are queued on the ArmPeer/ConsolePeer, never written inline.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/stall_timer.h"
#include "drc/v1/arm_link.pb.h"
#include "drc/v1/operator.pb.h"
#include "drc/v1/policies.pb.h"
#include "grpcpp/grpcpp.h"
#include "server/attention.h"
#include "server/metrics.h"
#include "storage/store.h"
#include "storage/writer.h"

namespace drc::server {

// One arm's stream as the hub sees it (implemented by the ArmLink.Connect reactor).
class ArmPeer {
 public:
  virtual ~ArmPeer() = default;
  // Queues a message. Urgent ones (bulk = false) are written before bulk ones (policy chunks).
  // False when the stream is closing.
  virtual bool Send(v1::ServerToArm message, bool bulk) = 0;
  // Queues an operator input, numbered with this stream's next input_seq.
  virtual bool SendInput(const v1::OperatorInput& input, int64_t received_ns) = 0;
  // Ends the stream with `status` (idempotent).
  virtual void Close(const grpc::Status& status) = 0;
  // When the last message arrived from the arm (for dead-link detection).
  virtual int64_t last_receive_ns() const = 0;
  // Messages queued and not yet written to the arm (for the metrics).
  virtual size_t QueuedMessages() = 0;
};

// One console's stream (implemented by the Operator reactor).
class ConsolePeer {
 public:
  virtual ~ConsolePeer() = default;
  // Replaces the view waiting to be written: a slow console skips views instead of queueing them.
  virtual void SendView(v1::ArmsView view) = 0;
  virtual void Close(const grpc::Status& status) = 0;
};

struct HubOptions {
  int64_t ping_period_ns = 250'000'000;
  // A link with no message from the arm for this long is closed as dead.
  int64_t dead_after_ns = 1'000'000'000;
  int64_t view_period_ns = 50'000'000;
  // Largest PolicyChunk payload.
  size_t policy_chunk_bytes = 1u << 20;
};

class Hub {
 public:
  using Clock = std::function<int64_t()>;
  // `writer` (required) persists arms, rollout and audit rows; `metrics` may be null.
  Hub(HubOptions options, storage::Writer* writer, Metrics* metrics, Clock clock);
  ~Hub();

  // Loads known arms, rollout targets and the artifacts of desired versions.
  absl::Status Load(storage::Store& store);

  // Starts / stops the ticker thread that calls Tick() (pings, dead links, views).
  void Start();
  void Stop();
  // One round of periodic work at clock() time. Public for tests that drive time themselves.
  void Tick();

  // --- Arms -----------------------------------------------------------------------------
  // Registers a connected arm. ALREADY_EXISTS when the id is connected on another stream. On
  // success the arm is sent its HelloAck and, when it runs another version than desired, the
  // desired policy.
  absl::Status ConnectArm(const v1::ArmHello& hello, std::shared_ptr<ArmPeer> link);
  // Forgets the link if it is still the arm's current one.
  void DisconnectArm(const std::string& arm_id, const ArmPeer* link);
  // Stores the arm's state. A lockstep arm awaiting input gets its answer here: a view at once
  // to the lockstep console supervising it, or, when none does, a released-pedal input
  // answering the awaited step (so an unsupervised lockstep arm runs as fast as it can).
  void OnTelemetry(const std::string& arm_id, v1::Telemetry telemetry);
  void OnPong(const std::string& arm_id, uint64_t nonce);
  void OnPolicyAck(const std::string& arm_id, const v1::PolicyAck& ack);
  // The task of a known arm ("" when unknown).
  std::string ArmTask(const std::string& arm_id);

  // --- Consoles ------------------------------------------------------------------------
  // `lockstep_arms`: the lockstep arms this console answers for (OperatorHello.lockstep_arms);
  // it controls them all at once. FAILED_PRECONDITION when one is controlled by another console.
  absl::StatusOr<uint64_t> ConnectConsole(const std::string& console_name,
                                          const std::string& caller_name, bool watch_only,
                                          bool want_frames,
                                          const std::vector<std::string>& lockstep_arms,
                                          std::shared_ptr<ConsolePeer> link);
  // Releases the arm the console controlled (pedal up) and forgets the console.
  void DisconnectConsole(uint64_t console_id);
  // Routes an input to its target arm. Returns "" when routed, else why it was dropped (the
  // caller tells the console). Taking a new arm releases the console's previous one, except for
  // a lockstep console's own lockstep arms, which it drives together. A console's numbered
  // inputs must arrive in order: one whose input_seq is not above the console's last routed one
  // is stale and dropped (counted in drc_stale_inputs_total), never renumbered and forwarded.
  // input_seq 0 means unnumbered and is not checked.
  // Allocates nothing once the calling thread has routed a few inputs (the copies it makes
  // reuse their messages; notices are made only when an input is dropped).
  std::string RouteInput(uint64_t console_id, const v1::OperatorInput& input, int64_t received_ns);
  // The view for one console now (with `notice`).
  v1::ArmsView ViewFor(uint64_t console_id, const std::string& notice);

  // --- Operator unary calls ---------------------------------------------------------------
  std::vector<v1::ArmState> ListArms();
  // NOT_FOUND for an unknown arm. Sends the new values to a connected arm at once.
  absl::StatusOr<v1::ArmParameters> SetParameters(const v1::ArmParameters& parameters,
                                                  const std::string& actor);
  // UNAVAILABLE when the arm is not connected, NOT_FOUND when unknown.
  absl::Status Command(const v1::CommandArmRequest& request, const std::string& actor);

  // --- Policies -----------------------------------------------------------------------
  // Makes `policy` (with its artifact) the desired version of the named arms, or of every known
  // arm of the policy's task when arm_ids is empty, and starts pushing it to those connected.
  // Returns the arms the push started on. NOT_FOUND for an unknown arm, FAILED_PRECONDITION for
  // an arm of another task.
  absl::StatusOr<std::vector<std::string>> Deploy(std::shared_ptr<const storage::PolicyRow> policy,
                                                  const std::vector<std::string>& arm_ids,
                                                  const std::string& actor);
  std::vector<v1::ArmRollout> Rollout();
  // The version the named arms (or all arms of the task) run or are set to run now.
  std::string CurrentVersion(const std::vector<std::string>& arm_ids, const std::string& task);

  // Closes every stream (for shutdown).
  void CloseAll(const grpc::Status& status);
  int connected_arms();

 private:
  struct ArmEntry {
    std::string arm_id;
    v1::ArmHello hello;
    storage::ArmRow row;
    bool parameters_set = false;
    v1::ArmParameters parameters;
    std::shared_ptr<ArmPeer> link;
    // The latest telemetry without its camera frames, and the latest frames apart (a telemetry
    // without frames keeps them): every view carries every arm's state, and only consoles that
    // want frames get the frames of the arm they drive. Both are shared and never changed once
    // stored: a view takes the pointers under the lock and copies the messages outside it
    // (ArmSnapshot). frames_sequence counts the telemetries that carried frames, so each console
    // is sent each set once.
    std::shared_ptr<const v1::Telemetry> telemetry = EmptyTelemetry();
    std::shared_ptr<const google::protobuf::RepeatedPtrField<v1::CameraFrame>> frames;
    uint64_t frames_sequence = 0;
    int64_t first_seen_ns = 0;
    int64_t last_seen_ns = 0;
    double round_trip_s = 0;
    uint64_t ping_nonce = 0;
    int64_t ping_sent_ns = 0;
    int64_t last_ping_ns = 0;
    uint64_t controller = 0;  // console id, 0 = none
    bool pedal = false;
    v1::OperatorInput last_input;
    storage::RolloutRow rollout;
    // Versions pushed on the current link: an ack for any other is ignored.
    std::set<std::string> pushed_versions;
    // Fed with the arm's own clock when its telemetry carries one (Telemetry.arm_time_s), so
    // "stuck" means stuck in the time the arm runs on (lockstep, or a time-scaled sim).
    core::StallTimer tracker;
    bool has_arm_clock = false;
    int64_t arm_clock_ns = 0;
  };
  struct ConsoleEntry {
    std::string name;
    // "NAME (TOKEN'S NAME)": who the audit log and the arm's inputs name as the operator. Made
    // once at connection, not per routed input.
    std::string actor;
    bool watch_only = false;
    bool want_frames = false;
    // The arm and frames_sequence of the frames last put in this console's view: a view carries
    // frames only when they are new to it (the console keeps showing the last it got).
    std::string frames_arm;
    uint64_t frames_sent = 0;
    std::shared_ptr<ConsolePeer> link;
    std::string controlled_arm;
    std::vector<std::string> lockstep_arms;
    // The newest input_seq routed from this console (0 = none yet).
    uint64_t last_input_seq = 0;
  };

  // What an arm's v1::ArmState is made of, taken under the registry lock: small fields and the
  // telemetry's pointer. The state itself (the telemetry's copy, the attention score) is built
  // from it after the lock is released, so a routed input never waits for 64 arms' copies.
  struct ArmSnapshot {
    std::string arm_id;
    std::string backend;
    std::string task;
    std::string object;
    bool connected = false;
    v1::ArmParameters parameters;
    std::shared_ptr<const v1::Telemetry> telemetry;
    double round_trip_s = 0;
    std::string policy_version;
    std::string pending_policy_version;
    int64_t last_seen_ns = 0;
    std::string controlled_by;
    double stalled_s = 0;
  };
  // A view's arms, in the registry's order, and the fields it is stamped with.
  struct ViewSnapshot {
    int64_t stamp_ns = 0;
    uint64_t sequence = 0;
    std::string controlled_arm;
    std::vector<ArmSnapshot> arms;
  };
  static const std::shared_ptr<const v1::Telemetry>& EmptyTelemetry();
  ArmSnapshot SnapshotLocked(const ArmEntry& arm, int64_t now_ns) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  std::vector<ArmSnapshot> SnapshotArmsLocked(int64_t now_ns) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The view for one console, numbered with the next view sequence; built by MakeView.
  ViewSnapshot ViewSnapshotLocked(const ConsoleEntry& console, int64_t now_ns)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  static v1::ArmState MakeState(const ArmSnapshot& arm);
  static v1::ArmsView MakeView(const ViewSnapshot& view, const std::string& notice);
  // The lockstep console that answers for this arm (0 = none).
  uint64_t LockstepConsoleLocked(const std::string& arm_id) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // A released-pedal input answering lockstep step `clock_step` of the arm.
  v1::OperatorInput NothingFor(const std::string& arm_id, uint64_t clock_step) const;
  void AuditLocked(const std::string& actor, const std::string& arm_id, const std::string& action,
                   const std::string& detail) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void PersistArmLocked(const ArmEntry& arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void PersistRolloutLocked(const ArmEntry& arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  struct Push {
    std::shared_ptr<ArmPeer> link;
    std::shared_ptr<const storage::PolicyRow> policy;
  };
  // Marks the arm's desired version pending when the arm runs another one; the caller sends the
  // returned push after unlocking (copying megabytes must not hold the registry lock).
  std::vector<Push> PushDesiredLocked(ArmEntry& arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void SendPolicy(const Push& push);
  v1::OperatorInput ReleaseInput(const std::string& arm_id, const ConsoleEntry& console) const;
  void Loop();

  const HubOptions options_;
  storage::Writer* const writer_;
  Metrics* const metrics_;
  const Clock clock_;

  // The registry: every arm and console, and what routing and views need. Held only for map
  // work and small copies (never across a write to a stream or the store).
  absl::Mutex mu_;
  std::map<std::string, ArmEntry> arms_ ABSL_GUARDED_BY(mu_);
  std::map<uint64_t, ConsoleEntry> consoles_ ABSL_GUARDED_BY(mu_);
  uint64_t next_console_id_ ABSL_GUARDED_BY(mu_) = 1;
  uint64_t next_nonce_ ABSL_GUARDED_BY(mu_) = 1;
  uint64_t next_view_sequence_ ABSL_GUARDED_BY(mu_) = 1;
  int64_t last_view_ns_ ABSL_GUARDED_BY(mu_) = 0;
  // Artifacts of versions some arm should run, by version.
  std::map<std::string, std::shared_ptr<const storage::PolicyRow>> artifacts_ ABSL_GUARDED_BY(mu_);

  absl::Mutex loop_mu_;
  bool stopping_ ABSL_GUARDED_BY(loop_mu_) = false;
  std::thread thread_;
  // Only the loop thread (Tick) touches this.
  int64_t last_rate_ns_ = 0;
};

}  // namespace drc::server

#endif  // DRC_SERVER_HUB_H_
