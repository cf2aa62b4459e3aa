// Control-loop period jitter of drc-arm's agent at 100 Hz (period 0.01 s, time scale 1): the
// wall-clock time between consecutive loop iterations, measured through
// AgentConfig::on_loop_iteration, with the real agent (inference and recorder threads, SQLite
// spool, server link) around two backends:
//   null  a backend that renders nothing (blank frames, perfect tracking) and a policy that holds
//         its pose: the loop's own overhead;
//   sim   the simulated harvest arm with both cameras rendered and perception, driven by the
//         scripted controller: what an experiment's arm does each step.
// No server listens (the link retries in the background; the arm is set to continue on link
// loss), so the figures are the loop's alone. Prints p50/p99/p99.9/max.
//
//   build-armtest/bench/arm_agent/loop_jitter [--iterations N] [--backend null|sim|both]

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "arm_agent/agent.h"
#include "arm_agent/perception/features.h"
#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/scripted_policy.h"
#include "arm_agent/sim/sim_backend.h"

namespace drc::arm {
namespace {

constexpr double kPeriodS = 0.01;

// Renders nothing and tracks perfectly: Capture hands out the same blank frames every time.
class NullBackend : public ArmBackend {
 public:
  NullBackend()
      : top_(sim::kImageHeight, sim::kImageWidth, CV_8UC3, cv::Scalar::all(0)),
        wrist_(sim::kImageHeight, sim::kImageWidth, CV_8UC3, cv::Scalar::all(0)) {}

  std::string name() const override { return "null"; }
  std::vector<std::string> capabilities() const override { return {}; }
  absl::Status Configure() override { return absl::OkStatus(); }
  absl::Status Activate() override { return absl::OkStatus(); }
  absl::Status Deactivate() override { return absl::OkStatus(); }
  absl::Status Shutdown() override { return absl::OkStatus(); }
  absl::Status StartEpisode(const EpisodeSetup&) override {
    state_ = BackendState{};
    state_.measured_pose.translation_m = Eigen::Vector3d(0.0, 0.2, 0.3);
    return absl::OkStatus();
  }
  absl::StatusOr<BackendState> Read() override { return state_; }
  absl::Status Write(const core::GripperAction& target, double period_s) override {
    state_.measured_pose = target.pose;
    state_.gripper_opening = target.gripper_opening;
    state_.stamp_ns += static_cast<int64_t>(period_s * 1e9);
    return absl::OkStatus();
  }
  absl::StatusOr<CameraImages> Capture() override {
    CameraImages images;
    images.stamp_ns = state_.stamp_ns;
    images.top = top_;
    images.wrist = wrist_;
    return images;
  }
  std::optional<TaskStatus> Task() const override { return std::nullopt; }

 private:
  BackendState state_;
  cv::Mat top_;
  cv::Mat wrist_;
};

// Holds the observed pose for a whole chunk.
class HoldPolicy : public policy::Policy {
 public:
  HoldPolicy() {
    spec_.model = "hold";
    spec_.image_feature_count = perception::kFeatureCount;
  }
  const policy::PolicySpec& spec() const override { return spec_; }
  const std::string& version() const override { return version_; }
  std::unique_ptr<policy::PolicyEpisodeState> NewEpisode(uint64_t) const override {
    return std::make_unique<policy::PolicyEpisodeState>();
  }
  absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                          policy::PolicyEpisodeState&) const override {
    core::ActionChunk chunk;
    chunk.length = spec_.prediction_horizon;
    for (int i = 0; i < chunk.length; ++i) {
      chunk.actions[i].pose = observation.gripper_pose;
      chunk.actions[i].gripper_opening = observation.gripper_opening;
    }
    return chunk;
  }

 private:
  policy::PolicySpec spec_;
  std::string version_ = "hold";
};

struct Samples {
  std::vector<int64_t> woke_ns;
  std::vector<int64_t> done_ns;
  std::atomic<size_t> count{0};
  std::atomic<ArmAgent*> agent{nullptr};
};

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t index =
      std::min(values.size() - 1, static_cast<size_t>(p / 100.0 * (values.size() - 1) + 0.5));
  return values[index];
}

void PrintRow(const char* what, const std::vector<double>& values_ms) {
  std::printf("  %-34s p50 %7.3f  p99 %7.3f  p99.9 %7.3f  max %7.3f ms\n", what,
              Percentile(values_ms, 50), Percentile(values_ms, 99), Percentile(values_ms, 99.9),
              values_ms.empty() ? 0.0 : *std::max_element(values_ms.begin(), values_ms.end()));
}

