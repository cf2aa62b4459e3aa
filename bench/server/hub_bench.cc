// hub_bench: what an operator input costs inside drc-server's Hub, and what it waits behind.
//
// Every routed input takes the hub's registry lock, and so do the ticker's 20 Hz view (every
// arm's state, for every console) and every arm's telemetry. With N arms connected (fake links
// that drop what they are sent; the store is in memory), this measures:
//   BM_Tick             one view tick (pings, dead links, the view for one console).
//   BM_Telemetry        storing one arm's telemetry.
//   BM_RouteInput       one input routed to the console's arm, alone; counter: heap blocks
//                       the hub allocates per input (the arm link's queue is measured by
//                       server/outgoing_queue_test: none either).
//   BM_RouteInputBesideTicks  the same while another thread ticks views as fast as it can
//                       (the worst case of a 20 Hz ticker), inputs 0-100 us apart at random;
//                       counters: p50, p99, p99.9 and the largest input latency in
//                       microseconds (what a tick's hold of the lock adds to an input).
//
//   build/bench/server/hub_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/allocation_counter.h"
#include "common/lock_checks.h"
#include "common/log.h"
#include "server/hub.h"
#include "storage/writer.h"

namespace {

using drc::server::ArmPeer;
using drc::server::ConsolePeer;
using drc::server::Hub;
namespace v1 = drc::v1;

class DroppingArmPeer : public ArmPeer {
 public:
  bool Send(v1::ServerToArm, bool) override { return true; }
  bool SendInput(const v1::OperatorInput&, int64_t) override { return true; }
  void Close(const grpc::Status&) override {}
  int64_t last_receive_ns() const override { return now_ns->load(); }
  size_t QueuedMessages() override { return 0; }
  std::atomic<int64_t>* now_ns = nullptr;
};

class DroppingConsolePeer : public ConsolePeer {
 public:
  void SendView(v1::ArmsView) override {}
  void Close(const grpc::Status&) override {}
};

// A sim arm's telemetry as drc-arm sends it (no camera frames).
v1::Telemetry ArmTelemetry(int arm, uint64_t step) {
  v1::Telemetry t;
  t.set_mode(v1::ARM_MODE_AUTONOMOUS);
  t.set_method(v1::CORRECTION_METHOD_DRC);
  t.mutable_pose()->set_x_m(0.01 * arm);
  t.mutable_pose()->set_y_m(0.2);
  t.mutable_pose()->set_z_m(0.3 + 1e-4 * static_cast<double>(step % 100));
  t.mutable_pose()->set_qw(1.0);
  t.set_gripper_opening(0.5);
  t.mutable_policy_action()->mutable_pose()->set_qw(1.0);
  t.mutable_executed_action()->mutable_pose()->set_qw(1.0);
  t.set_episode_id(absl::StrCat("harvest-", arm, "-0123456789abcdef-", step / 600));
  t.set_policy_version("v3");
  t.mutable_link()->set_round_trip_s(0.0004);
  t.mutable_ground_truth()->set_phase("approach");
  t.mutable_ground_truth()->set_task_error_m(0.02);
  t.mutable_ground_truth()->set_progress(0.3);
  t.mutable_ground_truth()->mutable_desired_pose()->set_qw(1.0);
  t.set_arm_time_s(0.1 * static_cast<double>(step));
  t.mutable_parameters()->set_decay_rate(0.05);
  return t;
}

// A hub with `arms` connected arms (each with telemetry) and one console driving arm 0.
struct Fleet {
  explicit Fleet(int arms) {
    drc::storage::StoreOptions store;
    store.path = ":memory:";
    writer = std::move(drc::storage::Writer::Open(store).value());
    hub = std::make_unique<Hub>(drc::server::HubOptions{}, writer.get(), nullptr,
                                [this] { return now_ns.load(); });
    for (int a = 0; a < arms; ++a) {
      v1::ArmHello hello;
      hello.set_arm_id(absl::StrCat("arm-", a));
      hello.set_backend("sim");
      hello.set_task("harvest");
      auto link = std::make_shared<DroppingArmPeer>();
      link->now_ns = &now_ns;
      if (!hub->ConnectArm(hello, link).ok()) std::abort();
      hub->OnTelemetry(hello.arm_id(), ArmTelemetry(a, 1));
      links.push_back(std::move(link));
    }
    console = hub->ConnectConsole("desk", "operator", false, true, {},
                                  std::make_shared<DroppingConsolePeer>())
                  .value();
    input.set_arm_id("arm-0");
    input.set_pedal(true);
    input.mutable_handle_displacement()->set_dx_m(0.001);
  }
  ~Fleet() { hub->CloseAll(grpc::Status::CANCELLED); }

