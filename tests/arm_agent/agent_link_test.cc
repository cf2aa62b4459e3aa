// drc-arm's agent (the real control loop, sim backend, perception, scripted policy and SQLite
// spool) against a fake in-process ArmLink server on 127.0.0.1: corrections sent by the server
// shift the executed targets and decay by the DRC law; a server that disappears mid-episode and
// comes back loses no step and stores none twice; bad operator messages are rejected and counted;
// a policy push with a wrong checksum is refused. Each test is bounded (its waits time out).

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "arm_agent/agent.h"
#include "arm_agent/perception/features.h"
#include "arm_agent/sim/camera_model.h"
#include "arm_agent/sim/scripted_policy.h"
#include "arm_agent/sim/sim_backend.h"
#include "common/sha256.h"
#include "core/pose.h"
#include "policy_service/artifact.h"
#include "proto/convert.h"
#include "proto/limits.h"
#include "tests/arm_agent/fake_arm_link_server.h"

namespace drc::arm {
namespace {

using drc::testing::ArmLinkRecord;
using drc::testing::FakeArmLinkOptions;
using drc::testing::FakeArmLinkServer;

constexpr char kArmId[] = "arm-under-test";
constexpr double kPeriodS = 0.1;
// Simulated time runs this much faster than the wall clock: a step every 10 ms.
constexpr double kTimeScale = 10.0;
constexpr double kDecayRate = 0.1;

void SleepS(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

std::string TempSpoolPath(const std::string& name) {
  return ::testing::TempDir() + "/drc_agent_link_test_" + name + "_" + std::to_string(::getpid()) +
         ".spool";
}

void RemoveSpool(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::remove((path + suffix).c_str());
  }
}

FakeArmLinkOptions ServerOptions() {
  FakeArmLinkOptions options;
  options.ping_period_s = 0.15;
  options.parameters.set_arm_id(kArmId);
  options.parameters.set_method(drc::v1::CORRECTION_METHOD_DRC);
  options.parameters.set_decay_rate(kDecayRate);
  options.parameters.set_motion_scale(1.0);
  return options;
}

core::ControllerConfig ControllerConfig() {
  core::ControllerConfig controller;
  controller.period_s = kPeriodS;
  controller.initial_params.method = core::CorrectionMethod::kDrc;
  controller.initial_params.decay_rate = kDecayRate;
  // The sim's reachable box, as drc-arm sets it for the sim backend.
  controller.limits.workspace_min_m = Eigen::Vector3d(-0.40, -0.10, 0.05);
  controller.limits.workspace_max_m = Eigen::Vector3d(0.40, 0.40, 0.60);
  return controller;
}

std::shared_ptr<const policy::Policy> ScriptedHarvest() {
  sim::ScriptedPolicyConfig scripted;
  scripted.task = sim::Task::kHarvest;
  scripted.period_s = kPeriodS;
  scripted.mirrors = sim::SimMirrors();
  return std::make_shared<sim::ScriptedPolicy>(scripted);
}

// The scripted controller under another version name: a policy the test's loader can "load".
class RenamedPolicy : public policy::Policy {
 public:
  RenamedPolicy(std::shared_ptr<const policy::Policy> inner, std::string version)
      : inner_(std::move(inner)), version_(std::move(version)) {}
  const policy::PolicySpec& spec() const override { return inner_->spec(); }
  const std::string& version() const override { return version_; }
  std::unique_ptr<policy::PolicyEpisodeState> NewEpisode(uint64_t seed) const override {
    return inner_->NewEpisode(seed);
  }
  absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                          policy::PolicyEpisodeState& state) const override {
    return inner_->Infer(observation, state);
  }

 private:
  std::shared_ptr<const policy::Policy> inner_;
  std::string version_;
};

// The scripted controller, keeping every pose it was shown.
class PoseRecordingPolicy : public policy::Policy {
 public:
  explicit PoseRecordingPolicy(std::shared_ptr<const policy::Policy> inner)
      : inner_(std::move(inner)) {}
  const policy::PolicySpec& spec() const override { return inner_->spec(); }
  const std::string& version() const override { return inner_->version(); }
  std::unique_ptr<policy::PolicyEpisodeState> NewEpisode(uint64_t seed) const override {
    return inner_->NewEpisode(seed);
  }
  absl::StatusOr<core::ActionChunk> Infer(const core::Observation& observation,
                                          policy::PolicyEpisodeState& state) const override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seen_.push_back(observation.gripper_pose.translation_m);
    }
    return inner_->Infer(observation, state);
  }
  std::vector<Eigen::Vector3d> seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

 private:
  std::shared_ptr<const policy::Policy> inner_;
  mutable std::mutex mutex_;
  mutable std::vector<Eigen::Vector3d> seen_;
};

