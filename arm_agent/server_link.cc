#include "arm_agent/server_link.h"

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "common/log.h"
#include "proto/limits.h"
#include "proto/tls.h"

namespace drc::arm {
namespace {

using Clock = std::chrono::steady_clock;

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

std::shared_ptr<spdlog::logger> Log() { return common::ComponentLogger("arm.link"); }

std::shared_ptr<grpc::ChannelCredentials> Credentials(const LinkConfig& config) {
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials = tls::ClientCredentials(
      {.ca = config.tls_ca_file, .cert = config.tls_cert_file, .key = config.tls_key_file});
  if (credentials.ok()) return *credentials;
  // drc-arm checks the files before it starts (arm_app.cc); should one go missing since, the
  // link fails its TLS handshake rather than fall back to plaintext.
  Log()->error("TLS: {}", std::string(credentials.status().message()));
  return grpc::SslCredentials(grpc::SslCredentialsOptions{});
}

}  // namespace

ServerLink::ServerLink(LinkConfig config, drc::v1::ArmHello hello, Spool* spool,
                       absl::Mutex* spool_mutex, LinkCallbacks callbacks)
    : config_(std::move(config)),
      hello_(std::move(hello)),
      spool_(spool),
      spool_mutex_(spool_mutex),
      callbacks_(std::move(callbacks)) {
  grpc::ChannelArguments args;
  // gRPC's own reconnect backoff is capped like ours, so a returning server is found quickly.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, static_cast<int>(config_.max_backoff_s * 1000));
  channel_ = grpc::CreateCustomChannel(config_.server_address, Credentials(config_), args);
  stub_ = drc::v1::ArmLink::NewStub(channel_);
}

ServerLink::~ServerLink() { Stop(); }

void ServerLink::Start() {
  thread_ = std::thread([this] { Run(); });
}

void ServerLink::Stop() {
  stopping_ = true;
  {
    absl::MutexLock lock(&mutex_);
    if (context_ != nullptr) context_->TryCancel();
  }
  Wake();
  if (thread_.joinable()) thread_.join();
}

void ServerLink::Wake() {
  {
    absl::MutexLock lock(&mutex_);
    woken_ = true;
  }
  wake_.SignalAll();
}

void ServerLink::SendTelemetry(drc::v1::Telemetry telemetry) {
  {
    absl::MutexLock lock(&mutex_);
    telemetry_ = std::move(telemetry);
  }
  Wake();
}

void ServerLink::SendPolicyAck(drc::v1::PolicyAck ack) {
  {
    absl::MutexLock lock(&mutex_);
    policy_ack_ = std::move(ack);
  }
  Wake();
}

void ServerLink::NotifySpoolChanged() { Wake(); }

void ServerLink::SetPolicyVersion(const std::string& version) {
  absl::MutexLock lock(&mutex_);
  hello_.set_policy_version(version);
}

bool ServerLink::WaitUntilDrained(double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    {
      absl::MutexLock lock(spool_mutex_);
      absl::StatusOr<int64_t> pending = spool_->PendingItems();
      if (pending.ok() && *pending == 0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void ServerLink::Run() {
  double backoff_s = config_.initial_backoff_s;
  std::string last_failure;
  while (!stopping_) {
    const auto started = Clock::now();
    const std::string why = RunConnection();
    const bool was_connected = connected_.exchange(false);
    if (callbacks_.on_disconnected) callbacks_.on_disconnected(why);
    if (stopping_) break;
    if (was_connected) {
      Log()->warn("link to {} lost: {}", config_.server_address, why);
    } else if (why != last_failure) {
      // Once per reason, not at every retry: a wrong token would otherwise log every backoff.
      Log()->warn("cannot connect to {}: {} (retrying)", config_.server_address, why);
    }
    last_failure = was_connected ? "" : why;
    // A connection that lasted a while starts the backoff afresh.
    if (Clock::now() - started > std::chrono::seconds(5)) backoff_s = config_.initial_backoff_s;
    {
      absl::MutexLock lock(&mutex_);
      const absl::Time deadline = absl::Now() + absl::Seconds(backoff_s);
      while (!stopping_.load()) {
        if (wake_.WaitWithDeadline(&mutex_, deadline)) break;  // timed out
      }
    }
    backoff_s = std::min(backoff_s * 2.0, config_.max_backoff_s);
    ++reconnects_;
  }
}

void ServerLink::Reader(
    grpc::ClientReaderWriter<drc::v1::ArmToServer, drc::v1::ServerToArm>* stream) {
  drc::v1::ServerToArm message;
  while (stream->Read(&message)) {
    last_receive_ns_ = NowNs();
    switch (message.body_case()) {
      case drc::v1::ServerToArm::kHelloAck:
        connected_ = true;
        Log()->info("connected to {}", config_.server_address);
        if (callbacks_.on_connected) callbacks_.on_connected(message.hello_ack());
        break;
      case drc::v1::ServerToArm::kInput:
        if (callbacks_.on_input) callbacks_.on_input(message.input());
        break;
      case drc::v1::ServerToArm::kMode:
        if (callbacks_.on_mode) callbacks_.on_mode(message.mode());
        break;
      case drc::v1::ServerToArm::kEpisode:
        if (callbacks_.on_episode) callbacks_.on_episode(message.episode());
        break;
      case drc::v1::ServerToArm::kPolicyChunk:
        if (callbacks_.on_policy_chunk) callbacks_.on_policy_chunk(message.policy_chunk());
        break;
      case drc::v1::ServerToArm::kStepAck: {
        {
          absl::MutexLock lock(&mutex_);
          step_acks_.push_back(std::move(*message.mutable_step_ack()));
        }
        Wake();
        break;
      }
      case drc::v1::ServerToArm::kPing: {
        round_trip_s_ = message.ping().last_round_trip_s();
        {
          absl::MutexLock lock(&mutex_);
          pong_nonce_ = message.ping().nonce();
        }
        Wake();
        break;
      }
      case drc::v1::ServerToArm::BODY_NOT_SET:
        break;
    }
  }
  Wake();
}

void ServerLink::ApplyStepAcks() {
  std::vector<drc::v1::StepAck> acks;
  {
    absl::MutexLock lock(&mutex_);
    acks.swap(step_acks_);
  }
  for (const drc::v1::StepAck& ack : acks) {
    absl::Status status;
    {
      absl::MutexLock lock(spool_mutex_);
      status = spool_->Acknowledge(ack);
    }
    if (!status.ok()) {
      Log()->error("spool: {}", status.ToString());
      continue;
    }
    if (ack.rejected_size() > 0) {
      const drc::v1::RejectedStep& first = ack.rejected(0);
      Log()->warn(
          "the server rejected {} step(s) for good (first {}/{}: {}); moved to the spool's "
          "quarantine, not sent again (drc-arm --list-quarantine --spool PATH lists them)",
          ack.rejected_size(), first.episode_id(), first.step_index(), first.reason());
    }
    for (const drc::v1::RejectedEpisodeEvent& event : ack.rejected_episode_events()) {
      Log()->warn(
          "the server rejected the {} of episode {} for good ({}); moved to the spool's "
          "quarantine, not sent again",
          event.start() ? "start" : "end", event.episode_id(), event.reason());
    }
  }
}

std::string ServerLink::RunConnection() {
  grpc::ClientContext context;
  if (!config_.token.empty()) context.AddMetadata("authorization", "Bearer " + config_.token);
  {
    absl::MutexLock lock(&mutex_);
    if (stopping_) return "stopping";
    context_ = &context;
  }
  auto stream = stub_->Connect(&context);
  drc::v1::ArmToServer hello;
  {
    absl::MutexLock lock(&mutex_);
    *hello.mutable_hello() = hello_;
  }
  last_receive_ns_ = NowNs();
  std::atomic<bool> reader_done{false};
  std::thread reader;
  std::string why;
  if (stream->Write(hello)) {
    reader = std::thread([&] {
      Reader(stream.get());
      reader_done = true;
    });
    int64_t sent_after = 0;
    const int64_t dead_after_ns = static_cast<int64_t>(config_.dead_after_s * 1e9);
    drc::v1::ArmToServer out;
    uint64_t batch_seq = 0;
    while (!stopping_ && !reader_done) {
      if (NowNs() - last_receive_ns_.load() > dead_after_ns) {
        why = "no message from the server for " + std::to_string(config_.dead_after_s) + " s";
        break;
      }
      std::optional<uint64_t> pong;
      std::optional<drc::v1::PolicyAck> ack;
      std::optional<drc::v1::Telemetry> telemetry;
      {
        absl::MutexLock lock(&mutex_);
        pong.swap(pong_nonce_);
        if (connected_) ack.swap(policy_ack_);  // kept until a connection can carry it
        telemetry.swap(telemetry_);
        woken_ = false;
      }
      bool ok = true;
      if (pong) {
        out.mutable_pong()->set_nonce(*pong);
        ok = ok && stream->Write(out);
      }
      if (ack && connected_) {
        *out.mutable_policy_ack() = std::move(*ack);
        ok = ok && stream->Write(out);
      }
      if (telemetry && connected_) {
        *out.mutable_telemetry() = std::move(*telemetry);
        ok = ok && stream->Write(out);
      }
      ApplyStepAcks();
      // Upload the spool in order; an episode event flushes the steps before it.
      std::vector<SpooledItem> items;
      if (connected_) {
        absl::MutexLock lock(spool_mutex_);
        absl::StatusOr<std::vector<SpooledItem>> read =
            spool_->ReadAfter(sent_after, config_.max_batch);
        if (!read.ok()) {
          why = read.status().ToString();
          break;
        }
        items = std::move(*read);
      }
      drc::v1::StepBatch* batch = nullptr;
      size_t batch_bytes = 0;
      auto flush = [&] {
        if (batch == nullptr) return;
        batch->set_batch_seq(++batch_seq);
        ok = ok && stream->Write(out);
        batch = nullptr;
        batch_bytes = 0;
      };
      for (SpooledItem& item : items) {
        if (item.is_step) {
          // Batches stay under the server's receive limit whatever the frames weigh.
          const size_t step_bytes = item.step.ByteSizeLong();
          if (batch != nullptr && batch_bytes + step_bytes > limits::kMaxArmBatchBytes) flush();
          if (batch == nullptr) {
            batch = out.mutable_steps();
            batch->Clear();
          }
          batch_bytes += step_bytes;
          *batch->add_steps() = std::move(item.step);
        } else {
          flush();
          *out.mutable_episode() = std::move(item.event);
          ok = ok && stream->Write(out);
        }
        sent_after = item.sequence;
      }
      flush();
      if (!ok) {
        why = "the stream closed while writing";
        break;
      }
      if (items.empty()) {
        absl::MutexLock lock(&mutex_);
        const absl::Time deadline = absl::Now() + absl::Milliseconds(20);
        while (!woken_) {
          if (wake_.WaitWithDeadline(&mutex_, deadline)) break;  // timed out
        }
      }
    }
  } else {
    why = "the stream closed before the hello";
  }
  // End the call ourselves only while the server has not: cancelling a call the server already
  // closed turned its status (e.g. UNAUTHENTICATED: unknown token) into CANCELLED, and the arm
  // said nothing about why it could not log in (issue 18).
  if (reader.joinable() && !reader_done) context.TryCancel();
  if (reader.joinable()) reader.join();
  ApplyStepAcks();  // what arrived last is not re-sent by the next connection
  const grpc::Status status = stream->Finish();
  {
    absl::MutexLock lock(&mutex_);
    context_ = nullptr;
  }
  if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
    why = absl::StrCat("server said ",
                       absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code())),
                       ": ", status.error_message());
    if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
      absl::StrAppend(&why,
                      " (drc-arm --token or --token-file: a token the server's tokens file "
                      "lists with the arm role)");
    }
  }
  return why.empty() ? "stream ended" : why;
}

}  // namespace drc::arm
