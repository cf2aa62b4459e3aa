#ifndef DRC_TESTS_SERVER_FAKE_CLIENTS_H_
#define DRC_TESTS_SERVER_FAKE_CLIENTS_H_

// Fake arm and console clients speaking drc.v1 to a real server on 127.0.0.1, for tests and
// benchmarks. Each runs a reader thread that records what arrives; writes are serialised.
//
// Thread-safety: every method is thread-safe.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "drc/v1/arm_link.grpc.pb.h"
#include "drc/v1/operator.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace drc::testing {

inline std::unique_ptr<grpc::ClientContext> AuthedContext(const std::string& token) {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
  return context;
}

inline int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A step with valid poses, for an episode.
inline v1::StepRecord MakeStep(const std::string& episode_id, uint32_t index, bool pedal) {
  v1::StepRecord s;
  s.set_episode_id(episode_id);
  s.set_step_index(index);
  s.set_stamp_ns(NowNs());
  for (int i = 0; i < 16; ++i) s.mutable_observation()->add_image_features(0.01f * i);
  s.mutable_observation()->mutable_gripper_pose()->set_qw(1);
  s.mutable_policy_action()->mutable_pose()->set_qw(1);
  s.mutable_policy_action()->mutable_pose()->set_x_m(0.3 + 0.001 * index);
  s.mutable_executed_action()->mutable_pose()->set_qw(1);
  s.mutable_executed_action()->mutable_pose()->set_x_m(0.31 + 0.001 * index);
  s.set_decay_factor(pedal ? 1.0 : 0.5);
  s.set_pedal_held(pedal);
  s.set_mode(pedal ? v1::ARM_MODE_CORRECTING : v1::ARM_MODE_AUTONOMOUS);
  s.set_method(v1::CORRECTION_METHOD_DRC);
  return s;
}

// What both fakes share: one bidirectional stream with serialised writes, a reader thread, and
// the lock and condition under which the reader keeps what arrives.
template <typename Out, typename In>
class FakeStream {
 public:
  bool Send(const Out& message) {
    std::lock_guard<std::mutex> lock(write_mu_);
    return stream_ && stream_->Write(message);
  }

  // Waits up to `timeout_s` for `done` (evaluated under the lock) to hold.
  bool WaitFor(const std::function<bool()>& done, double timeout_s = 5) {
    std::unique_lock<std::mutex> lock(mu_);
    return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), done);
  }

 protected:
  // Closes from the client side (WritesDone, then cancel) and joins the reader; the stream's
  // status, OK when none was open.
  grpc::Status CloseStream() {
    grpc::Status status;
    if (stream_) {
      {
        std::lock_guard<std::mutex> lock(write_mu_);
        stream_->WritesDone();
      }
      context_->TryCancel();
      if (reader_.joinable()) reader_.join();
      status = stream_->Finish();
      stream_.reset();
    }
    return status;
  }

  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<Out, In>> stream_;
  std::thread reader_;
  std::mutex write_mu_;
  std::mutex mu_;
  std::condition_variable changed_;
};

class FakeArm : public FakeStream<v1::ArmToServer, v1::ServerToArm> {
 public:
  FakeArm(std::shared_ptr<grpc::Channel> channel, std::string token, std::string arm_id,
          std::string task = "harvest")
      : stub_(v1::ArmLink::NewStub(std::move(channel))),
        token_(std::move(token)),
        arm_id_(std::move(arm_id)),
        task_(std::move(task)) {}
  ~FakeArm() { Disconnect(); }

  // Opens the stream and sends the hello; OK once a HelloAck arrived, else the stream's status.
  grpc::Status Connect(const std::string& policy_version = "") {
    Disconnect();
    context_ = AuthedContext(token_);
    stream_ = stub_->Connect(context_.get());
    v1::ArmToServer hello;
    hello.mutable_hello()->set_arm_id(arm_id_);
    hello.mutable_hello()->set_backend("fake");
    hello.mutable_hello()->set_task(task_);
    hello.mutable_hello()->set_object("raspberry");
    hello.mutable_hello()->set_policy_version(policy_version);
    hello.mutable_hello()->set_protocol_revision(1);
    stream_->Write(hello);
    v1::ServerToArm first;
    if (!stream_->Read(&first) || !first.has_hello_ack()) {
      grpc::Status status = stream_->Finish();
      stream_.reset();
      return status.ok() ? grpc::Status(grpc::StatusCode::UNKNOWN, "no HelloAck") : status;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      hello_ack_ = first.hello_ack();
      connected_ = true;
    }
    reader_ = std::thread([this] { ReadLoop(); });
    return grpc::Status::OK;
  }

