#include "server/arm_link_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "server/convert.h"
#include "server/outgoing_queue.h"
#include "server/serial_write_reactor.h"
#include "server/training.h"

namespace drc::server {
namespace {

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("server"); }

// Step batches of one stream waiting for their commit before the stream reads more: the arm's
// own spool absorbs the backlog instead of the server's memory.
constexpr int kMaxPendingBatches = 8;

// Consecutive step indices of one episode become one StepRange.
v1::StepAck MakeAck(std::vector<storage::StepKey> keys) {
  std::sort(keys.begin(), keys.end(), [](const storage::StepKey& a, const storage::StepKey& b) {
    return a.episode_id != b.episode_id ? a.episode_id < b.episode_id : a.step_index < b.step_index;
  });
  v1::StepAck ack;
  v1::StepRange* range = nullptr;
  for (const storage::StepKey& k : keys) {
    if (range != nullptr && range->episode_id() == k.episode_id &&
        (k.step_index == range->last_step() || k.step_index == range->last_step() + 1)) {
      range->set_last_step(k.step_index);
      continue;
    }
    range = ack.add_ranges();
    range->set_episode_id(k.episode_id);
    range->set_first_step(k.step_index);
    range->set_last_step(k.step_index);
  }
  return ack;
}

// Names a step refused for good, so that the arm stops sending it (arm_link.proto, StepAck).
// A step without an episode id names nothing the arm could match, and is not answered.
void AddRejected(v1::StepAck& ack, const std::string& episode_id, uint32_t step_index,
                 absl::string_view reason) {
  if (episode_id.empty()) return;
  v1::RejectedStep* rejected = ack.add_rejected();
  rejected->set_episode_id(episode_id);
  rejected->set_step_index(step_index);
  rejected->set_reason(std::string(reason));
}

// The episode-event counterpart of AddRejected: a StepAck that names one refused event.
v1::ServerToArm RejectedEventMessage(const std::string& episode_id, bool start,
                                     absl::string_view reason) {
  v1::ServerToArm message;
  v1::RejectedEpisodeEvent* rejected = message.mutable_step_ack()->add_rejected_episode_events();
  rejected->set_episode_id(episode_id);
  rejected->set_start(start);
  rejected->set_reason(std::string(reason));
  return message;
}

// Whether the store refused an episode event for good (it will refuse it every time it is
// sent), as opposed to failing for a passing reason (I/O: the arm's resend may succeed).
bool RefusedForGood(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kPermissionDenied:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kNotFound:
    case absl::StatusCode::kAlreadyExists:
    case absl::StatusCode::kOutOfRange:
      return true;
    default:
      return false;
  }
}

// One line per power of two of a stream's refusals keeps a misbehaving arm from flooding the
// log. `count` is the stream's; it is shared with the writer's callbacks, which may outlive it.
void LogRefusal(const std::string& arm_id, std::atomic<uint64_t>& count, absl::string_view what) {
  const uint64_t n = ++count;
  if ((n & (n - 1)) == 0) {
    Log()->warn("arm {}: rejected message #{}: {}", arm_id.empty() ? "?" : arm_id, n,
                std::string(what));
  }
}