// A real ArmAgent on its own thread.
class RunningArm {
 public:
  RunningArm(const std::string& server_address, const std::string& spool_path,
             PolicyLoader loader = nullptr, PolicyPose policy_pose = PolicyPose::kMeasured,
             std::shared_ptr<const policy::Policy> policy = ScriptedHarvest())
      : spool_path_(spool_path) {
    AgentConfig config;
    config.arm_id = kArmId;
    config.task = "harvest";
    config.object = "raspberry";
    config.time_scale = kTimeScale;
    config.controller = ControllerConfig();
    config.policy_pose = policy_pose;
    config.telemetry_hz = 20.0;
    config.telemetry_frames_hz = 0.0;
    config.hold_on_link_loss = true;
    config.episodes = 0;  // the fake server starts episodes

    sim::SimBackendConfig sim_config;
    sim_config.task = sim::Task::kHarvest;
    perception::PerceptionConfig perception_config;
    perception_config.mirrors = sim::SimMirrors();
    ObservationBuilder build = [perception_config](const CameraImages& images,
                                                   const BackendState& state) {
      return perception::BuildObservation(images, state, perception_config);
    };
    RemoveSpool(spool_path_);
    absl::StatusOr<std::unique_ptr<Spool>> spool = Spool::Open(spool_path_);
    EXPECT_TRUE(spool.ok()) << spool.status();
    LinkConfig link;
    link.server_address = server_address;
    link.token = "test-token";
    agent_ = std::make_unique<ArmAgent>(config, std::make_unique<sim::SimBackend>(sim_config),
                                        std::move(build), std::move(policy), std::move(loader),
                                        std::move(*spool), link, nullptr);
    thread_ = std::thread([this] {
      summary_ = agent_->Run();
      finished_ = true;
    });
  }

  ~RunningArm() {
    Stop();
    agent_.reset();  // closes the spool before its files go
    RemoveSpool(spool_path_);
  }

  void Stop() {
    if (!thread_.joinable()) return;
    agent_->RequestStop();
    thread_.join();
    EXPECT_TRUE(summary_.ok()) << summary_.status();
  }

  bool finished() const { return finished_; }

 private:
  std::string spool_path_;
  std::unique_ptr<ArmAgent> agent_;
  std::thread thread_;
  absl::StatusOr<AgentSummary> summary_ = absl::UnknownError("not run");
  std::atomic<bool> finished_{false};
};

drc::v1::ServerToArm StartEpisodeCommand(uint64_t seed, double time_limit_s) {
  drc::v1::ServerToArm message;
  drc::v1::EpisodeCommand* command = message.mutable_episode();
  command->set_command(drc::v1::EpisodeCommand::COMMAND_START);
  command->set_seed(seed);
  command->set_method(drc::v1::CORRECTION_METHOD_DRC);
  command->set_decay_rate(kDecayRate);
  command->set_time_limit_s(time_limit_s);
  command->set_dataset_tag(drc::v1::DATASET_TAG_CORRECTED);
  command->set_label("agent_link_test");
  return message;
}

// Steps of the latest episode stored so far.
size_t LatestEpisodeSteps(const ArmLinkRecord& record) {
  if (record.latest_episode_id.empty()) return 0;
  return record.EpisodeSteps(record.latest_episode_id).size();
}

// Connects an arm, starts an episode and waits until `steps` of it are stored.
class AgentLinkTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.Start().ok()); }

  void StartArm(const std::string& name, PolicyLoader loader = nullptr,
                PolicyPose policy_pose = PolicyPose::kMeasured,
                std::shared_ptr<const policy::Policy> policy = ScriptedHarvest()) {
    arm_ = std::make_unique<RunningArm>(server_.address(), TempSpoolPath(name), std::move(loader),
                                        policy_pose, std::move(policy));
    ASSERT_TRUE(server_.WaitFor([](const ArmLinkRecord& r) { return !r.hellos.empty(); }, 10.0))
        << "the arm never said hello";
  }

  std::string StartEpisode(uint64_t seed, double time_limit_s, size_t wait_for_steps) {
    EXPECT_TRUE(server_.Send(StartEpisodeCommand(seed, time_limit_s)));
    EXPECT_TRUE(server_.WaitFor(
        [&](const ArmLinkRecord& r) { return LatestEpisodeSteps(r) >= wait_for_steps; }, 10.0))
        << "the episode did not reach " << wait_for_steps << " stored steps";
    return server_.Read([](const ArmLinkRecord& r) { return r.latest_episode_id; });
  }

  void TearDown() override {
    arm_.reset();
    server_.Stop();
  }

  FakeArmLinkServer server_{ServerOptions()};
  std::unique_ptr<RunningArm> arm_;
};

