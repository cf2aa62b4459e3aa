#include "tests/arm_agent/fake_arm_link_server.h"

#include <algorithm>
#include <deque>
#include <optional>
#include <thread>

#include "proto/limits.h"

namespace drc::testing {

using Clock = std::chrono::steady_clock;

std::vector<drc::v1::StepRecord> ArmLinkRecord::EpisodeSteps(const std::string& episode_id) const {
  std::vector<drc::v1::StepRecord> out;
  for (auto it = steps.lower_bound({episode_id, 0});
       it != steps.end() && it->first.first == episode_id; ++it) {
    out.push_back(it->second);
  }
  return out;
}

// One arm's stream: what is queued for it and how it is numbered. The handler thread reads; a
// writer thread of its own writes (the sync API allows one reader and one writer at once).
struct FakeArmLinkServer::Session {
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<drc::v1::ServerToArm> outbox;
  bool closed = false;
  uint64_t input_seq = 0;

  bool Push(drc::v1::ServerToArm message) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (closed) return false;
      outbox.push_back(std::move(message));
    }
    wake.notify_all();
    return true;
  }
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      closed = true;
    }
    wake.notify_all();
  }
};

class FakeArmLinkServer::Service : public drc::v1::ArmLink::Service {
 public:
  explicit Service(FakeArmLinkServer* owner) : owner_(owner) {}

  grpc::Status Connect(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<drc::v1::ServerToArm, drc::v1::ArmToServer>* stream) override {
    drc::v1::ArmToServer message;
    if (!stream->Read(&message)) return grpc::Status::OK;
    if (!message.has_hello()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "the first message must be a hello");
    }
    std::shared_ptr<Session> session = owner_->Attach(message.hello());
    if (!session) return grpc::Status(grpc::StatusCode::ALREADY_EXISTS, "an arm is connected");
    drc::v1::ServerToArm ack;
    ack.mutable_hello_ack()->set_server_time_ns(
        std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::system_clock::now().time_since_epoch())
            .count());
    *ack.mutable_hello_ack()->mutable_parameters() = owner_->options_.parameters;
    session->Push(std::move(ack));

    std::thread writer([&] { WriteLoop(*session, stream); });
    while (stream->Read(&message)) owner_->OnMessage(*session, message);
    session->Close();
    writer.join();
    owner_->Detach(session);
    return context->IsCancelled() ? grpc::Status::CANCELLED : grpc::Status::OK;
  }

 private:
  void WriteLoop(Session& session,
                 grpc::ServerReaderWriter<drc::v1::ServerToArm, drc::v1::ArmToServer>* stream) {
    const auto ping_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(owner_->options_.ping_period_s));
    auto next_ping = Clock::now();
    uint64_t nonce = 0;
    while (true) {
      std::optional<drc::v1::ServerToArm> out;
      if (owner_->silent_) {
        std::unique_lock<std::mutex> lock(session.mutex);
        session.wake.wait_for(lock, std::chrono::milliseconds(10), [&] { return session.closed; });
        if (session.closed) return;
        continue;
      }
      {
        std::unique_lock<std::mutex> lock(session.mutex);
        session.wake.wait_until(lock, next_ping,
                                [&] { return session.closed || !session.outbox.empty(); });
        if (session.closed) return;
        if (!session.outbox.empty()) {
          out = std::move(session.outbox.front());
          session.outbox.pop_front();
        }
      }
      if (!out && Clock::now() >= next_ping) {
        out.emplace();
        out->mutable_ping()->set_nonce(++nonce);
        out->mutable_ping()->set_last_round_trip_s(0.0001);
        next_ping = Clock::now() + ping_period;
      }
      if (out && !stream->Write(*out)) {
        session.Close();
        return;
      }
    }
  }

  FakeArmLinkServer* owner_;
};

FakeArmLinkServer::FakeArmLinkServer(FakeArmLinkOptions options)
    : options_(std::move(options)), service_(std::make_unique<Service>(this)) {}

FakeArmLinkServer::~FakeArmLinkServer() { Stop(); }

absl::Status FakeArmLinkServer::Start(int port) {
  if (server_) return absl::FailedPreconditionError("already running");
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort("127.0.0.1:" + std::to_string(port), grpc::InsecureServerCredentials(),
                           &selected_port);
  // drc-server's limit, so a batch drc-server would refuse is refused here too.
  builder.SetMaxReceiveMessageSize(static_cast<int>(limits::kMaxServerReceiveBytes));
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || selected_port == 0) {
    server_.reset();
    return absl::UnavailableError("cannot listen on 127.0.0.1:" + std::to_string(port));
  }
  port_ = selected_port;
  return absl::OkStatus();
}