  // Closes from the client side (WritesDone) and joins the reader.
  grpc::Status Disconnect() { return CloseStream(); }
  bool SendSteps(uint64_t seq, const std::vector<v1::StepRecord>& steps) {
    v1::ArmToServer m;
    m.mutable_steps()->set_batch_seq(seq);
    for (const auto& s : steps) *m.mutable_steps()->add_steps() = s;
    return Send(m);
  }
  bool SendTelemetry(int64_t stamp_ns, const std::vector<v1::CameraFrame>& frames = {}) {
    v1::ArmToServer m;
    m.mutable_telemetry()->set_stamp_ns(stamp_ns);
    m.mutable_telemetry()->set_mode(v1::ARM_MODE_AUTONOMOUS);
    m.mutable_telemetry()->mutable_pose()->set_qw(1);
    for (const v1::CameraFrame& f : frames) *m.mutable_telemetry()->add_frames() = f;
    return Send(m);
  }

  void set_auto_pong(bool on) { auto_pong_ = on; }
  // Called (on the reader thread) for each operator input as it arrives.
  void set_on_input(std::function<void(const v1::OperatorInput&)> f) {
    std::lock_guard<std::mutex> lock(mu_);
    on_input_ = std::move(f);
  }

  // Everything below must be read under the lock WaitFor holds, or through these copies.
  std::vector<v1::OperatorInput> inputs() {
    std::lock_guard<std::mutex> lock(mu_);
    return inputs_;
  }
  std::set<std::pair<std::string, uint32_t>> acked() {
    std::lock_guard<std::mutex> lock(mu_);
    return acked_;
  }
  std::vector<v1::EpisodeEventAck> episode_acks() {
    std::lock_guard<std::mutex> lock(mu_);
    return episode_acks_;
  }
  // Steps the server answered as rejected for good, in arrival order.
  std::vector<v1::RejectedStep> rejected() {
    std::lock_guard<std::mutex> lock(mu_);
    return rejected_;
  }
  // Episode events the server answered as rejected for good, in arrival order.
  std::vector<v1::RejectedEpisodeEvent> rejected_events() {
    std::lock_guard<std::mutex> lock(mu_);
    return rejected_events_;
  }
  std::vector<v1::PolicyChunk> policy_chunks() {
    std::lock_guard<std::mutex> lock(mu_);
    return chunks_;
  }
  v1::HelloAck hello_ack() {
    std::lock_guard<std::mutex> lock(mu_);
    return hello_ack_;
  }
  bool connected() {
    std::lock_guard<std::mutex> lock(mu_);
    return connected_;
  }
  int pings() {
    std::lock_guard<std::mutex> lock(mu_);
    return pings_;
  }
  // Unlocked access for WaitFor predicates (which run under the lock).
  const std::vector<v1::OperatorInput>& inputs_locked() const { return inputs_; }
  const std::set<std::pair<std::string, uint32_t>>& acked_locked() const { return acked_; }
  const std::vector<v1::PolicyChunk>& chunks_locked() const { return chunks_; }
  const std::vector<v1::EpisodeEventAck>& episode_acks_locked() const { return episode_acks_; }
  const std::vector<v1::RejectedStep>& rejected_locked() const { return rejected_; }
  const std::vector<v1::RejectedEpisodeEvent>& rejected_events_locked() const {
    return rejected_events_;
  }
  bool connected_locked() const { return connected_; }
  int pings_locked() const { return pings_; }

