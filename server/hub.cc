#include "server/hub.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "common/scheduling.h"
#include "core/status_macros.h"
#include "server/convert.h"
#include "server/outgoing_queue.h"

namespace drc::server {
namespace {

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("server"); }

}  // namespace

Hub::Hub(HubOptions options, storage::Writer* writer, Metrics* metrics, Clock clock)
    : options_(options), writer_(writer), metrics_(metrics), clock_(std::move(clock)) {}

Hub::~Hub() { Stop(); }

absl::Status Hub::Load(storage::Store& store) {
  DRC_ASSIGN_OR_RETURN(std::vector<storage::ArmRow> arms, store.ListArms());
  DRC_ASSIGN_OR_RETURN(std::vector<storage::RolloutRow> rollout, store.ListRollout());
  absl::MutexLock lock(&mu_);
  for (storage::ArmRow& row : arms) {
    ArmEntry& e = arms_[row.arm_id];
    e.arm_id = row.arm_id;
    e.first_seen_ns = row.first_seen_ns;
    e.last_seen_ns = row.last_seen_ns;
    e.hello.set_arm_id(row.arm_id);
    e.hello.set_backend(row.backend);
    e.hello.set_task(row.task);
    e.hello.set_object(row.object);
    e.parameters.set_arm_id(row.arm_id);
    if (row.method != 0) {
      e.parameters_set = true;
      e.parameters.set_method(static_cast<v1::CorrectionMethod>(row.method));
      e.parameters.set_decay_rate(row.decay_rate);
      e.parameters.set_motion_scale(row.motion_scale);
    }
    e.row = std::move(row);
  }
  for (storage::RolloutRow& r : rollout) {
    auto it = arms_.find(r.arm_id);
    if (it == arms_.end()) continue;
    it->second.rollout = r;
    it->second.rollout.pending_version.clear();
    const std::string& version = r.desired_version;
    if (!version.empty() && artifacts_.count(version) == 0) {
      absl::StatusOr<storage::PolicyRow> policy = store.GetPolicy(version, true);
      if (policy.ok()) {
        artifacts_[version] = std::make_shared<const storage::PolicyRow>(std::move(*policy));
      } else {
        Log()->warn("arm {} should run {} but it cannot be loaded: {}", r.arm_id, version,
                    policy.status().ToString());
      }
    }
  }
  return absl::OkStatus();
}

void Hub::Start() {
  absl::MutexLock lock(&loop_mu_);
  if (thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this] { Loop(); });
}

void Hub::Stop() {
  {
    absl::MutexLock lock(&loop_mu_);
    stopping_ = true;
  }
  if (thread_.joinable()) thread_.join();
}

void Hub::Loop() {
  // Under --realtime-priority this thread runs real-time one step below the input path
  // (common::UseRealtimePriorityBelowInput): it holds the registry lock that every routed input
  // takes, and at normal priority a Tick preempted by other work would hold the inputs behind
  // it (priority inversion; fleet_bench on a loaded host, load average 20-35, measured p99
  // 1.1-2.2 ms with this thread, the store writer and the training and housekeeping threads at
  // normal priority, 0.5-1.0 ms with them real-time), while at the input path's own priority
  // its fan-out of every arm's telemetry, with housekeeping's work, kept gRPC threads woken by
  // inputs waiting (64 arms on the idle host: p99 564-774 us there, 322-382 us below it with the
  // store writer, 385-476 us without; bench/server/runs/rt_below_ab.txt, rt_writer_ab.txt).
  common::UseRealtimePriorityBelowInput();
  // Views every view period and pings every ping period; wake at the finer of the two.
  auto period =
      std::chrono::nanoseconds(std::min(options_.view_period_ns, options_.ping_period_ns));
  const absl::Duration wait = absl::FromChrono(period);
  for (;;) {
    {
      absl::MutexLock lock(&loop_mu_);
      if (stopping_) return;
    }
    Tick();
    absl::MutexLock lock(&loop_mu_);
    loop_mu_.AwaitWithTimeout(absl::Condition(&stopping_), wait);
  }
}

