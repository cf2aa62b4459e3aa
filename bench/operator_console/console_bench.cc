// What drc-console adds to the operator's input path, device event -> message on the wire.
//
//   BM_EvdevEventToBytes   one SpaceMouse report (6 axis events + SYN) through EvdevMapper,
//                          InputEncoder and protobuf serialisation: the console's own CPU cost.
//   BM_KeyToBytes          the same for a key press from the keyboard source.
//   BM_ExpertTick          one SimExpert See + Act (the simulated operator's cost per tick).
//   BM_EventToServerRead   the whole path to a gRPC server in this process over loopback: the
//                          event is taken, encoded, written on an Operate stream, and the time
//                          stops when the server's callback reactor has read it (manual time;
//                          p50/p99 as counters). One event at a time, so no queueing is hidden.
// Run: build-console/bench/operator_console/console_bench
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <linux/input.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "drc/v1/operator.grpc.pb.h"
#include "operator_console/evdev_input.h"
#include "operator_console/input_encoder.h"
#include "operator_console/keyboard_input.h"
#include "operator_console/sim_expert.h"

namespace drc::console {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void FeedReport(EvdevMapper& mapper, int64_t now_ns, int value) {
  for (int code = REL_X; code <= REL_RZ; ++code) mapper.OnEvent(EV_REL, code, value, now_ns);
  mapper.OnEvent(EV_SYN, SYN_REPORT, 0, now_ns);
}

void BM_EvdevEventToBytes(benchmark::State& state) {
  EvdevMapper mapper{EvdevConfig()};
  InputEncoder encoder;
  mapper.OnEvent(EV_KEY, BTN_0, 1, 0);
  int64_t now_ns = 0;
  std::string bytes;
  for (auto _ : state) {
    now_ns += 2'000'000;
    FeedReport(mapper, now_ns, 120);
    for (const v1::OperatorInput& input :
         encoder.Encode("a1", mapper.State(now_ns), SendParams(), now_ns, false)) {
      input.SerializeToString(&bytes);
    }
    benchmark::DoNotOptimize(bytes);
  }
}
BENCHMARK(BM_EvdevEventToBytes);

void BM_KeyToBytes(benchmark::State& state) {
  KeyboardSource keys;
  keys.OnKey(' ');
  InputEncoder encoder;
  int64_t now_ns = 0;
  std::string bytes;
  for (auto _ : state) {
    now_ns += 3'000'000;
    keys.OnKey('w');
    for (const v1::OperatorInput& input :
         encoder.Encode("a1", *keys.Poll(now_ns), SendParams(), now_ns, false)) {
      input.SerializeToString(&bytes);
    }
    benchmark::DoNotOptimize(bytes);
  }
}
BENCHMARK(BM_KeyToBytes);

void BM_ExpertTick(benchmark::State& state) {
  const int arms = static_cast<int>(state.range(0));
  SimExpert expert(ExpertConfig(), v1::CORRECTION_METHOD_DRC, {});
  v1::ArmsView view;
  for (int i = 0; i < arms; ++i) {
    v1::ArmState* arm = view.add_arms();
    arm->set_arm_id("a" + std::to_string(i));
    arm->set_task("harvest");
    arm->set_connected(true);
    arm->set_needs_attention(i == 0 ? 0.9 : 0.1);
    arm->mutable_telemetry()->set_episode_id("e" + std::to_string(i));
    arm->mutable_telemetry()->mutable_pose()->set_qw(1.0);
    v1::SimGroundTruth* truth = arm->mutable_telemetry()->mutable_ground_truth();
    truth->set_phase("grasp");
    truth->set_failing(i == 0);
    truth->set_task_error_m(0.01);
    truth->mutable_desired_pose()->set_x_m(0.01);
    truth->mutable_desired_pose()->set_qw(1.0);
  }
  double t = 0.0;
  for (auto _ : state) {
    t += 0.02;
    expert.See(t, view);
    benchmark::DoNotOptimize(expert.Act(t));
  }
}
BENCHMARK(BM_ExpertTick)->Arg(1)->Arg(3)->Arg(10);

// An Operator service that notes when each input arrives.
class ReceivingOperator final : public v1::Operator::CallbackService {
 public:
  class Reactor final : public grpc::ServerBidiReactor<v1::ConsoleToServer, v1::ArmsView> {
   public:
    explicit Reactor(ReceivingOperator* owner) : owner_(owner) { StartRead(&in_); }
    void OnReadDone(bool ok) override {
      if (!ok) {
        Finish(grpc::Status::OK);
        return;
      }
      if (in_.has_input()) owner_->Received(in_.input().input_seq(), NowNs());
      StartRead(&in_);
    }
    void OnDone() override { delete this; }

   private:
    ReceivingOperator* owner_;
    v1::ConsoleToServer in_;
  };

  grpc::ServerBidiReactor<v1::ConsoleToServer, v1::ArmsView>* Operate(
      grpc::CallbackServerContext*) override {
    return new Reactor(this);
  }

  void Received(uint64_t seq, int64_t at_ns) {
    std::lock_guard<std::mutex> lock(mu_);
    last_seq_ = seq;
    last_at_ns_ = at_ns;
    cv_.notify_all();
  }

  int64_t WaitFor(uint64_t seq) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return last_seq_ >= seq; });
    return last_at_ns_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  uint64_t last_seq_ = 0;
  int64_t last_at_ns_ = 0;
};

void BM_EventToServerRead(benchmark::State& state) {
  ReceivingOperator service;
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  auto channel =
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());
  std::unique_ptr<v1::Operator::Stub> stub = v1::Operator::NewStub(channel);
  grpc::ClientContext context;
  auto stream = stub->Operate(&context);
  v1::ConsoleToServer hello;
  hello.mutable_hello()->set_console_name("bench");
  stream->Write(hello);

  EvdevMapper mapper{EvdevConfig()};
  InputEncoder encoder;
  mapper.OnEvent(EV_KEY, BTN_0, 1, NowNs());
  std::vector<double> latencies_us;
  int value = 100;
  for (auto _ : state) {
    const int64_t event_ns = NowNs();
    value = value == 100 ? 101 : 100;
    FeedReport(mapper, event_ns, value);
    uint64_t seq = 0;
    for (const v1::OperatorInput& input :
         encoder.Encode("a1", mapper.State(event_ns), SendParams(), event_ns, true)) {
      v1::ConsoleToServer message;
      *message.mutable_input() = input;
      stream->Write(message);
      seq = input.input_seq();
    }
    const int64_t read_ns = service.WaitFor(seq);
    const double seconds = (read_ns - event_ns) * 1e-9;
    latencies_us.push_back(seconds * 1e6);
    state.SetIterationTime(seconds);
  }
  stream->WritesDone();
  context.TryCancel();
  stream->Finish();
  server->Shutdown();
  std::sort(latencies_us.begin(), latencies_us.end());
  if (!latencies_us.empty()) {
    state.counters["p50_us"] = latencies_us[latencies_us.size() / 2];
    state.counters["p99_us"] = latencies_us[latencies_us.size() * 99 / 100];
  }
}
BENCHMARK(BM_EventToServerRead)->UseManualTime()->Iterations(5000);

}  // namespace
}  // namespace drc::console

BENCHMARK_MAIN();