drc::v1::OperatorInput Sample(bool pedal, const Eigen::Vector3d& translation_m,
                              const Eigen::Vector3d& rotation_rad) {
  drc::v1::OperatorInput input;
  input.set_arm_id(kArmId);
  input.set_stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count());
  input.set_pedal(pedal);
  input.mutable_handle_displacement()->set_dx_m(translation_m.x());
  input.mutable_handle_displacement()->set_dy_m(translation_m.y());
  input.mutable_handle_displacement()->set_dz_m(translation_m.z());
  input.mutable_handle_displacement()->set_rx_rad(rotation_rad.x());
  input.mutable_handle_displacement()->set_ry_rad(rotation_rad.y());
  input.mutable_handle_displacement()->set_rz_rad(rotation_rad.z());
  input.set_operator_id("test-operator");
  return input;
}

TEST_F(AgentLinkTest, IdleArmReportsTelemetryBeforeItsFirstEpisode) {
  // Regression: before its first episode the sim has no scene to read, and the idle loop used
  // to give up on the whole idle output (logging an error every period), so a fresh arm sent
  // the server no telemetry at all until an episode started.
  StartArm("idle");
  ASSERT_TRUE(server_.WaitFor([](const ArmLinkRecord& r) { return r.telemetry.size() >= 3; }, 5.0))
      << "an idle arm sent no telemetry";
  server_.Read([](const ArmLinkRecord& r) {
    EXPECT_TRUE(r.telemetry.back().episode_id().empty());
    EXPECT_EQ(r.telemetry.back().policy_version(), "scripted");
    EXPECT_TRUE(r.steps.empty());
  });
}

// Pedal down with the handle ramped to `translation_m` / `rotation_rad` over the first 100 ms (so
// the per-step speed limit does not cut the press), held for another 200 ms, then released.
// Samples every 20 ms: well inside the 100 ms stale-input timeout.
void PressAndRelease(FakeArmLinkServer& server, const Eigen::Vector3d& translation_m,
                     const Eigen::Vector3d& rotation_rad) {
  const auto press_start = std::chrono::steady_clock::now();
  while (true) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - press_start).count();
    if (t > 0.3) break;
    const double ramp = std::min(1.0, t / 0.1);
    ASSERT_TRUE(server.SendInput(Sample(true, ramp * translation_m, ramp * rotation_rad)));
    SleepS(0.02);
  }
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(server.SendInput(Sample(false, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())));
    SleepS(0.02);
  }
}