int RunOne(const std::string& which, size_t iterations, size_t warmup) {
  auto samples = std::make_shared<Samples>();
  const size_t total = iterations + warmup + 1;
  samples->woke_ns.resize(total);
  samples->done_ns.resize(total);

  AgentConfig config;
  config.arm_id = "bench-arm";
  config.task = "harvest";
  config.object = "raspberry";
  config.time_scale = 1.0;
  config.controller.period_s = kPeriodS;
  config.controller.limits.workspace_min_m = Eigen::Vector3d(-0.40, -0.10, 0.05);
  config.controller.limits.workspace_max_m = Eigen::Vector3d(0.40, 0.40, 0.60);
  config.telemetry_frames_hz = 0.0;
  config.hold_on_link_loss = false;
  config.episodes = 1000000;  // back to back until stopped
  config.time_limit_s = 1e6;
  config.on_loop_iteration = [samples, total](int64_t woke_ns, int64_t done_ns) {
    const size_t i = samples->count.load(std::memory_order_relaxed);
    if (i >= total) return;
    samples->woke_ns[i] = woke_ns;
    samples->done_ns[i] = done_ns;
    samples->count.store(i + 1, std::memory_order_release);
    if (i + 1 == total) {
      if (ArmAgent* agent = samples->agent.load()) agent->RequestStop();
    }
  };

  std::unique_ptr<ArmBackend> backend;
  ObservationBuilder build;
  std::shared_ptr<const policy::Policy> policy;
  if (which == "null") {
    backend = std::make_unique<NullBackend>();
    build = [](const CameraImages&,
               const BackendState& state) -> absl::StatusOr<core::Observation> {
      core::Observation observation;
      observation.feature_count = perception::kFeatureCount;
      observation.gripper_pose = state.measured_pose;
      observation.gripper_opening = state.gripper_opening;
      return observation;
    };
    policy = std::make_shared<HoldPolicy>();
  } else {
    sim::SimBackendConfig sim_config;
    sim_config.task = sim::Task::kHarvest;
    backend = std::make_unique<sim::SimBackend>(sim_config);
    perception::PerceptionConfig perception_config;
    perception_config.mirrors = sim::SimMirrors();
    build = [perception_config](const CameraImages& images, const BackendState& state) {
      return perception::BuildObservation(images, state, perception_config);
    };
    sim::ScriptedPolicyConfig scripted;
    scripted.task = sim::Task::kHarvest;
    scripted.period_s = kPeriodS;
    scripted.mirrors = sim::SimMirrors();
    policy = std::make_shared<sim::ScriptedPolicy>(scripted);
  }

  const std::string spool_path =
      "/tmp/drc_loop_jitter_" + which + "_" + std::to_string(::getpid()) + ".spool";
  absl::StatusOr<std::unique_ptr<Spool>> spool = Spool::Open(spool_path);
  if (!spool.ok()) {
    std::fprintf(stderr, "%s\n", spool.status().ToString().c_str());
    return 1;
  }
  LinkConfig link;
  // Nothing listens there: the link keeps retrying in the background.
  link.server_address = "127.0.0.1:1";
  auto agent =
      std::make_unique<ArmAgent>(config, std::move(backend), std::move(build), std::move(policy),
                                 nullptr, std::move(*spool), link, nullptr);
  samples->agent = agent.get();
  absl::StatusOr<AgentSummary> summary = agent->Run();
  samples->agent = nullptr;
  agent.reset();  // closes the spool before its files go
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::remove((spool_path + suffix).c_str());
  }
  if (!summary.ok()) {
    std::fprintf(stderr, "%s\n", summary.status().ToString().c_str());
    return 1;
  }

  const size_t n = samples->count.load(std::memory_order_acquire);
  std::vector<double> interval_ms;
  std::vector<double> jitter_ms;
  std::vector<double> work_ms;
  size_t overruns = 0;
  for (size_t i = warmup + 1; i < n; ++i) {
    const double interval = (samples->woke_ns[i] - samples->woke_ns[i - 1]) * 1e-6;
    interval_ms.push_back(interval);
    jitter_ms.push_back(std::abs(interval - kPeriodS * 1e3));
    work_ms.push_back((samples->done_ns[i] - samples->woke_ns[i]) * 1e-6);
    if (interval > 1.5 * kPeriodS * 1e3) ++overruns;
  }
  std::printf(
      "backend %s: %zu intervals at period %.1f ms (%zu warm-up iterations skipped), "
      "%lld steps, %d episodes finished\n",
      which.c_str(), interval_ms.size(), kPeriodS * 1e3, warmup,
      static_cast<long long>(summary->steps), summary->episodes_finished);
  PrintRow("interval between iterations", interval_ms);
  PrintRow("|interval - period| (jitter)", jitter_ms);
  PrintRow("work per iteration (wake to sleep)", work_ms);
  std::printf("  intervals over 1.5 periods: %zu (%.2f %%)\n", overruns,
              interval_ms.empty() ? 0.0 : 100.0 * overruns / interval_ms.size());
  return 0;
}

}  // namespace
}  // namespace drc::arm

int main(int argc, char** argv) {
  CLI::App app{"drc-arm control-loop jitter at 100 Hz"};
  size_t iterations = 2000;
  size_t warmup = 50;
  std::string backend = "both";
  app.add_option("--iterations", iterations, "loop intervals to measure per backend");
  app.add_option("--warmup", warmup, "iterations skipped at the start");
  app.add_option("--backend", backend, "null, sim or both")
      ->check(CLI::IsMember({"null", "sim", "both"}));
  CLI11_PARSE(app, argc, argv);
  std::ifstream loadavg("/proc/loadavg");
  std::string load;
  std::getline(loadavg, load);
  std::printf("load average at start: %s; %ld CPUs online\n", load.c_str(),
              sysconf(_SC_NPROCESSORS_ONLN));
  int rc = 0;
  if (backend == "null" || backend == "both") rc |= drc::arm::RunOne("null", iterations, warmup);
  if (backend == "sim" || backend == "both") rc |= drc::arm::RunOne("sim", iterations, warmup);
  return rc;
}