void Hub::Tick() {
  int64_t now = clock_();
  std::vector<std::pair<std::shared_ptr<ArmPeer>, v1::ServerToArm>> pings;
  std::vector<std::shared_ptr<ArmPeer>> dead;
  std::vector<std::pair<std::shared_ptr<ConsolePeer>, v1::ArmsView>> views;
  // What each console's view needs beyond the shared part, gathered under the lock.
  struct PendingView {
    std::shared_ptr<ConsolePeer> link;
    uint64_t sequence = 0;
    std::string controlled_arm;
    std::shared_ptr<const google::protobuf::RepeatedPtrField<v1::CameraFrame>> frames;
  };
  std::vector<PendingView> pending_views;
  // Every console's view shares its arms and stamp; each gets its own sequence and arm.
  ViewSnapshot shared_view;
  std::vector<std::shared_ptr<ArmPeer>> live;
  int connected = 0;
  {
    absl::MutexLock lock(&mu_);
    for (auto& [id, arm] : arms_) {
      if (!arm.link) continue;
      int64_t idle = now - arm.link->last_receive_ns();
      if (idle > options_.dead_after_ns) {
        Log()->warn("arm {}: no traffic for {:.2f} s, closing its stream", id, idle * 1e-9);
        dead.push_back(arm.link);
        arm.link.reset();
        arm.last_seen_ns = now - idle;
        arm.rollout.pending_version.clear();
        continue;
      }
      ++connected;
      if (metrics_ != nullptr) live.push_back(arm.link);
      if (now - arm.last_ping_ns >= options_.ping_period_ns) {
        v1::ServerToArm ping;
        arm.ping_nonce = next_nonce_++;
        arm.ping_sent_ns = now;
        arm.last_ping_ns = now;
        ping.mutable_ping()->set_nonce(arm.ping_nonce);
        ping.mutable_ping()->set_last_round_trip_s(arm.round_trip_s);
        pings.emplace_back(arm.link, std::move(ping));
      }
    }
    if (now - last_view_ns_ >= options_.view_period_ns) {
      last_view_ns_ = now;
      shared_view.stamp_ns = now;
      shared_view.arms = SnapshotArmsLocked(now);
      for (auto& [console_id, console] : consoles_) {
        PendingView& pending = pending_views.emplace_back();
        pending.link = console.link;
        pending.sequence = next_view_sequence_++;
        pending.controlled_arm = console.controlled_arm;
        auto controlled = arms_.find(console.controlled_arm);
        if (console.want_frames && controlled != arms_.end() && controlled->second.frames &&
            (console.frames_arm != console.controlled_arm ||
             console.frames_sent != controlled->second.frames_sequence)) {
          pending.frames = controlled->second.frames;  // the pointer: copied outside the lock
          console.frames_arm = console.controlled_arm;
          console.frames_sent = controlled->second.frames_sequence;
        }
      }
    }
  }
  // The states and each console's copy of the view are made outside the lock, so inputs never
  // wait for them.
  const v1::ArmsView base = pending_views.empty() ? v1::ArmsView() : MakeView(shared_view, "");
  for (PendingView& pending : pending_views) {
    v1::ArmsView view = base;
    view.set_sequence(pending.sequence);
    view.set_controlled_arm_id(pending.controlled_arm);
    if (pending.frames) {
      for (v1::ArmState& state : *view.mutable_arms()) {
        if (state.arm_id() == pending.controlled_arm) {
          *state.mutable_telemetry()->mutable_frames() = *pending.frames;
        }
      }
    }
    views.emplace_back(std::move(pending.link), std::move(view));
  }
  for (auto& link : dead) {
    link->Close(grpc::Status(
        grpc::StatusCode::UNAVAILABLE,
        absl::StrFormat("no traffic from the arm for %.1f s", options_.dead_after_ns * 1e-9)));
  }
  for (auto& [link, ping] : pings) link->Send(std::move(ping), false);
  for (auto& [link, view] : views) link->SendView(std::move(view));
  if (metrics_ != nullptr) {
    metrics_->SetArmsConnected(connected);
    // Asked outside the registry lock: a stream takes its own lock to answer.
    size_t queue_max = 0;
    for (const std::shared_ptr<ArmPeer>& link : live) {
      queue_max = std::max(queue_max, link->QueuedMessages());
    }
    metrics_->SetArmLinkQueueMax(queue_max);
    if (now - last_rate_ns_ >= 1'000'000'000) {
      if (last_rate_ns_ != 0) metrics_->UpdateRates((now - last_rate_ns_) * 1e-9);
      last_rate_ns_ = now;
    }
  }
}

const std::shared_ptr<const v1::Telemetry>& Hub::EmptyTelemetry() {
  static const auto* empty =
      new std::shared_ptr<const v1::Telemetry>(std::make_shared<const v1::Telemetry>());
  return *empty;
}

Hub::ArmSnapshot Hub::SnapshotLocked(const ArmEntry& arm, int64_t now_ns) const {
  ArmSnapshot s;
  s.arm_id = arm.arm_id;
  s.backend = arm.hello.backend();
  s.task = arm.hello.task();
  s.object = arm.hello.object();
  s.connected = arm.link != nullptr;
  s.parameters = arm.parameters;
  s.telemetry = arm.telemetry;
  s.round_trip_s = arm.round_trip_s;
  s.policy_version = arm.rollout.acked_version;
  s.pending_policy_version = arm.rollout.pending_version;
  s.last_seen_ns = arm.link ? now_ns : arm.last_seen_ns;
  if (arm.controller != 0) {
    auto console = consoles_.find(arm.controller);
    if (console != consoles_.end()) s.controlled_by = console->second.name;
  }
  s.stalled_s = arm.tracker.StalledSeconds(arm.has_arm_clock ? arm.arm_clock_ns : now_ns);
  return s;
}