TEST_F(AgentLinkTest, DrcCorrectionShiftsExecutedTargetsAndDecaysByTheLaw) {
  StartArm("drc");
  // Past the first chunk, so the policy drives.
  const std::string episode = StartEpisode(/*seed=*/3, /*time_limit_s=*/40.0, /*steps=*/12);
  ASSERT_FALSE(episode.empty());

  // 15 mm along x and 0.1 rad about z.
  PressAndRelease(server_, Eigen::Vector3d(0.015, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.1));

  // Wait until 30 steps after the last held one are stored (or the episode ended).
  auto last_held = [&](const ArmLinkRecord& r) -> std::optional<uint32_t> {
    std::optional<uint32_t> last;
    for (const drc::v1::StepRecord& step : r.EpisodeSteps(episode)) {
      if (step.pedal_held()) last = step.step_index();
    }
    return last;
  };
  ASSERT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        const std::optional<uint32_t> t_drc = last_held(r);
        if (!t_drc) return false;
        return r.episode_ends.count(episode) > 0 || LatestEpisodeSteps(r) > *t_drc + 31;
      },
      15.0));
  const std::vector<drc::v1::StepRecord> steps =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode); });
  const std::optional<uint32_t> t_drc_or = server_.Read(last_held);
  ASSERT_TRUE(t_drc_or.has_value());
  const uint32_t t_drc = *t_drc_or;
  int held_steps = 0;
  for (const drc::v1::StepRecord& step : steps) held_steps += step.pedal_held() ? 1 : 0;
  // 300 ms of pedal at 10 ms per step: about 30 held steps (fewer if the loop ran slow).
  EXPECT_GE(held_steps, 8);

  const core::Offset v = convert::FromProto(steps[t_drc].offset());
  EXPECT_GT(v.translation_m.norm(), 0.010) << "the correction did not build up";
  EXPECT_NEAR(steps[t_drc].decay_factor(), 1.0, 1e-12);

  // While held and while decaying, the executed target is the policy's target shifted by the
  // recorded offset (where the limiter did not cut it), and the offset is v (1 - r)^(t - t_DRC).
  int checked = 0;
  int limited = 0;
  for (const drc::v1::StepRecord& step : steps) {
    const uint32_t t = step.step_index();
    if (step.policy_version().empty() || step.mode() == drc::v1::ARM_MODE_HOLD) continue;
    const core::Offset offset = convert::FromProto(step.offset());
    if (t > t_drc) {
      ASSERT_FALSE(step.pedal_held());
      const double s = std::pow(1.0 - kDecayRate, static_cast<double>(t - t_drc));
      EXPECT_NEAR(step.decay_factor(), s, 1e-9) << "step " << t;
      EXPECT_NEAR((offset.translation_m - s * v.translation_m).norm(), 0.0, 1e-9) << "step " << t;
      EXPECT_NEAR((offset.rotation_rad - s * v.rotation_rad).norm(), 0.0, 1e-9) << "step " << t;
    }
    const drc::v1::SafetyReport& safety = step.safety();
    if (safety.speed_clamped() || safety.workspace_clamped() ||
        safety.offset_translation_clamped() || safety.offset_rotation_clamped()) {
      ++limited;
      continue;
    }
    const core::Pose policy = convert::FromProto(step.policy_action().pose());
    const core::Pose executed = convert::FromProto(step.executed_action().pose());
    const core::Pose expected = core::ApplyOffset(offset, policy);
    EXPECT_NEAR((executed.translation_m - expected.translation_m).norm(), 0.0, 1e-6)
        << "step " << t;
    EXPECT_NEAR(core::AngleBetween(executed.rotation, expected.rotation), 0.0, 1e-6)
        << "step " << t;
    if (t >= t_drc && t <= t_drc + 30) ++checked;
  }
  std::printf(
      "DRC: %d held steps, t_DRC %u, |v| %.4f m, %zu steps, %d executed targets checked "
      "in [t_DRC, t_DRC + 30], %d limited steps skipped\n",
      held_steps, t_drc, v.translation_m.norm(), steps.size(), checked, limited);
  // At least 10 decaying steps were checked against the law (the episode may end early).
  EXPECT_GE(checked, 10) << limited << " steps were limited";
  // By 30 steps after release the offset is down to (0.9)^30 = 4 % of v.
  if (steps.size() > t_drc + 30) {
    EXPECT_LT(convert::FromProto(steps[t_drc + 30].offset()).translation_m.norm(),
              0.05 * v.translation_m.norm());
  }
}

// With --policy-pose uncorrected the policy sees the measured pose with the offset that moved
// the arm there taken out (step k is observed after step k - 1 executed with its offset); the
// steps still record the measured pose. With measured, it sees the recorded pose itself.
class PolicyPoseTest : public AgentLinkTest, public ::testing::WithParamInterface<PolicyPose> {};