void FakeArmLinkServer::Stop() {
  if (!server_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (session_) session_->Close();
  }
  // Open streams are cancelled at the deadline; Shutdown returns once their handlers returned.
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(50));
  server_->Wait();
  server_.reset();
}

bool FakeArmLinkServer::Send(drc::v1::ServerToArm message) {
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    session = session_;
  }
  return session && session->Push(std::move(message));
}

bool FakeArmLinkServer::SendInput(drc::v1::OperatorInput input) {
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    session = session_;
  }
  if (!session) return false;
  drc::v1::ServerToArm message;
  {
    std::lock_guard<std::mutex> lock(session->mutex);
    input.set_input_seq(++session->input_seq);
  }
  *message.mutable_input() = std::move(input);
  return session->Push(std::move(message));
}

void FakeArmLinkServer::SetSilent(bool silent) { silent_ = silent; }

void FakeArmLinkServer::SetAcking(bool acking) {
  std::lock_guard<std::mutex> lock(mutex_);
  acking_ = acking;
}

bool FakeArmLinkServer::connected() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return session_ != nullptr;
}

bool FakeArmLinkServer::WaitFor(const std::function<bool(const ArmLinkRecord&)>& predicate,
                                double timeout_s) const {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_until(lock, deadline, [&] { return predicate(record_); });
}

std::shared_ptr<FakeArmLinkServer::Session> FakeArmLinkServer::Attach(
    const drc::v1::ArmHello& hello) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (session_) return nullptr;
  session_ = std::make_shared<Session>();
  record_.hellos.push_back(hello);
  changed_.notify_all();
  return session_;
}

void FakeArmLinkServer::Detach(const std::shared_ptr<Session>& session) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (session_ == session) session_ = nullptr;
  record_.stream_ends.push_back(Clock::now());
  changed_.notify_all();
}

void FakeArmLinkServer::OnMessage(Session& session, const drc::v1::ArmToServer& message) {
  std::optional<drc::v1::ServerToArm> ack;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    switch (message.body_case()) {
      case drc::v1::ArmToServer::kSteps: {
        ++record_.batches;
        record_.largest_batch_bytes =
            std::max(record_.largest_batch_bytes, message.steps().ByteSizeLong());
        drc::v1::StepAck* step_ack = nullptr;
        if (acking_) step_ack = ack.emplace().mutable_step_ack();
        drc::v1::StepRange* range = nullptr;
        for (const drc::v1::StepRecord& step : message.steps().steps()) {
          const bool inserted =
              record_.steps
                  .emplace(ArmLinkRecord::StepKey{step.episode_id(), step.step_index()}, step)
                  .second;
          if (!inserted) ++record_.duplicate_steps;
          if (step_ack == nullptr) continue;
          // Consecutive steps of one episode share a range.
          if (range != nullptr && range->episode_id() == step.episode_id() &&
              range->last_step() + 1 == step.step_index()) {
            range->set_last_step(step.step_index());
          } else {
            range = step_ack->add_ranges();
            range->set_episode_id(step.episode_id());
            range->set_first_step(step.step_index());
            range->set_last_step(step.step_index());
          }
        }
        break;
      }
      case drc::v1::ArmToServer::kEpisode: {
        const drc::v1::EpisodeEvent& event = message.episode();
        bool inserted = false;
        if (event.has_start()) {
          inserted = record_.episode_starts.emplace(event.episode_id(), event.start()).second;
          if (inserted) record_.latest_episode_id = event.episode_id();
        } else if (event.has_end()) {
          inserted = record_.episode_ends.emplace(event.episode_id(), event.end()).second;
        }
        if (!inserted) ++record_.duplicate_events;
        if (acking_) {
          drc::v1::EpisodeEventAck* event_ack =
              ack.emplace().mutable_step_ack()->add_episode_events();
          event_ack->set_episode_id(event.episode_id());
          event_ack->set_start(event.has_start());
          event_ack->set_end(event.has_end());
        }
        break;
      }
      case drc::v1::ArmToServer::kTelemetry:
        record_.telemetry.push_back(message.telemetry());
        break;
      case drc::v1::ArmToServer::kPolicyAck:
        record_.policy_acks.push_back(message.policy_ack());
        break;
      case drc::v1::ArmToServer::kPong:
        ++record_.pongs;
        break;
      default:
        break;
    }
  }
  changed_.notify_all();
  // Acknowledged only after storing, as the real server does after its commit.
  if (ack) session.Push(std::move(*ack));
}

}  // namespace drc::testing