  v1::OperatorInput NextInput() {
    input.set_input_seq(++sequence);
    return input;
  }

  std::atomic<int64_t> now_ns{1'000'000'000};
  std::unique_ptr<drc::storage::Writer> writer;
  std::unique_ptr<Hub> hub;
  std::vector<std::shared_ptr<DroppingArmPeer>> links;
  uint64_t console = 0;
  v1::OperatorInput input;
  uint64_t sequence = 0;
};

void BM_Tick(benchmark::State& state) {
  Fleet fleet(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    fleet.now_ns += 50'000'000;  // a view every tick
    fleet.hub->Tick();
  }
  state.SetLabel(absl::StrCat(state.range(0), " arms"));
}
BENCHMARK(BM_Tick)->Arg(8)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_Telemetry(benchmark::State& state) {
  Fleet fleet(static_cast<int>(state.range(0)));
  uint64_t step = 2;
  for (auto _ : state) {
    fleet.hub->OnTelemetry("arm-1", ArmTelemetry(1, step++));
  }
}
BENCHMARK(BM_Telemetry)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_RouteInput(benchmark::State& state) {
  Fleet fleet(static_cast<int>(state.range(0)));
  fleet.hub->RouteInput(fleet.console, fleet.NextInput(), 0);  // takes control
  int64_t counted = 0, inputs = 0;
  for (auto _ : state) {
    const v1::OperatorInput input = fleet.NextInput();
    std::string notice;
    {
      drc::common::ScopedAllocationCounter allocations;
      notice = fleet.hub->RouteInput(fleet.console, input, 0);
      counted += allocations.count();
    }
    ++inputs;
    if (!notice.empty()) state.SkipWithError(notice.c_str());
  }
  state.counters["allocations_per_input"] =
      static_cast<double>(counted) / static_cast<double>(std::max<int64_t>(1, inputs));
}
BENCHMARK(BM_RouteInput)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_RouteInputBesideTicks(benchmark::State& state) {
  Fleet fleet(static_cast<int>(state.range(0)));
  fleet.hub->RouteInput(fleet.console, fleet.NextInput(), 0);
  std::atomic<bool> stop{false};
  std::thread ticker([&] {
    while (!stop.load()) {
      fleet.now_ns += 50'000'000;
      fleet.hub->Tick();
    }
  });
  std::vector<double> latencies_us;
  std::mt19937 random(1);
  std::uniform_int_distribution<int> gap_us(0, 100);
  for (auto _ : state) {
    // Inputs at times unrelated to the ticker's, as an operator's are: each waits as often as
    // the lock is held, not once per tick.
    state.PauseTiming();
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(gap_us(random));
    while (std::chrono::steady_clock::now() < until) {
    }
    state.ResumeTiming();
    v1::OperatorInput input = fleet.NextInput();
    const auto start = std::chrono::steady_clock::now();
    fleet.hub->RouteInput(fleet.console, input, 0);
    latencies_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
  }
  stop = true;
  ticker.join();
  std::sort(latencies_us.begin(), latencies_us.end());
  auto at = [&](double q) {
    return latencies_us.empty() ? 0.0
                                : latencies_us[static_cast<size_t>(q * (latencies_us.size() - 1))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["p999_us"] = at(0.999);
  state.counters["max_us"] = latencies_us.empty() ? 0.0 : latencies_us.back();
}
BENCHMARK(BM_RouteInputBesideTicks)->Arg(64)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  drc::common::ComponentLogger("server")->set_level(spdlog::level::warn);  // not a line per arm
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