TEST_P(PolicyPoseTest, PolicySeesThePoseItWasConfiguredFor) {
  auto policy = std::make_shared<PoseRecordingPolicy>(ScriptedHarvest());
  StartArm("pose", nullptr, GetParam(), policy);
  const std::string episode = StartEpisode(/*seed=*/4, /*time_limit_s=*/40.0, /*steps=*/12);
  ASSERT_FALSE(episode.empty());
  PressAndRelease(server_, Eigen::Vector3d(0.0, 0.015, 0.0), Eigen::Vector3d::Zero());
  ASSERT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        return r.episode_ends.count(episode) > 0 || LatestEpisodeSteps(r) > 80;
      },
      15.0));
  const std::vector<drc::v1::StepRecord> steps =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode); });
  const std::vector<Eigen::Vector3d> seen = policy->seen();
  // Every inference under a non-zero offset must match one step k by the configured rule.
  int matched_with_offset = 0;
  for (size_t k = 1; k < steps.size(); ++k) {
    const Eigen::Vector3d offset = convert::FromProto(steps[k - 1].offset()).translation_m;
    if (offset.norm() < 0.005) continue;
    const Eigen::Vector3d measured =
        convert::FromProto(steps[k].observation().gripper_pose()).translation_m;
    const Eigen::Vector3d expected =
        GetParam() == PolicyPose::kUncorrected ? Eigen::Vector3d(measured - offset) : measured;
    for (const Eigen::Vector3d& pose : seen) {
      if ((pose - expected).norm() < 1e-9) {
        ++matched_with_offset;
        break;
      }
    }
  }
  EXPECT_GE(matched_with_offset, 2) << seen.size() << " inferences, " << steps.size() << " steps";
}

INSTANTIATE_TEST_SUITE_P(Modes, PolicyPoseTest,
                         ::testing::Values(PolicyPose::kMeasured, PolicyPose::kUncorrected),
                         [](const ::testing::TestParamInfo<PolicyPose>& info) {
                           return info.param == PolicyPose::kMeasured ? "measured" : "uncorrected";
                         });

TEST_F(AgentLinkTest, ServerThatDisappearsAndComesBackLosesNoStepAndStoresNoneTwice) {
  StartArm("outage");
  // 400 steps (4 s): the server is away for the middle of them.
  const std::string episode = StartEpisode(/*seed=*/7, /*time_limit_s=*/40.0, /*steps=*/20);
  ASSERT_FALSE(episode.empty());
  // What arrives in the last 150 ms before the outage is stored but never acknowledged, as when
  // a server dies between its commit and its ack: the arm must send it again, and the server
  // must store it once.
  server_.SetAcking(false);
  SleepS(0.15);
  const int port = server_.port();
  server_.Stop();
  ASSERT_FALSE(server_.Read([&](const ArmLinkRecord& r) { return r.episode_ends.count(episode); }))
      << "the episode ended before the outage; the test would not test anything";
  const size_t stored_before =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode).size(); });
  // Down for 1.5 s (15 simulated seconds): the arm holds after its chunk and keeps recording.
  SleepS(1.5);
  server_.SetAcking(true);
  ASSERT_TRUE(server_.Start(port).ok()) << "cannot listen on port " << port << " again";

  // The episode ends by its time limit at the latest; then everything arrives.
  ASSERT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        auto end = r.episode_ends.find(episode);
        return end != r.episode_ends.end() &&
               r.EpisodeSteps(episode).size() >= end->second.step_count();
      },
      20.0))
      << "the episode's end and all its steps did not arrive after the server came back";
  server_.Read([&](const ArmLinkRecord& r) {
    const drc::v1::EpisodeEnd& end = r.episode_ends.at(episode);
    const std::vector<drc::v1::StepRecord> steps = r.EpisodeSteps(episode);
    EXPECT_GT(end.step_count(), stored_before) << "steps were recorded during the outage";
    ASSERT_EQ(steps.size(), end.step_count());
    for (size_t i = 0; i < steps.size(); ++i) {
      ASSERT_EQ(steps[i].step_index(), i) << "gap before step " << steps[i].step_index();
    }
    EXPECT_GT(r.duplicate_steps, 0) << "unacknowledged steps were not sent again";
    // The arm held while the link was down and the policy drove again once it was back.
    size_t first_hold = steps.size();
    for (size_t i = 0; i < steps.size() && first_hold == steps.size(); ++i) {
      if (steps[i].mode() == drc::v1::ARM_MODE_HOLD) first_hold = i;
    }
    ASSERT_LT(first_hold, steps.size()) << "the arm never held for the lost link";
    EXPECT_GT(first_hold, stored_before - 20) << "held before the link was lost";
    bool resumed = false;
    for (size_t i = first_hold; i < steps.size(); ++i) {
      resumed = resumed || steps[i].mode() == drc::v1::ARM_MODE_AUTONOMOUS;
    }
    EXPECT_TRUE(resumed) << "the arm did not resume when the link came back";
    EXPECT_EQ(r.episode_starts.count(episode), 1u);
    EXPECT_GE(r.hellos.size(), 2u) << "the arm did not reconnect";
    EXPECT_EQ(r.hellos.front().boot_id(), r.hellos.back().boot_id());
  });
  // Every acknowledged step leaves the spool: the arm reports nothing pending.
  EXPECT_TRUE(server_.WaitFor(
      [](const ArmLinkRecord& r) {
        return !r.telemetry.empty() && r.telemetry.back().link().unacked_steps() == 0 &&
               r.telemetry.back().link().reconnects() >= 1;
      },
      5.0));
}