std::vector<Hub::ArmSnapshot> Hub::SnapshotArmsLocked(int64_t now_ns) const {
  std::vector<ArmSnapshot> arms;
  arms.reserve(arms_.size());
  for (const auto& [id, arm] : arms_) arms.push_back(SnapshotLocked(arm, now_ns));
  return arms;
}

v1::ArmState Hub::MakeState(const ArmSnapshot& arm) {
  v1::ArmState s;
  s.set_arm_id(arm.arm_id);
  s.set_backend(arm.backend);
  s.set_task(arm.task);
  s.set_object(arm.object);
  s.set_connected(arm.connected);
  *s.mutable_parameters() = arm.parameters;
  *s.mutable_telemetry() = *arm.telemetry;
  s.set_round_trip_s(arm.round_trip_s);
  s.set_policy_version(arm.policy_version);
  s.set_pending_policy_version(arm.pending_policy_version);
  s.set_last_seen_ns(arm.last_seen_ns);
  if (!arm.controlled_by.empty()) s.set_controlled_by(arm.controlled_by);
  AttentionInputs in;
  const v1::Telemetry& t = *arm.telemetry;
  in.connected = arm.connected;
  in.estop = t.mode() == v1::ARM_MODE_ESTOP;
  in.hold = t.mode() == v1::ARM_MODE_HOLD;
  in.correcting = t.pedal_held() || t.mode() == v1::ARM_MODE_CORRECTING;
  in.episode_running = !t.episode_id().empty();
  in.has_ground_truth = t.has_ground_truth();
  in.failing = t.ground_truth().failing();
  in.task_error_m = t.ground_truth().task_error_m();
  in.phase = t.ground_truth().phase();
  in.stalled_s = arm.stalled_s;
  Attention a = ScoreAttention(in);
  s.set_needs_attention(a.score);
  for (std::string& r : a.reasons) s.add_attention_reasons(std::move(r));
  return s;
}

void Hub::AuditLocked(const std::string& actor, const std::string& arm_id,
                      const std::string& action, const std::string& detail) {
  storage::AuditRow row{0, clock_(), actor, arm_id, action, detail};
  absl::Status s = writer_->Submit(
      [row](storage::Store& store) {
        absl::Status r = store.AppendAudit(row);
        if (!r.ok()) Log()->warn("audit log: {}", r.ToString());
      },
      nullptr);
  if (!s.ok()) Log()->debug("audit not recorded: {}", s.ToString());
}

void Hub::PersistArmLocked(const ArmEntry& arm) {
  storage::ArmRow row = arm.row;
  row.arm_id = arm.arm_id;
  row.backend = arm.hello.backend();
  row.task = arm.hello.task();
  row.object = arm.hello.object();
  row.capabilities.assign(arm.hello.capabilities().begin(), arm.hello.capabilities().end());
  row.boot_id = arm.hello.boot_id();
  row.first_seen_ns = arm.first_seen_ns;
  row.last_seen_ns = arm.last_seen_ns;
  row.method = arm.parameters_set ? arm.parameters.method() : 0;
  row.decay_rate = arm.parameters.decay_rate();
  row.motion_scale = arm.parameters.motion_scale();
  absl::Status s = writer_->Submit(
      [row](storage::Store& store) {
        absl::Status r = store.PutArm(row);
        if (!r.ok()) Log()->warn("arm {}: {}", row.arm_id, r.ToString());
      },
      nullptr);
  if (!s.ok()) Log()->debug("arm row not stored: {}", s.ToString());
}

void Hub::PersistRolloutLocked(const ArmEntry& arm) {
  storage::RolloutRow row = arm.rollout;
  row.arm_id = arm.arm_id;
  row.updated_ns = clock_();
  absl::Status s = writer_->Submit(
      [row](storage::Store& store) {
        absl::Status r = store.PutRollout(row);
        if (!r.ok()) Log()->warn("rollout {}: {}", row.arm_id, r.ToString());
      },
      nullptr);
  if (!s.ok()) Log()->debug("rollout row not stored: {}", s.ToString());
}

std::vector<Hub::Push> Hub::PushDesiredLocked(ArmEntry& arm) {
  const std::string& desired = arm.rollout.desired_version;
  if (!arm.link || desired.empty() || desired == arm.rollout.acked_version ||
      desired == arm.rollout.pending_version) {
    return {};
  }
  auto it = artifacts_.find(desired);
  if (it == artifacts_.end()) return {};
  arm.rollout.pending_version = desired;
  arm.rollout.error.clear();
  arm.pushed_versions.insert(desired);
  return {Push{arm.link, it->second}};
}

