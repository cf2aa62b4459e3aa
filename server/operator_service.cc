#include "server/operator_service.h"

#include <algorithm>
#include <memory>
#include <optional>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "server/convert.h"
#include "server/serial_write_reactor.h"

namespace drc::server {
namespace {

class ConsoleStream final : public SerialWriteReactor<v1::ConsoleToServer, v1::ArmsView>,
                            public ConsolePeer,
                            public std::enable_shared_from_this<ConsoleStream> {
 public:
  ConsoleStream(const ServiceDeps& deps, grpc::CallbackServerContext* context)
      : SerialWriteReactor("write to the console failed"), deps_(deps), context_(context) {}

  void Begin() {
    self_ = shared_from_this();
    absl::StatusOr<Caller> caller =
        deps_.tokens->Check(*context_, {Role::kOperator, Role::kViewer});
    if (!caller.ok()) {
      Close(ToGrpc(caller.status()));
      return;
    }
    caller_ = *caller;
    StartRead(&in_);
  }

  void SendView(v1::ArmsView view) override {
    {
      absl::MutexLock lock(&mu_);
      if (finishing_) return;
      // Views are built on several threads; one built earlier never overtakes a later one.
      if (view.sequence() != 0 && view.sequence() < last_sequence_) return;
      last_sequence_ = std::max(last_sequence_, view.sequence());
      pending_ = std::move(view);
    }
    Pump();
  }

  void Close(const grpc::Status& status) override { CloseWith(status); }

  void OnReadDone(bool ok) override {
    if (!ok) {
      Close(grpc::Status::OK);
      return;
    }
    int64_t received_ns = deps_.clock();
    if (deps_.metrics) deps_.metrics->CountConsoleIn();
    if (!Handle(received_ns)) return;
    StartRead(&in_);
  }

  void OnDone() override {
    if (console_id_ != 0) deps_.hub->DisconnectConsole(console_id_);
    std::shared_ptr<ConsoleStream> keep = std::move(self_);
  }

 private:
  // Returns false when the stream is closing (no further read).
  bool Handle(int64_t received_ns) {
    if (console_id_ == 0) {
      if (!in_.has_hello()) {
        Close(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                           "the first message on Operator.Operate must be an OperatorHello"));
        return false;
      }
      const v1::OperatorHello& hello = in_.hello();
      if (hello.console_name().size() > kMaxTextLength) {
        Close(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "console_name too long"));
        return false;
      }
      watch_only_ = hello.watch_only();
      if (caller_.role == Role::kViewer && !watch_only_) {
        Close(grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                           "a viewer token may only open a watch_only console"));
        return false;
      }
      if (hello.lockstep_arms_size() > 0 && watch_only_) {
        Close(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                           "a watch_only console cannot supervise lockstep arms"));
        return false;
      }
      if (hello.lockstep_arms_size() > 64) {
        Close(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "more than 64 lockstep_arms"));
        return false;
      }
      for (const std::string& arm : hello.lockstep_arms()) {
        if (absl::Status valid = ValidateArmId(arm); !valid.ok()) {
          Close(
              ToGrpc(absl::InvalidArgumentError(absl::StrCat("lockstep_arms: ", valid.message()))));
          return false;
        }
      }
      absl::StatusOr<uint64_t> id = deps_.hub->ConnectConsole(
          hello.console_name(), caller_.name, watch_only_, hello.want_frames(),
          {hello.lockstep_arms().begin(), hello.lockstep_arms().end()}, shared_from_this());
      if (!id.ok()) {
        Close(ToGrpc(id.status()));
        return false;
      }
      console_id_ = *id;
      SendView(deps_.hub->ViewFor(console_id_, ""));
      return true;
    }
    if (!in_.has_input()) {
      SendView(deps_.hub->ViewFor(console_id_, "unexpected message (a second hello?) ignored"));
      return true;
    }
    if (watch_only_) {
      Close(grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                         "this console is watch_only and may not send input"));
      return false;
    }
    absl::Status valid = ValidateOperatorInput(in_.input());
    if (!valid.ok()) {
      if (deps_.metrics) deps_.metrics->CountBadMessage();
      SendView(deps_.hub->ViewFor(
          console_id_, absl::StrCat("input dropped: INVALID_ARGUMENT: ", valid.message())));
      return true;
    }
    std::string notice = deps_.hub->RouteInput(console_id_, in_.input(), received_ns);
    if (!notice.empty()) SendView(deps_.hub->ViewFor(console_id_, notice));
    return true;
  }

  // --- SerialWriteReactor ------------------------------------------------------------------
  // Only the latest view waits: a console that reads slowly skips views, never lags behind.
  bool TakeNextLocked(v1::ArmsView& out, int64_t& /*stamp_ns*/) override
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (!pending_.has_value()) return false;
    out = std::move(*pending_);
    pending_.reset();
    return true;
  }
  void DropQueuedLocked() override ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { pending_.reset(); }
  void OnWritten() override {
    if (deps_.metrics) deps_.metrics->CountConsoleOut();
  }

  const ServiceDeps& deps_;
  grpc::CallbackServerContext* context_;
  std::shared_ptr<ConsoleStream> self_;
  Caller caller_;
  v1::ConsoleToServer in_;
  uint64_t console_id_ = 0;
  bool watch_only_ = false;

  // mu_ (SerialWriteReactor's) guards these too.
  std::optional<v1::ArmsView> pending_ ABSL_GUARDED_BY(mu_);
  uint64_t last_sequence_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

grpc::ServerBidiReactor<v1::ConsoleToServer, v1::ArmsView>* OperatorService::Operate(
    grpc::CallbackServerContext* context) {
  auto stream = std::make_shared<ConsoleStream>(deps_, context);
  stream->Begin();
  return stream.get();
}

grpc::ServerUnaryReactor* OperatorService::ListArms(grpc::CallbackServerContext* context,
                                                    const v1::ListArmsRequest*,
                                                    v1::ListArmsResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<Caller> caller =
      deps_.tokens->Check(*context, {Role::kOperator, Role::kViewer, Role::kArm, Role::kTrainer});
  if (!caller.ok()) {
    reactor->Finish(ToGrpc(caller.status()));
    return reactor;
  }
  for (v1::ArmState& s : deps_.hub->ListArms()) *response->add_arms() = std::move(s);
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerUnaryReactor* OperatorService::SetArmParameters(grpc::CallbackServerContext* context,
                                                            const v1::ArmParameters* request,
                                                            v1::ArmParameters* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<Caller> caller = deps_.tokens->Check(*context, {Role::kOperator});
  absl::Status status = caller.status();
  if (status.ok()) status = ValidateArmParameters(*request);
  if (status.ok()) {
    absl::StatusOr<v1::ArmParameters> set = deps_.hub->SetParameters(*request, caller->name);
    status = set.status();
    if (set.ok()) *response = *set;
  }
  reactor->Finish(ToGrpc(status));
  return reactor;
}

grpc::ServerUnaryReactor* OperatorService::CommandArm(grpc::CallbackServerContext* context,
                                                      const v1::CommandArmRequest* request,
                                                      v1::CommandArmResponse*) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<Caller> caller = deps_.tokens->Check(*context, {Role::kOperator});
  absl::Status status = caller.status();
  if (status.ok()) status = ValidateCommandArm(*request);
  if (status.ok()) status = deps_.hub->Command(*request, caller->name);
  reactor->Finish(ToGrpc(status));
  return reactor;
}

}  // namespace drc::server
