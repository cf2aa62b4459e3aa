// Sim step, render and perception time per frame (Google Benchmark).
//   build-sim/bench/arm_agent/sim_bench

#include <benchmark/benchmark.h>

#include "arm_agent/perception/features.h"
#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/renderer.h"
#include "arm_agent/sim/sim_world.h"

namespace drc::arm::sim {
namespace {

SimWorld MakeWorld(Task task) {
  SimWorld world(task);
  EpisodeSetup setup;
  setup.seed = 5;
  setup.time_limit_s = 1e9;
  (void)world.Reset(setup);
  return world;
}

void BM_SimStep(benchmark::State& state) {
  const Task task = state.range(0) == 0 ? Task::kHarvest : Task::kWipe;
  SimWorld world = MakeWorld(task);
  core::GripperAction target;
  target.pose.translation_m = Eigen::Vector3d(0.02, 0.33, 0.3);
  double sign = 1.0;
  for (auto _ : state) {
    target.pose.translation_m.z() += sign * 0.002;
    if (std::abs(target.pose.translation_m.z() - 0.3) > 0.05) sign = -sign;
    world.Step(target, 0.1);  // one 0.1 s control period = 20 internal steps
    benchmark::DoNotOptimize(world.actual_pose());
  }
  state.SetLabel(std::string(TaskName(task)) + ", per 0.1 s control period");
}
BENCHMARK(BM_SimStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_RenderCameras(benchmark::State& state) {
  const Task task = state.range(0) == 0 ? Task::kHarvest : Task::kWipe;
  SimWorld world = MakeWorld(task);
  uint64_t frame = 0;
  for (auto _ : state) {
    CameraImages images = RenderCameras(world, frame++);
    benchmark::DoNotOptimize(images.top.data);
  }
  state.SetLabel(std::string(TaskName(task)) + ", top + wrist (with mirrors) + noise");
}
BENCHMARK(BM_RenderCameras)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_ExtractFeatures(benchmark::State& state) {
  const Task task = state.range(0) == 0 ? Task::kHarvest : Task::kWipe;
  SimWorld world = MakeWorld(task);
  const CameraImages images = RenderCameras(world, 0);
  perception::PerceptionConfig config;
  config.mirrors = SimMirrors();
  for (auto _ : state) {
    auto features = perception::ExtractFeatures(images, config);
    benchmark::DoNotOptimize(features);
  }
  state.SetLabel(std::string(TaskName(task)) + ", both cameras");
}
BENCHMARK(BM_ExtractFeatures)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace drc::arm::sim

BENCHMARK_MAIN();