void Hub::SendPolicy(const Push& push) {
  const std::string& bytes = push.policy->artifact;
  size_t chunk = options_.policy_chunk_bytes;
  size_t offset = 0;
  do {
    v1::ServerToArm message;
    v1::PolicyChunk* c = message.mutable_policy_chunk();
    c->set_version(push.policy->version);
    c->set_offset(offset);
    size_t n = std::min(chunk, bytes.size() - offset);
    c->set_data(bytes.substr(offset, n));
    c->set_total_bytes(bytes.size());
    c->set_sha256_hex(push.policy->sha256_hex);
    if (!push.link->Send(std::move(message), true)) return;
    offset += n;
  } while (offset < bytes.size());
}

absl::Status Hub::ConnectArm(const v1::ArmHello& hello, std::shared_ptr<ArmPeer> link) {
  int64_t now = clock_();
  v1::ServerToArm ack;
  std::vector<Push> pushes;
  {
    absl::MutexLock lock(&mu_);
    ArmEntry& arm = arms_[hello.arm_id()];
    if (arm.link) {
      return absl::AlreadyExistsError(absl::StrCat(
          "arm ", hello.arm_id(), " is already connected; a second connection is refused (if ",
          "the first one is dead the server drops it within 1 s)"));
    }
    bool first = arm.arm_id.empty();
    arm.arm_id = hello.arm_id();
    arm.hello = hello;
    arm.link = link;
    arm.telemetry = EmptyTelemetry();
    arm.round_trip_s = 0;
    arm.last_ping_ns = 0;
    arm.controller = LockstepConsoleLocked(arm.arm_id);
    arm.pedal = false;
    // A restarted arm's clock starts again from zero.
    arm.tracker = core::StallTimer();
    arm.has_arm_clock = false;
    if (first || arm.first_seen_ns == 0) arm.first_seen_ns = now;
    arm.last_seen_ns = now;
    arm.parameters.set_arm_id(arm.arm_id);
    arm.rollout.arm_id = arm.arm_id;
    arm.rollout.acked_version = hello.policy_version();
    arm.rollout.pending_version.clear();
    arm.pushed_versions.clear();
    v1::HelloAck* hello_ack = ack.mutable_hello_ack();
    hello_ack->set_server_time_ns(now);
    if (arm.parameters_set) {
      *hello_ack->mutable_parameters() = arm.parameters;
    } else {
      hello_ack->mutable_parameters()->set_arm_id(arm.arm_id);
    }
    hello_ack->set_desired_policy_version(arm.rollout.desired_version);
    PersistArmLocked(arm);
    PersistRolloutLocked(arm);
    link->Send(std::move(ack), false);
    pushes = PushDesiredLocked(arm);
  }
  Log()->info("arm {} connected (backend {}, task {}, policy '{}')", hello.arm_id(),
              hello.backend(), hello.task(), hello.policy_version());
  for (const Push& p : pushes) SendPolicy(p);
  return absl::OkStatus();
}

void Hub::DisconnectArm(const std::string& arm_id, const ArmPeer* link) {
  absl::MutexLock lock(&mu_);
  auto it = arms_.find(arm_id);
  if (it == arms_.end()) return;
  ArmEntry& arm = it->second;
  if (arm.link.get() == link) {
    arm.link.reset();
    arm.last_seen_ns = clock_();
    arm.rollout.pending_version.clear();
    PersistArmLocked(arm);
    Log()->info("arm {} disconnected", arm_id);
  }
}

void Hub::OnTelemetry(const std::string& arm_id, v1::Telemetry telemetry) {
  int64_t now = clock_();
  std::shared_ptr<ConsolePeer> console_link;
  ViewSnapshot view;
  std::shared_ptr<ArmPeer> answer_link;
  v1::OperatorInput answer;
  {
    absl::MutexLock lock(&mu_);
    auto it = arms_.find(arm_id);
    if (it == arms_.end()) return;
    ArmEntry& arm = it->second;
    // A lockstep arm's clock moved or it left an episode: its console hears of it at once.
    const v1::Telemetry& previous = *arm.telemetry;
    const bool lockstep_news = telemetry.clock_step() != previous.clock_step() ||
                               telemetry.awaiting_input() != previous.awaiting_input() ||
                               telemetry.episode_id() != previous.episode_id();
    if (telemetry.frames_size() > 0) {
      auto frames = std::make_shared<google::protobuf::RepeatedPtrField<v1::CameraFrame>>();
      frames->Swap(telemetry.mutable_frames());
      arm.frames = std::move(frames);
      ++arm.frames_sequence;
    }
    arm.telemetry = std::make_shared<const v1::Telemetry>(std::move(telemetry));
    const v1::Telemetry& stored = *arm.telemetry;
    if (stored.arm_time_s() > 0.0 || stored.clock_step() > 0) {
      arm.has_arm_clock = true;
      arm.arm_clock_ns = static_cast<int64_t>(stored.arm_time_s() * 1e9);
    }
    const v1::Pose& p = stored.pose();
    arm.tracker.Observe(arm.has_arm_clock ? arm.arm_clock_ns : now, p.x_m(), p.y_m(), p.z_m(),
                        stored.has_ground_truth() ? stored.ground_truth().progress() : -1,
                        stored.episode_id());
    const uint64_t console_id = stored.clock_step() > 0 ? LockstepConsoleLocked(arm_id) : 0;
    if (console_id != 0 && (stored.awaiting_input() || lockstep_news)) {
      ConsoleEntry& console = consoles_.at(console_id);
      console_link = console.link;
      view = ViewSnapshotLocked(console, now);
    } else if (console_id == 0 && stored.awaiting_input() && arm.link) {
      answer_link = arm.link;
      answer = NothingFor(arm_id, stored.clock_step());
    }
  }
  if (console_link) console_link->SendView(MakeView(view, ""));
  if (answer_link) answer_link->SendInput(answer, now);
}