TEST_F(AgentLinkTest, ServerThatFallsSilentIsCutAfterAboutASecondAndReconnected) {
  StartArm("silent");
  const std::string episode = StartEpisode(/*seed=*/8, /*time_limit_s=*/40.0, /*steps=*/12);
  ASSERT_FALSE(episode.empty());
  const auto silent_from = std::chrono::steady_clock::now();
  server_.SetSilent(true);
  ASSERT_TRUE(server_.WaitFor([](const ArmLinkRecord& r) { return !r.stream_ends.empty(); }, 5.0))
      << "the arm never cut a link to a server that sends nothing";
  const double cut_after_s = std::chrono::duration<double>(server_.Read([](const ArmLinkRecord& r) {
                               return r.stream_ends.front();
                             }) - silent_from)
                                 .count();
  // The last ping arrived at most one ping period (0.15 s) before the silence; the link is cut
  // 1 s after it.
  EXPECT_GT(cut_after_s, 0.8);
  EXPECT_LT(cut_after_s, 2.0);
  server_.SetSilent(false);
  // Once the server speaks again the arm is connected (telemetry flows only then) and uploads
  // again: more steps of the episode, or all of them when it has ended meanwhile.
  const size_t telemetry_then =
      server_.Read([](const ArmLinkRecord& r) { return r.telemetry.size(); });
  const size_t steps_then =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode).size(); });
  EXPECT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        const size_t steps = r.EpisodeSteps(episode).size();
        auto end = r.episode_ends.find(episode);
        const bool all_in = end != r.episode_ends.end() && steps >= end->second.step_count();
        return r.telemetry.size() >= telemetry_then + 5 && (all_in || steps >= steps_then + 30);
      },
      10.0))
      << "the link did not come back when the server spoke again";
}

TEST_F(AgentLinkTest, BadOperatorMessagesAreRejectedCountedAndTheLoopKeepsRunning) {
  StartArm("bad_input");
  const std::string episode = StartEpisode(/*seed=*/5, /*time_limit_s=*/40.0, /*steps=*/12);
  ASSERT_FALSE(episode.empty());
  auto send = [&](drc::v1::OperatorInput input, uint64_t seq) {
    input.set_input_seq(seq);
    drc::v1::ServerToArm message;
    *message.mutable_input() = std::move(input);
    ASSERT_TRUE(server_.Send(std::move(message)));
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  send(Sample(false, zero, zero), 10);  // accepted: the sequence is now at 10
  drc::v1::OperatorInput not_finite = Sample(true, zero, zero);
  not_finite.mutable_handle_displacement()->set_dx_m(std::numeric_limits<double>::quiet_NaN());
  send(not_finite, 11);
  drc::v1::OperatorInput other_arm = Sample(true, Eigen::Vector3d(0.01, 0, 0), zero);
  other_arm.set_arm_id("another-arm");
  send(other_arm, 12);
  send(Sample(true, Eigen::Vector3d(0.01, 0, 0), zero), 9);  // older than the last one used
  send(Sample(true, Eigen::Vector3d(5.0, 0, 0), zero), 13);  // 5 m is no hand movement

  auto rejected = [](const ArmLinkRecord& r) -> uint64_t {
    return r.telemetry.empty() ? 0 : r.telemetry.back().link().rejected_inputs();
  };
  ASSERT_TRUE(server_.WaitFor([&](const ArmLinkRecord& r) { return rejected(r) >= 4; }, 5.0))
      << "rejected inputs reported: " << server_.Read(rejected);
  const size_t steps_then =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode).size(); });

  // Good input after the bad is still used: 150 ms of pedal with a 5 mm displacement.
  for (uint64_t seq = 20; seq < 28; ++seq) {
    send(Sample(true, Eigen::Vector3d(0.005, 0, 0), zero), seq);
    SleepS(0.02);
  }
  send(Sample(false, zero, zero), 28);
  ASSERT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode).size() >= steps_then + 30; },
      10.0))
      << "the loop stopped after the bad messages";
  server_.Read([&](const ArmLinkRecord& r) {
    EXPECT_EQ(rejected(r), 4u);
    bool held = false;
    bool non_finite_executed = false;
    for (const drc::v1::StepRecord& step : r.EpisodeSteps(episode)) {
      held = held || step.pedal_held();
      non_finite_executed =
          non_finite_executed || !convert::IsFinite(step.executed_action().pose());
      // Nothing of the rejected 10 mm and 5 m samples was applied.
      EXPECT_LE(convert::FromProto(step.offset()).translation_m.norm(), 0.005 + 1e-9);
    }
    EXPECT_TRUE(held) << "a good sample after the bad ones was not used";
    EXPECT_FALSE(non_finite_executed);
  });
  EXPECT_FALSE(arm_->finished());
}