 private:
  void ReadLoop() {
    v1::ServerToArm m;
    while (stream_->Read(&m)) {
      if (m.has_ping() && auto_pong_) {
        v1::ArmToServer pong;
        pong.mutable_pong()->set_nonce(m.ping().nonce());
        Send(pong);
      }
      std::lock_guard<std::mutex> lock(mu_);
      switch (m.body_case()) {
        case v1::ServerToArm::kInput:
          inputs_.push_back(m.input());
          if (on_input_) on_input_(m.input());
          break;
        case v1::ServerToArm::kStepAck:
          for (const v1::StepRange& r : m.step_ack().ranges()) {
            for (uint32_t i = r.first_step(); i <= r.last_step(); ++i) {
              acked_.insert({r.episode_id(), i});
            }
          }
          for (const auto& e : m.step_ack().episode_events()) episode_acks_.push_back(e);
          for (const auto& r : m.step_ack().rejected()) rejected_.push_back(r);
          for (const auto& r : m.step_ack().rejected_episode_events()) {
            rejected_events_.push_back(r);
          }
          break;
        case v1::ServerToArm::kPolicyChunk:
          chunks_.push_back(m.policy_chunk());
          break;
        case v1::ServerToArm::kPing:
          ++pings_;
          break;
        default:
          break;
      }
      changed_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mu_);
    connected_ = false;
    changed_.notify_all();
  }

  std::unique_ptr<v1::ArmLink::Stub> stub_;
  std::string token_, arm_id_, task_;
  std::atomic<bool> auto_pong_{true};

  bool connected_ = false;
  v1::HelloAck hello_ack_;
  std::vector<v1::OperatorInput> inputs_;
  std::set<std::pair<std::string, uint32_t>> acked_;
  std::vector<v1::EpisodeEventAck> episode_acks_;
  std::vector<v1::RejectedStep> rejected_;
  std::vector<v1::RejectedEpisodeEvent> rejected_events_;
  std::vector<v1::PolicyChunk> chunks_;
  int pings_ = 0;
  std::function<void(const v1::OperatorInput&)> on_input_;
};

class FakeConsole : public FakeStream<v1::ConsoleToServer, v1::ArmsView> {
 public:
  FakeConsole(std::shared_ptr<grpc::Channel> channel, std::string token)
      : stub_(v1::Operator::NewStub(std::move(channel))), token_(std::move(token)) {}
  ~FakeConsole() { Close(); }

  // Sends the hello; true once the first view arrived.
  bool Open(const std::string& name, bool watch_only = false,
            const std::vector<std::string>& lockstep_arms = {}, bool want_frames = false) {
    context_ = AuthedContext(token_);
    stream_ = stub_->Operate(context_.get());
    v1::ConsoleToServer hello;
    hello.mutable_hello()->set_console_name(name);
    hello.mutable_hello()->set_watch_only(watch_only);
    hello.mutable_hello()->set_want_frames(want_frames);
    for (const std::string& arm : lockstep_arms) hello.mutable_hello()->add_lockstep_arms(arm);
    stream_->Write(hello);
    reader_ = std::thread([this] { ReadLoop(); });
    return WaitFor([this] { return !views_.empty() || ended_; }) && !views_.empty();
  }

  bool SendInput(const std::string& arm_id, bool pedal, double dx_m, uint64_t seq = 0) {
    v1::ConsoleToServer m;
    v1::OperatorInput* in = m.mutable_input();
    in->set_arm_id(arm_id);
    in->set_input_seq(seq);
    in->set_stamp_ns(NowNs());
    in->set_pedal(pedal);
    in->mutable_handle_displacement()->set_dx_m(dx_m);
    return Send(m);
  }

  grpc::Status Close() { return CloseStream(); }
  // The stream's status once the server ended it.
  grpc::Status WaitEnded(double timeout_s = 5) {
    WaitFor([this] { return ended_; }, timeout_s);
    if (reader_.joinable()) reader_.join();
    grpc::Status status = stream_->Finish();
    stream_.reset();
    return status;
  }
  const std::vector<v1::ArmsView>& views_locked() const { return views_; }
  std::vector<v1::ArmsView> views() {
    std::lock_guard<std::mutex> lock(mu_);
    return views_;
  }

 private:
  void ReadLoop() {
    v1::ArmsView v;
    while (stream_->Read(&v)) {
      std::lock_guard<std::mutex> lock(mu_);
      views_.push_back(v);
      changed_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = true;
    changed_.notify_all();
  }

  std::unique_ptr<v1::Operator::Stub> stub_;
  std::string token_;
  std::vector<v1::ArmsView> views_;
  bool ended_ = false;
};

}  // namespace drc::testing

#endif  // DRC_TESTS_SERVER_FAKE_CLIENTS_H_