uint64_t Hub::LockstepConsoleLocked(const std::string& arm_id) const {
  for (const auto& [id, console] : consoles_) {
    for (const std::string& arm : console.lockstep_arms) {
      if (arm == arm_id) return id;
    }
  }
  return 0;
}

v1::OperatorInput Hub::NothingFor(const std::string& arm_id, uint64_t clock_step) const {
  v1::OperatorInput nothing;
  nothing.set_arm_id(arm_id);
  nothing.set_stamp_ns(clock_());
  nothing.set_pedal(false);
  nothing.set_answers_step(clock_step);
  nothing.set_operator_id("drc-server (no lockstep console supervises this arm)");
  return nothing;
}

void Hub::OnPong(const std::string& arm_id, uint64_t nonce) {
  int64_t now = clock_();
  absl::MutexLock lock(&mu_);
  auto it = arms_.find(arm_id);
  if (it == arms_.end() || it->second.ping_nonce != nonce) return;
  it->second.round_trip_s = (now - it->second.ping_sent_ns) * 1e-9;
}

void Hub::OnPolicyAck(const std::string& arm_id, const v1::PolicyAck& ack) {
  std::vector<Push> pushes;
  {
    absl::MutexLock lock(&mu_);
    auto it = arms_.find(arm_id);
    if (it == arms_.end()) return;
    ArmEntry& arm = it->second;
    if (arm.pushed_versions.count(ack.version()) == 0) {
      // Only a push on this link can be acknowledged: an ack for another version would report
      // a policy the arm was never sent. (An ack that crossed a reconnect is superseded by the
      // hello's policy_version, and the desired version is pushed again if it differs.)
      Log()->warn("arm {} acknowledged policy {}, which was never pushed to it: ignored", arm_id,
                  ack.version());
      return;
    }
    if (ack.accepted()) {
      arm.rollout.acked_version = ack.version();
      arm.rollout.error.clear();
      Log()->info("arm {} runs policy {}", arm_id, ack.version());
    } else {
      arm.rollout.error = ack.error().substr(0, 512);
      Log()->warn("arm {} refused policy {}: {}", arm_id, ack.version(), arm.rollout.error);
    }
    if (arm.rollout.pending_version == ack.version()) arm.rollout.pending_version.clear();
    PersistRolloutLocked(arm);
    AuditLocked(
        arm_id, arm_id, ack.accepted() ? "policy_accepted" : "policy_refused",
        ack.accepted() ? ack.version() : absl::StrCat(ack.version(), ": ", arm.rollout.error));
    // A deploy or rollback made while this push was in flight wants another version.
    if (ack.accepted()) pushes = PushDesiredLocked(arm);
  }
  for (const Push& p : pushes) SendPolicy(p);
}

std::string Hub::ArmTask(const std::string& arm_id) {
  absl::MutexLock lock(&mu_);
  auto it = arms_.find(arm_id);
  return it == arms_.end() ? "" : it->second.hello.task();
}

absl::StatusOr<uint64_t> Hub::ConnectConsole(const std::string& console_name,
                                             const std::string& caller_name, bool watch_only,
                                             bool want_frames,
                                             const std::vector<std::string>& lockstep_arms,
                                             std::shared_ptr<ConsolePeer> link) {
  absl::MutexLock lock(&mu_);
  for (const std::string& arm_id : lockstep_arms) {
    const uint64_t other = LockstepConsoleLocked(arm_id);
    auto arm = arms_.find(arm_id);
    const uint64_t controller = arm == arms_.end() ? 0 : arm->second.controller;
    if (other != 0 || controller != 0) {
      const uint64_t holder = other != 0 ? other : controller;
      auto it = consoles_.find(holder);
      return absl::FailedPreconditionError(
          absl::StrCat("arm ", arm_id, " is already supervised by ",
                       it == consoles_.end() ? "another console" : it->second.name,
                       "; a lockstep console needs its arms to itself"));
    }
  }
  uint64_t id = next_console_id_++;
  ConsoleEntry& c = consoles_[id];
  c.name = console_name.empty() ? absl::StrCat("console-", id) : console_name;
  c.actor = absl::StrCat(c.name, " (", caller_name, ")");
  c.watch_only = watch_only;
  c.want_frames = want_frames;
  c.link = std::move(link);
  c.lockstep_arms = lockstep_arms;
  for (const std::string& arm_id : lockstep_arms) {
    auto arm = arms_.find(arm_id);
    if (arm != arms_.end()) arm->second.controller = id;
  }
  if (metrics_ != nullptr) metrics_->SetConsolesConnected(static_cast<int>(consoles_.size()));
  AuditLocked(c.actor, "", "console_connected", watch_only ? "watch only" : "");
  return id;
}