TEST_F(AgentLinkTest, PolicyPushWithAWrongChecksumIsRefusedAndTheArmKeepsItsPolicy) {
  const std::string artifact(3000, 'p');
  // The loader accepts exactly the artifact above, as the scripted controller under its version.
  PolicyLoader loader =
      [artifact](const std::string& bytes) -> absl::StatusOr<std::unique_ptr<policy::Policy>> {
    if (bytes != artifact) return absl::InvalidArgumentError("not the test artifact");
    return std::make_unique<RenamedPolicy>(ScriptedHarvest(), "v-good");
  };
  StartArm("policy", std::move(loader));
  const std::string episode = StartEpisode(/*seed=*/4, /*time_limit_s=*/40.0, /*steps=*/12);
  ASSERT_FALSE(episode.empty());

  auto push = [&](const std::string& version, const std::string& sha256_hex) {
    for (size_t offset = 0; offset < artifact.size(); offset += 1000) {
      drc::v1::ServerToArm message;
      drc::v1::PolicyChunk* chunk = message.mutable_policy_chunk();
      chunk->set_version(version);
      chunk->set_offset(offset);
      chunk->set_data(artifact.substr(offset, 1000));
      chunk->set_total_bytes(artifact.size());
      chunk->set_sha256_hex(sha256_hex);
      ASSERT_TRUE(server_.Send(std::move(message)));
    }
  };
  push("v-bad", common::Sha256Hex(artifact + "tampered"));
  ASSERT_TRUE(server_.WaitFor([](const ArmLinkRecord& r) { return !r.policy_acks.empty(); }, 5.0));
  const size_t steps_at_refusal =
      server_.Read([&](const ArmLinkRecord& r) { return r.EpisodeSteps(episode).size(); });
  server_.Read([](const ArmLinkRecord& r) {
    const drc::v1::PolicyAck& ack = r.policy_acks.front();
    EXPECT_EQ(ack.version(), "v-bad");
    EXPECT_FALSE(ack.accepted());
    EXPECT_NE(ack.error().find("sha256"), std::string::npos) << ack.error();
  });
  // The arm keeps running the policy it had.
  ASSERT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        return r.EpisodeSteps(episode).size() >= steps_at_refusal + 30;
      },
      10.0));
  server_.Read([&](const ArmLinkRecord& r) {
    for (const drc::v1::StepRecord& step : r.EpisodeSteps(episode)) {
      if (!step.policy_version().empty()) {
        EXPECT_EQ(step.policy_version(), "scripted");
      }
    }
    EXPECT_EQ(r.telemetry.back().policy_version(), "scripted");
    EXPECT_EQ(r.policy_acks.size(), 1u);
  });

  // The same artifact with its true checksum is taken, and takes over at a chunk boundary: the
  // refusal above was the checksum's doing.
  push("v-good", common::Sha256Hex(artifact));
  ASSERT_TRUE(
      server_.WaitFor([](const ArmLinkRecord& r) { return r.policy_acks.size() >= 2; }, 5.0));
  EXPECT_TRUE(server_.Read([](const ArmLinkRecord& r) { return r.policy_acks[1].accepted(); }));
  EXPECT_TRUE(server_.WaitFor(
      [&](const ArmLinkRecord& r) {
        const std::vector<drc::v1::StepRecord> steps = r.EpisodeSteps(episode);
        return !steps.empty() && steps.back().policy_version() == "v-good";
      },
      10.0))
      << "a verified policy never took over";
}

