// One control step of the core, as the arm's loop runs it: operator sample in, chunk executor,
// watchdog, mode machine, correction law, limiter, accounting. Target: under 2 µs per step, so
// the core never limits a 1 kHz loop.
//
//   ./build/bench/core/core_bench --benchmark_repetitions=3

#include <benchmark/benchmark.h>

#include <cstdlib>

#include "core/arm_controller.h"

namespace drc::core {
namespace {

ActionChunk LineChunk(int64_t first_step) {
  ActionChunk chunk;
  chunk.first_step = first_step;
  chunk.length = 16;
  for (int i = 0; i < 16; ++i) {
    chunk.actions[i].pose.translation_m = Eigen::Vector3d(1e-4 * ((first_step + i) % 1000), 0, 0.2);
    chunk.actions[i].pose.rotation = ExpSO3(Eigen::Vector3d(0, 0, 1e-3 * i));
  }
  return chunk;
}

// state.range(0): 0 = autonomous only, 1 = DRC pedal held, 2 = DRC decaying, 3 = absolute held.
void BM_ControlStep(benchmark::State& state) {
  ControllerConfig config;
  config.period_s = 0.001;  // a 1 kHz loop
  config.stale_input_timeout_ns = int64_t{1} << 62;
  ArmController controller(config);
  if (!controller.StartEpisode(GripperAction{}, 0).ok()) std::abort();
  const int scenario = static_cast<int>(state.range(0));
  uint64_t seq = 0;
  auto send = [&](bool pedal, double dy) {
    OperatorSample sample;
    sample.input_seq = ++seq;
    sample.pedal = pedal;
    sample.handle_displacement = Offset{Eigen::Vector3d(0, dy, 0), Eigen::Vector3d(0, 0, dy)};
    sample.method = scenario == 3 ? CorrectionMethod::kAbsolute : CorrectionMethod::kDrc;
    controller.OnOperatorSample(sample, controller.step_index());
  };
  if (scenario == 2) {
    send(true, 0.02);
    controller.Step(0);
    send(false, 0.0);
  }
  for (auto _ : state) {
    const int64_t step = controller.step_index();
    if (scenario == 1 || scenario == 3) send(true, 1e-5 * (step % 1000));
    if (controller.chunks().WantsRequest()) {
      controller.chunks().MarkRequested();
      (void)controller.chunks().Offer(LineChunk(step));
    }
    ControlStep out = controller.Step(step);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControlStep)->Arg(0)->Arg(1)->Arg(2)->Arg(3);

}  // namespace
}  // namespace drc::core

BENCHMARK_MAIN();