v1::OperatorInput Hub::ReleaseInput(const std::string& arm_id, const ConsoleEntry& console) const {
  v1::OperatorInput release;
  release.set_arm_id(arm_id);
  release.set_stamp_ns(clock_());
  release.set_pedal(false);
  release.set_operator_id(console.actor);
  return release;
}

void Hub::DisconnectConsole(uint64_t console_id) {
  std::shared_ptr<ArmPeer> release_link;
  v1::OperatorInput release;
  // Lockstep arms it supervised: released, and an awaited step answered at once.
  std::vector<std::pair<std::shared_ptr<ArmPeer>, v1::OperatorInput>> answers;
  {
    absl::MutexLock lock(&mu_);
    auto it = consoles_.find(console_id);
    if (it == consoles_.end()) return;
    ConsoleEntry& c = it->second;
    for (const std::string& arm_id : c.lockstep_arms) {
      auto arm = arms_.find(arm_id);
      if (arm == arms_.end() || arm->second.controller != console_id) continue;
      arm->second.controller = 0;
      arm->second.pedal = false;
      if (!arm->second.link) continue;
      const v1::Telemetry& t = *arm->second.telemetry;
      answers.emplace_back(arm->second.link, t.awaiting_input() ? NothingFor(arm_id, t.clock_step())
                                                                : ReleaseInput(arm_id, c));
    }
    auto arm = arms_.find(c.controlled_arm);
    if (arm != arms_.end() && arm->second.controller == console_id) {
      arm->second.controller = 0;
      arm->second.pedal = false;
      release_link = arm->second.link;
      release = ReleaseInput(c.controlled_arm, c);
      AuditLocked(release.operator_id(), c.controlled_arm, "release", "console left");
    }
    consoles_.erase(it);
    if (metrics_ != nullptr) metrics_->SetConsolesConnected(static_cast<int>(consoles_.size()));
  }
  if (release_link) release_link->SendInput(release, clock_());
  for (auto& [link, input] : answers) link->SendInput(input, clock_());
}

std::string Hub::RouteInput(uint64_t console_id, const v1::OperatorInput& received,
                            int64_t received_ns) {
  // The input as forwarded (named for its operator): a copy per routing thread, reused, so a
  // routed input allocates nothing; the arm link copies it again before this returns.
  thread_local v1::OperatorInput input;
  CopyInputReusing(received, &input);
  std::shared_ptr<ArmPeer> target;
  std::shared_ptr<ArmPeer> release_link;
  v1::OperatorInput release;
  {
    absl::MutexLock lock(&mu_);
    auto c = consoles_.find(console_id);
    if (c == consoles_.end()) return "console is not registered";
    ConsoleEntry& console = c->second;
    if (input.input_seq() != 0) {
      if (input.input_seq() <= console.last_input_seq) {
        if (metrics_ != nullptr) metrics_->CountStaleInput();
        return absl::StrCat("input ", input.input_seq(), " is not newer than input ",
                            console.last_input_seq, "; stale input dropped");
      }
      console.last_input_seq = input.input_seq();
    }
    auto it = arms_.find(input.arm_id());
    if (it == arms_.end() || !it->second.link) {
      return absl::StrCat("arm ", input.arm_id(), " is not connected; input dropped");
    }
    ArmEntry& arm = it->second;
    if (arm.controller != 0 && arm.controller != console_id) {
      auto other = consoles_.find(arm.controller);
      return absl::StrCat("arm ", input.arm_id(), " is controlled by ",
                          other == consoles_.end() ? "another console" : other->second.name,
                          "; input dropped");
    }
    const std::string& actor = console.actor;
    const bool lockstep_arm = arm.controller == console_id &&
                              std::find(console.lockstep_arms.begin(), console.lockstep_arms.end(),
                                        input.arm_id()) != console.lockstep_arms.end();
    if (lockstep_arm) {
      // Driven together with the console's other lockstep arms: no release, no switch.
      console.controlled_arm = input.arm_id();
    } else if (console.controlled_arm != input.arm_id()) {
      auto previous = arms_.find(console.controlled_arm);
      if (previous != arms_.end() && previous->second.controller == console_id) {
        previous->second.controller = 0;
        previous->second.pedal = false;
        release_link = previous->second.link;
        release = ReleaseInput(console.controlled_arm, console);
        AuditLocked(actor, console.controlled_arm, "release", "switched to " + input.arm_id());
      }
      console.controlled_arm = input.arm_id();
      arm.controller = console_id;
      AuditLocked(actor, input.arm_id(), "take_control", "");
    }
    if (input.pedal() != arm.pedal) {
      arm.pedal = input.pedal();
      AuditLocked(actor, input.arm_id(), input.pedal() ? "pedal_down" : "pedal_up",
                  input.method() != 0 ? v1::CorrectionMethod_Name(input.method()) : "");
    }
    if (input.method() != v1::CORRECTION_METHOD_UNSPECIFIED) {
      arm.parameters.set_method(input.method());
    }
    if (input.decay_rate() > 0) arm.parameters.set_decay_rate(input.decay_rate());
    if (input.motion_scale() > 0) arm.parameters.set_motion_scale(input.motion_scale());
    input.set_operator_id(actor);
    CopyInputReusing(input, &arm.last_input);
    target = arm.link;
  }
  // The previous arm's release goes first so that it never sees two consoles' input interleave.
  if (release_link) release_link->SendInput(release, received_ns);
  target->SendInput(input, received_ns);
  return "";
}