// A ServerLink alone, uploading an in-memory spool to a fake server.
struct LinkOnly {
  explicit LinkOnly(const FakeArmLinkServer& server) : spool(*Spool::Open(":memory:")) {
    LinkConfig config;
    config.server_address = server.address();
    config.token = "arm-token";
    drc::v1::ArmHello hello;
    hello.set_arm_id(kArmId);
    link = std::make_unique<ServerLink>(config, hello, spool.get(), &spool_mutex, LinkCallbacks{});
  }
  std::unique_ptr<Spool> spool;
  absl::Mutex spool_mutex;
  std::unique_ptr<ServerLink> link;
};

// Issue 14: a step the server rejects for good moves to the spool's quarantine, so the link is
// not left re-sending it forever and a wait for the uploads ends.
TEST(ServerLinkTest, RejectedStepsAreQuarantinedAndTheSpoolDrains) {
  FakeArmLinkServer server;
  ASSERT_TRUE(server.Start().ok());
  server.SetAcking(false);
  LinkOnly uploader(server);
  std::vector<drc::v1::StepRecord> steps(3);
  for (uint32_t i = 0; i < steps.size(); ++i) {
    steps[i].set_episode_id("ep-q");
    steps[i].set_step_index(i);
  }
  ASSERT_TRUE(uploader.spool->AppendSteps(steps).ok());
  ServerLink& link = *uploader.link;
  link.Start();
  ASSERT_TRUE(server.WaitFor([](const ArmLinkRecord& r) { return r.steps.size() == 3; }, 10.0));
  EXPECT_FALSE(link.WaitUntilDrained(0.2));
  drc::v1::ServerToArm message;
  drc::v1::StepAck* ack = message.mutable_step_ack();
  for (uint32_t i : {0u, 2u}) {
    drc::v1::StepRange* range = ack->add_ranges();
    range->set_episode_id("ep-q");
    range->set_first_step(i);
    range->set_last_step(i);
  }
  drc::v1::RejectedStep* rejected = ack->add_rejected();
  rejected->set_episode_id("ep-q");
  rejected->set_step_index(1);
  rejected->set_reason("episode ep-q belongs to arm arm-other, not arm-under-test");
  ASSERT_TRUE(server.Send(std::move(message)));
  EXPECT_TRUE(link.WaitUntilDrained(10.0));
  link.Stop();
  absl::MutexLock lock(&uploader.spool_mutex);
  const std::vector<QuarantinedItem> quarantined = *uploader.spool->Quarantined();
  ASSERT_EQ(quarantined.size(), 1u);
  EXPECT_EQ(quarantined[0].step_index, 1u);
  EXPECT_EQ(quarantined[0].reason, "episode ep-q belongs to arm arm-other, not arm-under-test");
}

// A batch closes before it passes limits::kMaxArmBatchBytes, so steps with large camera frames
// reach the server in several batches rather than one it refuses (eight 3 MiB steps in one
// batch would pass drc-server's 20 MiB receive limit).
TEST(ServerLinkTest, BatchesOfStepsWithLargeFramesStayUnderTheLimit) {
  FakeArmLinkServer server;
  ASSERT_TRUE(server.Start().ok());
  LinkOnly uploader(server);
  std::vector<drc::v1::StepRecord> steps(8);
  for (uint32_t i = 0; i < steps.size(); ++i) {
    steps[i].set_episode_id("ep-big");
    steps[i].set_step_index(i);
    drc::v1::CameraFrame* frame = steps[i].mutable_observation()->add_frames();
    frame->set_camera("wrist");
    frame->set_jpeg(std::string(3u << 20, static_cast<char>('a' + i)));
  }
  ASSERT_TRUE(uploader.spool->AppendSteps(steps).ok());
  uploader.link->Start();
  EXPECT_TRUE(uploader.link->WaitUntilDrained(20.0));
  uploader.link->Stop();
  const ArmLinkRecord record = server.Read([](const ArmLinkRecord& r) { return r; });
  EXPECT_EQ(record.steps.size(), 8u);
  EXPECT_EQ(record.duplicate_steps, 0);
  EXPECT_GE(record.batches, 4);  // at most two 3 MiB steps fit in 8 MiB
  EXPECT_LE(record.largest_batch_bytes, limits::kMaxArmBatchBytes);
  EXPECT_GT(record.largest_batch_bytes, 3u << 20);
}

}  // namespace
}  // namespace drc::arm