class ArmStream final : public SerialWriteReactor<v1::ArmToServer, v1::ServerToArm>,
                        public ArmPeer,
                        public std::enable_shared_from_this<ArmStream> {
 public:
  ArmStream(const ServiceDeps& deps, grpc::CallbackServerContext* context)
      : SerialWriteReactor("write to the arm failed"),
        deps_(deps),
        context_(context),
        last_receive_ns_(deps.clock()) {}

  void Begin() {
    self_ = shared_from_this();
    absl::StatusOr<Caller> caller = deps_.tokens->Check(*context_, {Role::kArm});
    if (!caller.ok()) {
      Close(ToGrpc(caller.status()));
      return;
    }
    caller_ = *std::move(caller);
    StartReading();
  }

  // --- ArmPeer ---------------------------------------------------------------------------
  bool Send(v1::ServerToArm message, bool bulk) override {
    {
      absl::MutexLock lock(&mu_);
      if (finishing_) return false;
      outgoing_.Push(std::move(message), bulk);
    }
    Pump();
    return true;
  }

  bool SendInput(const v1::OperatorInput& input, int64_t received_ns) override {
    {
      absl::MutexLock lock(&mu_);
      if (finishing_) return false;
      outgoing_.PushInput(input, next_input_seq_++, received_ns);
    }
    Pump();
    return true;
  }

  void Close(const grpc::Status& status) override { CloseWith(status); }

  size_t QueuedMessages() override {
    absl::MutexLock lock(&mu_);
    return outgoing_.size();
  }

  int64_t last_receive_ns() const override {
    // While reads are paused for the writer the arm cannot be heard; that is not a dead link.
    if (paused_.load()) return deps_.clock();
    return last_receive_ns_.load();
  }

  // --- Reactions -------------------------------------------------------------------------
  void OnReadDone(bool ok) override {
    if (!ok) {
      Close(grpc::Status::OK);
      return;
    }
    last_receive_ns_ = deps_.clock();
    if (deps_.metrics) deps_.metrics->CountArmIn();
    Handle();
    {
      absl::MutexLock lock(&mu_);
      reading_ = false;
    }
    StartReading();
  }

  void OnDone() override {
    if (registered_) deps_.hub->DisconnectArm(arm_id_, this);
    std::shared_ptr<ArmStream> keep = std::move(self_);
    // `keep` may be the last owner: this object ends with this scope.
  }

 private:
  // Starts the next read unless one is outstanding, the stream is closing, or too many batches
  // wait for their commit.
  void StartReading() {
    {
      absl::MutexLock lock(&mu_);
      if (reading_ || finishing_) return;
      if (pending_batches_ >= kMaxPendingBatches) {
        paused_ = true;
        return;
      }
      paused_ = false;
      reading_ = true;
    }
    StartRead(&in_);
  }

  // --- SerialWriteReactor ------------------------------------------------------------------
  // Urgent messages (inputs, acks, commands) before bulk ones (policy chunks, pings).
  bool TakeNextLocked(v1::ServerToArm& out, int64_t& received_ns) override
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return outgoing_.Take(out, received_ns);
  }
  void DropQueuedLocked() override ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { outgoing_.Clear(); }
  void BeforeWrite(int64_t received_ns) override {
    if (received_ns != 0 && deps_.metrics) {
      deps_.metrics->ObserveRouting((deps_.clock() - received_ns) * 1e-9);
    }
  }
  void OnWritten() override {
    if (deps_.metrics) deps_.metrics->CountArmOut();
  }

  void Reject(const absl::Status& status) {
    if (deps_.metrics) deps_.metrics->CountBadMessage();
    LogRefusal(arm_id_, *rejected_, status.message());
  }

  void Handle() {
    if (!registered_) {
      if (!in_.has_hello()) {
        Close(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                           "the first message on ArmLink.Connect must be an ArmHello"));
        return;
      }
      absl::Status valid = ValidateHello(in_.hello());
      if (valid.ok()) valid = CheckArmIdentity(caller_, in_.hello().arm_id());
      if (!valid.ok()) {
        Close(ToGrpc(valid));
        return;
      }
      absl::Status connected = deps_.hub->ConnectArm(in_.hello(), shared_from_this());
      if (!connected.ok()) {
        Close(ToGrpc(connected));
        return;
      }
      arm_id_ = in_.hello().arm_id();
      registered_ = true;
      return;
    }
    switch (in_.body_case()) {
      case v1::ArmToServer::kTelemetry: {
        absl::Status valid = ValidateTelemetry(in_.telemetry());
        if (!valid.ok()) return Reject(valid);
        deps_.hub->OnTelemetry(arm_id_, std::move(*in_.mutable_telemetry()));
        return;
      }
      case v1::ArmToServer::kSteps:
        return HandleSteps();
      case v1::ArmToServer::kEpisode:
        return HandleEpisode();
      case v1::ArmToServer::kPolicyAck: {
        absl::Status valid = ValidateId("policy version", in_.policy_ack().version());
        if (!valid.ok()) return Reject(valid);
        deps_.hub->OnPolicyAck(arm_id_, in_.policy_ack());
        return;
      }
      case v1::ArmToServer::kPong:
        deps_.hub->OnPong(arm_id_, in_.pong().nonce());
        return;
      case v1::ArmToServer::kHello:
        return Reject(absl::InvalidArgumentError("a second ArmHello on one stream is ignored"));
      case v1::ArmToServer::BODY_NOT_SET:
        return Reject(absl::InvalidArgumentError("empty ArmToServer message"));
    }
  }

  // Valid steps go to the writer and are acknowledged once committed; a step that fails
  // validation, or that the store refuses for good, is answered in a StepAck's `rejected` so
  // the arm stops re-sending it.
  void HandleSteps() {
    const v1::StepBatch& batch = in_.steps();
    if (batch.steps_size() > kMaxStepsPerBatch) {
      return Reject(absl::InvalidArgumentError(absl::StrCat(
          "a batch of ", batch.steps_size(), " steps exceeds the limit of ", kMaxStepsPerBatch)));
    }
    std::vector<storage::StepRow> rows;
    rows.reserve(batch.steps_size());
    v1::StepAck invalid_ack;
    uint64_t invalid = 0;
    for (const v1::StepRecord& step : batch.steps()) {
      absl::Status valid = ValidateStep(step);
      if (!valid.ok()) {
        ++invalid;
        Reject(valid);
        AddRejected(invalid_ack, step.episode_id(), step.step_index(), valid.message());
        continue;
      }
      rows.push_back(ToRow(step));
      rows.back().sender_arm_id = arm_id_;  // checked against the episode's owner on insert
    }
    if (deps_.metrics && invalid > 0) deps_.metrics->AddInvalidSteps(invalid);
    if (invalid_ack.rejected_size() > 0) {
      v1::ServerToArm message;
      *message.mutable_step_ack() = std::move(invalid_ack);
      Send(std::move(message), false);
    }
    if (rows.empty()) return;
    {
      absl::MutexLock lock(&mu_);
      ++pending_batches_;
    }
    std::weak_ptr<ArmStream> weak = weak_from_this();
    Metrics* metrics = deps_.metrics;
    std::string arm_id = arm_id_;
    std::shared_ptr<std::atomic<uint64_t>> refusals = rejected_;
    absl::Status submitted = deps_.writer->SubmitSteps(
        std::move(rows), [weak, metrics, arm_id, refusals](const absl::Status& commit,
                                                           storage::StepInsertResult result) {
          if (commit.ok() && metrics) {
            metrics->AddSteps(result.inserted, result.duplicates, result.rejected.size(),
                              result.failed.size());
          }
          if (!commit.ok()) {
            Log()->error("arm {}: steps not committed ({}); they stay unacknowledged", arm_id,
                         commit.ToString());
          } else if (!result.failed.empty()) {
            const auto& [key, why] = result.failed.front();
            Log()->error(
                "arm {}: {} steps not stored for now (first {}/{}: {}); they stay "
                "unacknowledged",
                arm_id, result.failed.size(), key.episode_id, key.step_index, why);
          }
          // Without a commit nothing of the transaction holds, its refusals included.
          v1::StepAck ack;
          if (commit.ok()) {
            ack = MakeAck(std::move(result.durable));
            for (const auto& [key, why] : result.rejected) {
              LogRefusal(
                  arm_id, *refusals,
                  absl::StrCat("step ", key.episode_id, "/", key.step_index, " not stored: ", why));
              AddRejected(ack, key.episode_id, key.step_index, why);
            }
          }
          std::shared_ptr<ArmStream> self = weak.lock();
          if (!self) return;
          if (ack.ranges_size() > 0 || ack.rejected_size() > 0) {
            v1::ServerToArm message;
            *message.mutable_step_ack() = std::move(ack);
            self->Send(std::move(message), false);
          }
          {
            absl::MutexLock lock(&self->mu_);
            --self->pending_batches_;
          }
          self->StartReading();
        });
    if (!submitted.ok()) {
      absl::MutexLock lock(&mu_);
      --pending_batches_;
    }
  }

  // A stored event is acknowledged once committed; one that fails validation, or that the store
  // refuses for good, is answered in a StepAck's `rejected_episode_events` so the arm stops
  // re-sending it. An event without an episode id names nothing the arm could match.
  void HandleEpisode() {
    const v1::EpisodeEvent& event = in_.episode();
    absl::Status valid = ValidateEpisodeEvent(event);
    if (!valid.ok()) {
      Reject(valid);
      if (!event.episode_id().empty() && event.event_case() != v1::EpisodeEvent::EVENT_NOT_SET) {
        Send(RejectedEventMessage(event.episode_id(), event.has_start(), valid.message()), false);
      }
      return;
    }
    struct Outcome {
      bool applied = false;
      bool corrected_end = false;
      std::string task;
      absl::Status status;
    };
    auto outcome = std::make_shared<Outcome>();
    bool is_start = event.has_start();
    std::string episode_id = event.episode_id();
    std::string arm_id = arm_id_;
    storage::EpisodeStartRow start;
    storage::EpisodeEndRow end;
    if (is_start) {
      start = ToRow(episode_id, arm_id, event.start());
    } else {
      end = ToRow(episode_id, event.end());
    }
    std::weak_ptr<ArmStream> weak = weak_from_this();
    TrainingManager* training = deps_.training;
    Metrics* metrics = deps_.metrics;
    absl::Status submitted = deps_.writer->Submit(
        [=](storage::Store& store) {
          absl::StatusOr<bool> applied =
              is_start ? store.StartEpisode(start) : store.EndEpisode(end, arm_id);
          if (!applied.ok()) {
            outcome->status = applied.status();
            return;
          }
          outcome->applied = *applied;
          if (!is_start && *applied) {
            absl::StatusOr<storage::EpisodeRow> row = store.GetEpisode(episode_id);
            if (row.ok() && row->start.dataset_tag == v1::DATASET_TAG_CORRECTED) {
              outcome->corrected_end = true;
              outcome->task = row->start.task;
            }
          }
        },
        [=](const absl::Status& commit) {
          if (commit.ok() && RefusedForGood(outcome->status)) {
            if (metrics) metrics->CountBadMessage();
            Log()->warn("arm {}: episode {} {} refused: {}", arm_id, episode_id,
                        is_start ? "start" : "end", outcome->status.ToString());
            if (std::shared_ptr<ArmStream> self = weak.lock()) {
              self->Send(RejectedEventMessage(episode_id, is_start, outcome->status.message()),
                         false);
            }
            return;
          }
          if (!commit.ok() || !outcome->status.ok()) {
            Log()->error(
                "arm {}: episode {} event not stored for now ({}); it stays "
                "unacknowledged",
                arm_id, episode_id, (commit.ok() ? outcome->status : commit).ToString());
            return;
          }
          if (outcome->corrected_end && training != nullptr) {
            training->OnCorrectedEpisodeEnded(outcome->task);
          }
          std::shared_ptr<ArmStream> self = weak.lock();
          if (!self) return;
          v1::ServerToArm message;
          v1::EpisodeEventAck* ack = message.mutable_step_ack()->add_episode_events();
          ack->set_episode_id(episode_id);
          ack->set_start(is_start);
          ack->set_end(!is_start);
          self->Send(std::move(message), false);
        });
    if (!submitted.ok()) Log()->warn("arm {}: {}", arm_id_, submitted.ToString());
  }

  const ServiceDeps& deps_;
  grpc::CallbackServerContext* context_;
  std::shared_ptr<ArmStream> self_;
  v1::ArmToServer in_;
  // Who authenticated this stream (the hello's arm id is checked against it).
  Caller caller_;
  std::string arm_id_;
  bool registered_ = false;
  // Messages and steps refused on this stream, for the log's rate limit.
  std::shared_ptr<std::atomic<uint64_t>> rejected_ = std::make_shared<std::atomic<uint64_t>>(0);
  std::atomic<int64_t> last_receive_ns_;
  std::atomic<bool> paused_{false};

  // mu_ (SerialWriteReactor's) guards these too.
  OutgoingQueue outgoing_ ABSL_GUARDED_BY(mu_);
  bool reading_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t next_input_seq_ ABSL_GUARDED_BY(mu_) = 1;
  int pending_batches_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

grpc::ServerBidiReactor<v1::ArmToServer, v1::ServerToArm>* ArmLinkService::Connect(
    grpc::CallbackServerContext* context) {
  auto stream = std::make_shared<ArmStream>(deps_, context);
  stream->Begin();
  return stream.get();
}

}  // namespace drc::server