v1::ArmsView Hub::ViewFor(uint64_t console_id, const std::string& notice) {
  int64_t now = clock_();
  ViewSnapshot view;
  {
    absl::MutexLock lock(&mu_);
    auto c = consoles_.find(console_id);
    static const ConsoleEntry kNoConsole;
    view = ViewSnapshotLocked(c == consoles_.end() ? kNoConsole : c->second, now);
  }
  return MakeView(view, notice);
}

Hub::ViewSnapshot Hub::ViewSnapshotLocked(const ConsoleEntry& console, int64_t now_ns) {
  ViewSnapshot view;
  view.stamp_ns = now_ns;
  view.sequence = next_view_sequence_++;
  view.controlled_arm = console.controlled_arm;
  view.arms = SnapshotArmsLocked(now_ns);
  return view;
}

v1::ArmsView Hub::MakeView(const ViewSnapshot& snapshot, const std::string& notice) {
  v1::ArmsView view;
  view.set_stamp_ns(snapshot.stamp_ns);
  view.set_sequence(snapshot.sequence);
  view.set_notice(notice);
  for (const ArmSnapshot& arm : snapshot.arms) *view.add_arms() = MakeState(arm);
  view.set_controlled_arm_id(snapshot.controlled_arm);
  return view;
}

std::vector<v1::ArmState> Hub::ListArms() {
  int64_t now = clock_();
  std::vector<ArmSnapshot> arms;
  {
    absl::MutexLock lock(&mu_);
    arms = SnapshotArmsLocked(now);
  }
  std::vector<v1::ArmState> out;
  out.reserve(arms.size());
  for (const ArmSnapshot& arm : arms) out.push_back(MakeState(arm));
  return out;
}

absl::StatusOr<v1::ArmParameters> Hub::SetParameters(const v1::ArmParameters& parameters,
                                                     const std::string& actor) {
  std::shared_ptr<ArmPeer> link;
  v1::OperatorInput input;
  {
    absl::MutexLock lock(&mu_);
    auto it = arms_.find(parameters.arm_id());
    if (it == arms_.end()) return absl::NotFoundError(absl::StrCat("no arm ", parameters.arm_id()));
    ArmEntry& arm = it->second;
    arm.parameters = parameters;
    arm.parameters_set = true;
    PersistArmLocked(arm);
    AuditLocked(actor, arm.arm_id, "set_parameters",
                absl::StrCat(v1::CorrectionMethod_Name(parameters.method()), " decay ",
                             parameters.decay_rate(), " scale ", parameters.motion_scale()));
    if (arm.link) {
      // The wire carries parameters on OperatorInput: repeat the arm's last input sample (or a
      // released pedal if nobody drives it) with the new values, so nothing else changes.
      input = arm.controller != 0 ? arm.last_input : v1::OperatorInput();
      if (arm.controller == 0) input.set_pedal(false);
      input.set_arm_id(arm.arm_id);
      input.set_stamp_ns(clock_());
      input.set_method(parameters.method());
      input.set_decay_rate(parameters.decay_rate());
      input.set_motion_scale(parameters.motion_scale());
      if (input.operator_id().empty()) input.set_operator_id(actor);
      link = arm.link;
    }
  }
  if (link) link->SendInput(input, clock_());
  return parameters;
}

absl::Status Hub::Command(const v1::CommandArmRequest& request, const std::string& actor) {
  std::shared_ptr<ArmPeer> link;
  v1::ServerToArm message;
  {
    absl::MutexLock lock(&mu_);
    auto it = arms_.find(request.arm_id());
    if (it == arms_.end()) return absl::NotFoundError(absl::StrCat("no arm ", request.arm_id()));
    if (!it->second.link) {
      return absl::UnavailableError(absl::StrCat("arm ", request.arm_id(), " is not connected"));
    }
    std::string detail;
    if (request.has_mode()) {
      *message.mutable_mode() = request.mode();
      detail = v1::ModeCommand::Command_Name(request.mode().command());
    } else {
      *message.mutable_episode() = request.episode();
      detail = v1::EpisodeCommand::Command_Name(request.episode().command());
    }
    AuditLocked(actor, request.arm_id(), "command", detail);
    link = it->second.link;
  }
  if (!link->Send(std::move(message), false)) {
    return absl::UnavailableError(absl::StrCat("arm ", request.arm_id(), " is disconnecting"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::string>> Hub::Deploy(
    std::shared_ptr<const storage::PolicyRow> policy, const std::vector<std::string>& arm_ids,
    const std::string& actor) {
  std::vector<std::string> started;
  std::vector<Push> pushes;
  {
    absl::MutexLock lock(&mu_);
    std::vector<ArmEntry*> targets;
    if (arm_ids.empty()) {
      for (auto& [id, arm] : arms_) {
        if (policy->task.empty() || arm.hello.task() == policy->task) targets.push_back(&arm);
      }
    } else {
      for (const std::string& id : arm_ids) {
        auto it = arms_.find(id);
        if (it == arms_.end()) return absl::NotFoundError(absl::StrCat("no arm ", id));
        if (!policy->task.empty() && it->second.hello.task() != policy->task) {
          return absl::FailedPreconditionError(
              absl::StrCat("arm ", id, " runs task '", it->second.hello.task(), "' but ",
                           policy->version, " is for '", policy->task, "'"));
        }
        targets.push_back(&it->second);
      }
    }
    artifacts_[policy->version] = policy;
    for (ArmEntry* arm : targets) {
      arm->rollout.arm_id = arm->arm_id;
      arm->rollout.desired_version = policy->version;
      arm->rollout.pending_version.clear();
      std::vector<Push> p = PushDesiredLocked(*arm);
      if (!p.empty()) started.push_back(arm->arm_id);
      pushes.insert(pushes.end(), p.begin(), p.end());
      PersistRolloutLocked(*arm);
      AuditLocked(actor, arm->arm_id, "deploy", policy->version);
    }
    // Forget artifacts no arm wants any more.
    for (auto it = artifacts_.begin(); it != artifacts_.end();) {
      bool wanted = false;
      for (const auto& [id, arm] : arms_) wanted |= arm.rollout.desired_version == it->first;
      it = wanted ? std::next(it) : artifacts_.erase(it);
    }
  }
  for (const Push& p : pushes) SendPolicy(p);
  return started;
}

std::vector<v1::ArmRollout> Hub::Rollout() {
  absl::MutexLock lock(&mu_);
  std::vector<v1::ArmRollout> out;
  for (const auto& [id, arm] : arms_) {
    v1::ArmRollout r;
    r.set_arm_id(id);
    r.set_acked_version(arm.rollout.acked_version);
    r.set_pending_version(arm.rollout.pending_version);
    r.set_error(arm.rollout.error);
    out.push_back(std::move(r));
  }
  return out;
}

std::string Hub::CurrentVersion(const std::vector<std::string>& arm_ids, const std::string& task) {
  absl::MutexLock lock(&mu_);
  for (const auto& [id, arm] : arms_) {
    bool selected = arm_ids.empty()
                        ? (task.empty() || arm.hello.task() == task)
                        : std::find(arm_ids.begin(), arm_ids.end(), id) != arm_ids.end();
    if (!selected) continue;
    if (!arm.rollout.desired_version.empty()) return arm.rollout.desired_version;
    if (!arm.rollout.acked_version.empty()) return arm.rollout.acked_version;
  }
  return "";
}

void Hub::CloseAll(const grpc::Status& status) {
  std::vector<std::shared_ptr<ArmPeer>> arms;
  std::vector<std::shared_ptr<ConsolePeer>> consoles;
  {
    absl::MutexLock lock(&mu_);
    for (auto& [id, arm] : arms_) {
      if (arm.link) arms.push_back(arm.link);
    }
    for (auto& [id, console] : consoles_) consoles.push_back(console.link);
  }
  for (auto& link : arms) link->Close(status);
  for (auto& link : consoles) link->Close(status);
}

int Hub::connected_arms() {
  absl::MutexLock lock(&mu_);
  int n = 0;
  for (const auto& [id, arm] : arms_) n += arm.link ? 1 : 0;
  return n;
}

}  // namespace drc::server
