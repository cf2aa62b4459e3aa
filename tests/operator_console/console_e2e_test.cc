// drc-console against real processes: drc-server and simulated drc-arm agents on 127.0.0.1,
// driven through drc-console's command line exactly as an operator's script would.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "common/scheduling.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr char kOperatorToken[] = "op-token";
constexpr char kArmToken[] = "arm-token";
constexpr char kViewerToken[] = "viewer-token";
constexpr double kTimeScale = 10.0;

// A child process with stderr appended to a log file and stdout in a pipe (capture_stdout) or
// the same log.
drc::common::ChildProcess Spawn(const std::vector<std::string>& argv, const std::string& log_path,
                                bool capture_stdout) {
  absl::StatusOr<drc::common::ChildProcess> child =
      capture_stdout ? drc::common::ChildProcess::StartCapturingStdout(argv, log_path)
                     : drc::common::ChildProcess::Start(argv, log_path);
  return std::move(child).value();  // throws (failing the test) if it cannot start
}

struct ConsoleResult {
  int code = -1;
  std::string out;
  // What the call wrote to stderr (its part of console.log).
  std::string err;
};

class ConsoleE2ETest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("drc-console-e2e-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    {
      std::ofstream tokens(dir_ / "tokens");
      tokens << "operator " << kOperatorToken << " test-operator\n"
             << "arm " << kArmToken << "\n"  // unnamed: one fleet token for every test arm
             << "viewer " << kViewerToken << " test-viewer\n";
    }
    StartServer();
  }

  // (Re)starts drc-server on a fresh port with the test's store and tokens.
  void StartServer(std::vector<std::string> extra = {}) {
    server_.reset();
    std::vector<std::string> argv = {DRC_SERVER_BINARY,
                                     "--listen",
                                     "127.0.0.1:0",
                                     "--db",
                                     (dir_ / "drc.sqlite").string(),
                                     "--tokens",
                                     (dir_ / "tokens").string(),
                                     "--retrain-every",
                                     "0"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    server_ = std::make_unique<drc::common::ChildProcess>(
        Spawn(argv, (dir_ / "server.log").string(), /*capture_stdout=*/true));
    const int port = server_->ReadListeningPort(20.0);
    ASSERT_NE(port, 0) << "server did not start: " << Log("server.log");
    address_ = "127.0.0.1:" + std::to_string(port);
  }

  void TearDown() override {
    arms_.clear();
    server_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // The log's last 4000 characters (all of it with whole = true).
  std::string Log(const std::string& name, bool whole = false) const {
    std::ifstream in(dir_ / name);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    return s.size() > 4000 && !whole ? s.substr(s.size() - 4000) : s;
  }

  void StartArm(const std::string& arm_id, const std::string& task, double time_scale = kTimeScale,
                const std::string& policy = "scripted", std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {DRC_ARM_BINARY,
                                     "--server",
                                     address_,
                                     "--arm-id",
                                     arm_id,
                                     "--token",
                                     kArmToken,
                                     "--task",
                                     task,
                                     "--time-scale",
                                     std::to_string(time_scale),
                                     "--spool",
                                     (dir_ / (arm_id + ".spool")).string(),
                                     "--policy",
                                     policy};
    argv.insert(argv.end(), extra.begin(), extra.end());
    arms_.push_back(std::make_unique<drc::common::ChildProcess>(
        Spawn(argv, (dir_ / (arm_id + ".log")).string(), /*capture_stdout=*/false)));
  }

  // An arm that needs correcting: without a policy it holds its start pose, the server scores
  // it stuck, and the expert steps in (the scripted policy solves these scenes alone, and the
  // expert does not press on an arm that is doing fine).
  void StartIdleArm(const std::string& arm_id) { StartArm(arm_id, "harvest", kTimeScale, "none"); }

  ConsoleResult Console(std::vector<std::string> args, double timeout_s = 60.0,
                        const std::string& token = kOperatorToken) {
    std::vector<std::string> argv = {DRC_CONSOLE_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--server", address_, "--token", token});
    const fs::path log = dir_ / "console.log";
    std::error_code no_log;
    const uintmax_t log_before = fs::exists(log) ? fs::file_size(log, no_log) : 0;
    drc::common::ChildProcess child = Spawn(argv, log.string(), /*capture_stdout=*/true);
    ConsoleResult result;
    result.code = child.WaitFor(timeout_s).value_or(-1);
    result.out = child.captured_stdout();
    std::ifstream in(log);
    in.seekg(static_cast<std::streamoff>(log_before));
    std::stringstream err;
    err << in.rdbuf();
    result.err = err.str();
    return result;
  }

  // Debian's python3 (with h5py, numpy and torch) running one of the given scripts; its output
  // goes to python.log. Returns the exit code.
  int Python(std::vector<std::string> args, double timeout_s = 120.0) {
    args.insert(args.begin(), DRC_PYTHON);
    drc::common::ChildProcess child =
        Spawn(args, (dir_ / "python.log").string(), /*capture_stdout=*/false);
    return child.WaitFor(timeout_s).value_or(-1);
  }

  json ConsoleJson(std::vector<std::string> args, double timeout_s = 60.0) {
    args.push_back("--json");
    ConsoleResult result = Console(args, timeout_s);
    EXPECT_EQ(result.code, 0) << Log("console.log");
    json parsed = json::parse(result.out, nullptr, false);
    EXPECT_FALSE(parsed.is_discarded()) << result.out;
    return parsed;
  }

  // Waits until every named arm shows as connected.
  void WaitForArms(const std::vector<std::string>& ids) {
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      ConsoleResult result = Console({"arms", "--json"}, 10.0);
      json arms = json::parse(result.out, nullptr, false);
      size_t connected = 0;
      if (arms.is_array()) {
        for (const json& arm : arms) {
          for (const std::string& id : ids) connected += arm["arm_id"] == id && arm["connected"];
        }
      }
      if (connected == ids.size()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    FAIL() << "arms did not connect: " << Log("a1.log");
  }

  // `operate --input sim-expert ...` with the episodes; returns its JSON summary.
  json RunExpert(const std::string& method, int episodes, uint64_t seed,
                 std::vector<std::string> extra = {}, double time_scale = kTimeScale) {
    std::vector<std::string> args = {"operate",
                                     "--input",
                                     "sim-expert",
                                     "--method",
                                     method,
                                     "--episodes",
                                     std::to_string(episodes),
                                     "--seed",
                                     std::to_string(seed),
                                     "--time-scale",
                                     std::to_string(time_scale),
                                     "--plain"};
    args.insert(args.end(), extra.begin(), extra.end());
    if (std::find(args.begin(), args.end(), "--arm") == args.end()) {
      args.insert(args.end(), {"--arm", "a1"});
    }
    return ConsoleJson(args, 120.0 * episodes);
  }

  json Steps(const std::string& episode_id) {
    return ConsoleJson({"episodes", "show", episode_id, "--steps"});
  }

  fs::path dir_;
  std::string address_;
  std::unique_ptr<drc::common::ChildProcess> server_;
  std::vector<std::unique_ptr<drc::common::ChildProcess>> arms_;
};

int HeldSteps(const json& detail) {
  int held = 0;
  for (const json& step : detail["steps"]) held += step.value("pedal_held", false);
  return held;
}

double OffsetNorm(const json& step) {
  if (!step.contains("offset")) return 0.0;
  const json& o = step["offset"];
  return std::sqrt(std::pow(o.value("dx_m", 0.0), 2) + std::pow(o.value("dy_m", 0.0), 2) +
                   std::pow(o.value("dz_m", 0.0), 2));
}

class ExpertMethodTest : public ConsoleE2ETest,
                         public ::testing::WithParamInterface<std::string> {};

TEST_P(ExpertMethodTest, SimExpertCorrectsAScriptedArmAndHeldStepsAreInterventions) {
  const std::string method = GetParam();
  StartIdleArm("a1");
  WaitForArms({"a1"});
  const json summary = RunExpert(method, 3, 21);
  ASSERT_EQ(summary["episodes"].size(), 3u) << summary.dump(2);
  EXPECT_EQ(summary["method"], method);
  // The status lines show the method the arm reports (a drc press escalated to absolute
  // switches the arm to absolute), not the console's default.
  EXPECT_NE(Log("console.log", true).find("| " + method + " r=0.050 (halves in 14 steps"),
            std::string::npos)
      << Log("console.log");
  int total_held = 0;
  for (const json& episode : summary["episodes"]) {
    ASSERT_FALSE(episode.contains("stored")) << episode.dump();
    const json detail = Steps(episode["episode_id"].get<std::string>());
    EXPECT_EQ(detail["method"], method);
    EXPECT_EQ(detail["dataset_tag"], "corrected");
    EXPECT_TRUE(detail["ended"].get<bool>());
    ASSERT_EQ(detail["steps"].size(), detail["step_count"].get<size_t>());
    // Every step with the pedal held is counted as an intervention, and only those.
    const int held = HeldSteps(detail);
    EXPECT_EQ(held, detail["intervention_steps"].get<int>());
    EXPECT_EQ(episode["intervention_steps"].get<int>(), held);
    for (const json& step : detail["steps"]) {
      if (step.value("pedal_held", false)) {
        EXPECT_EQ(step["mode"], "ARM_MODE_CORRECTING");
      }
    }
    if (method == "drc" && held > 0) {
      double largest = 0.0;
      for (const json& step : detail["steps"]) largest = std::max(largest, OffsetNorm(step));
      EXPECT_GT(largest, 0.001) << "a DRC correction leaves an offset";
    }
    total_held += held;
  }
  // The scripted policy misses often enough on these seeds that the expert has to help.
  EXPECT_GT(total_held, 0) << summary.dump(2);
  EXPECT_GT(summary["arms"]["a1"]["presses"].get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Methods, ExpertMethodTest, ::testing::Values("drc", "absolute"));

TEST_F(ConsoleE2ETest, TeleopDemonstrationIsADemoEpisodeDrivenByTheExpert) {
  StartArm("a1", "harvest");
  WaitForArms({"a1"});
  const json summary = RunExpert("teleop", 1, 5);
  ASSERT_EQ(summary["episodes"].size(), 1u);
  const json& episode = summary["episodes"][0];
  const json detail = Steps(episode["episode_id"].get<std::string>());
  EXPECT_EQ(detail["dataset_tag"], "demo");
  EXPECT_EQ(detail["method"], "teleop");
  // The expert holds the pedal through the demonstration, except while it first reacts and
  // when it re-grips the handle.
  EXPECT_GT(detail["intervention_rate"].get<double>(), 0.6);
  EXPECT_GE(detail["score"].get<double>(), 0.5) << "the demonstration picked the fruit";
}

// Calls done() every period_ms until it returns true or timeout_s have passed.
template <typename Done>
void PollUntil(Done done, double timeout_s, int period_ms) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
}

// The step of each pedal-held step of an episode.
std::vector<int> HeldStepIndices(const json& detail) {
  std::vector<int> steps;
  for (const json& step : detail["steps"]) {
    if (step.value("pedal_held", false)) steps.push_back(step.value("step_index", 0));
  }
  return steps;
}

// Held step indices as runs ("12-40 55-90"), for a failure message.
std::string HeldRuns(const std::vector<int>& steps) {
  std::string runs;
  for (size_t i = 0; i < steps.size(); ++i) {
    if (i == 0 || steps[i] != steps[i - 1] + 1) {
      runs += (i == 0 ? "" : " ") + std::to_string(steps[i]);
    }
    if (i + 1 == steps.size() || steps[i + 1] != steps[i] + 1) {
      runs += "-" + std::to_string(steps[i]);
    }
  }
  return runs;
}

TEST_F(ConsoleE2ETest, ReplayingARecordedInputStreamReproducesTheCorrections) {
  // The expert re-grips an idle arm's handle every few steps, letting go for about two control
  // steps. At time scale 10 that is 20 ms of wall clock, and a loaded CI host's stall merged
  // releases into presses (409 held steps against 506); at time scale 2 a release lasts about
  // 100 ms. A 20 s episode keeps the two runs to about 10 s of wall clock each.
  constexpr double kReplayTimeScale = 2.0;
  StartArm("a1", "harvest", kReplayTimeScale, "none");
  WaitForArms({"a1"});
  const std::string recording = (dir_ / "expert.jsonl").string();
  // (Engaging once the idle arm has stood still 2 s keeps the first press early in the
  // episode, where wall-clock timing differs least between the two runs.)
  const json original = RunExpert(
      "drc", 1, 21,
      {"--record-input", recording, "--expert-engage-still-s", "2", "--time-limit-s", "20"},
      kReplayTimeScale);
  ASSERT_EQ(original["episodes"].size(), 1u);
  const json first = Steps(original["episodes"][0]["episode_id"].get<std::string>());
  ASSERT_GT(HeldSteps(first), 0) << "nothing to replay";

  const json replayed =
      ConsoleJson({"operate", "--input", "replay:" + recording, "--arm", "a1", "--method", "drc",
                   "--episodes", "1", "--seed", "21", "--time-limit-s", "20", "--time-scale",
                   std::to_string(kReplayTimeScale), "--plain"},
                  120.0);
  ASSERT_EQ(replayed["episodes"].size(), 1u) << replayed.dump(2);
  const json second = Steps(replayed["episodes"][0]["episode_id"].get<std::string>());

  // The same scene (seed) and the same input at the same times: the same corrections, up to a
  // few control steps of timing jitter between the processes.
  const std::vector<int> a = HeldStepIndices(first);
  const std::vector<int> b = HeldStepIndices(second);
  ASSERT_FALSE(b.empty());
  const std::string held =
      "held steps, first run: " + HeldRuns(a) + "; replay: " + HeldRuns(b) + "\n" + Log("a1.log");
  // A control step is 50 ms of wall clock: a scheduling hiccup of the machine is a step or two.
  EXPECT_NEAR(a.front(), b.front(), 6) << held;
  EXPECT_NEAR(static_cast<double>(a.size()), static_cast<double>(b.size()), 6.0 + 0.2 * a.size())
      << held;
  double largest_a = 0.0, largest_b = 0.0;
  for (const json& step : first["steps"]) largest_a = std::max(largest_a, OffsetNorm(step));
  for (const json& step : second["steps"]) largest_b = std::max(largest_b, OffsetNorm(step));
  EXPECT_NEAR(largest_a, largest_b, 0.002);
}

// The indexing clutch through the real processes: an absolute correction of an idle arm (its
// policy target the start pose) with a handle of 1 cm range. Re-gripping by letting go of the
// pedal hands the arm back to the start pose every time, so it never gets much beyond the range;
// re-gripping with the indexing button, the pedal held, the arm holds and the clutches add up.
// Lockstep, so the runs repeat exactly.
TEST_F(ConsoleE2ETest, AnIndexingReGripHoldsTheArmWhereTheHandLeftIt) {
  auto farthest_from_start = [&](const std::string& arm_id, bool indexing) {
    StartArm(arm_id, "harvest", kTimeScale, "none",
             {"--clock", "lockstep", "--telemetry-hz", "10", "--telemetry-frames-hz", "0"});
    WaitForArms({arm_id});
    const json summary =
        RunExpert("absolute", 1, 21,
                  {"--arm", arm_id, "--clock", "lockstep", "--time-limit-s", "8",
                   "--expert-engage-still-s", "1", "--expert-handle-range-m", "0.01",
                   "--expert-regrip-by-indexing", indexing ? "true" : "false"});
    arms_.clear();
    EXPECT_EQ(summary["episodes"].size(), 1u) << summary.dump(2);
    if (summary["episodes"].empty()) return 0.0;
    const json detail = Steps(summary["episodes"][0]["episode_id"].get<std::string>());
    EXPECT_GT(HeldSteps(detail), 0) << "the expert never pressed";
    const json& start = detail["steps"][0]["executed_action"]["pose"];
    double farthest = 0.0;
    for (const json& step : detail["steps"]) {
      const json& pose = step["executed_action"]["pose"];
      farthest =
          std::max(farthest, std::hypot(pose["x_m"].get<double>() - start["x_m"].get<double>(),
                                        pose["y_m"].get<double>() - start["y_m"].get<double>(),
                                        pose["z_m"].get<double>() - start["z_m"].get<double>()));
    }
    return farthest;
  };
  const double released = farthest_from_start("released", false);
  const double indexed = farthest_from_start("indexed", true);
  EXPECT_LT(released, 0.03) << "each re-grip by the pedal hands the arm back to the start";
  EXPECT_GT(indexed, 0.05) << "the clutches of an indexing hand add up";

  // (A lockstep session is not recorded: it repeats exactly from its seed. It used to write a
  // recording with nothing in it.)
  const ConsoleResult refused =
      Console({"operate", "--input", "sim-expert", "--arm", "x", "--episodes", "1", "--clock",
               "lockstep", "--record-input", (dir_ / "lockstep.jsonl").string()});
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.err.find("--record-input records wall-clock sessions"), std::string::npos)
      << refused.err;
}

// Issue 12: what runs on simulated time behaves the same under either clock. An idle arm holds
// its start pose: the expert sees it stand still, engages after engage_still_s (9 s of arm
// time) and presses its reaction delay (0.3 s) later, so the first press lands near step 93 of the
// episode. Lockstep gives one step every run (94). The wall-clock run is at time scale 2 (a step
// every 50 ms of wall time) and comes later by its telemetry, view and console periods: steps
// 96-105 in five runs with two experiments loading the 2-core machine (at time scale 10 stalls
// moved it by up to 180 steps). The two must agree within 10 steps: 1 s of arm time, a tenth of
// the 9.4 s being timed.
TEST_F(ConsoleE2ETest, StandingStillAndTheExpertsDelayAgreeInLockstepAndWallClock) {
  // A stall must not cut the wall-clock arm's link either (a new link restarts the server's
  // stuck timer): the server waits 10 s, as drc-experiment's does in lockstep.
  StartServer({"--arm-dead-after-ms", "10000"});
  constexpr double kWallTimeScale = 2.0;
  auto first_press = [&](const std::string& arm_id, const std::string& clock) {
    const bool lockstep = clock == "lockstep";
    // Telemetry once per arm step in both, as drc-experiment runs them.
    StartArm(
        arm_id, "harvest", kWallTimeScale, "none",
        {"--clock", clock, "--telemetry-hz", lockstep ? "10" : "20", "--telemetry-frames-hz", "0"});
    WaitForArms({arm_id});
    // 15 s of simulated time: past the first press, and 7.5 s of wall time at time scale 2.
    const json summary =
        RunExpert("absolute", 1, 21, {"--arm", arm_id, "--clock", clock, "--time-limit-s", "15"},
                  kWallTimeScale);
    EXPECT_EQ(summary["episodes"].size(), 1u) << summary.dump(2);
    if (summary["episodes"].empty()) return -1;
    const std::vector<int> held =
        HeldStepIndices(Steps(summary["episodes"][0]["episode_id"].get<std::string>()));
    EXPECT_FALSE(held.empty()) << "the expert never pressed on the idle arm " << arm_id;
    arms_.clear();  // one arm at a time
    return held.empty() ? -1 : held.front();
  };
  const int lockstep = first_press("lock", "lockstep");
  const int wall = first_press("wall", "wall");
  std::printf("first press of the expert on the idle arm: lockstep step %d, wall clock step %d\n",
              lockstep, wall);
  EXPECT_GT(lockstep, 80);
  EXPECT_LT(lockstep, 110);
  EXPECT_NEAR(wall, lockstep, 10) << "lockstep " << lockstep << ", wall " << wall;
}

// Issue 12: input that stops is not applied for long, under either clock. The console is killed
// (SIGKILL) while its expert holds the pedal: a teleop demonstration with a hand too slow to
// finish (2 mm/s), so the pedal is down from the start to the kill. A lockstep arm's next step
// is then answered by the server ("nothing": pedal up) as soon as the console's stream is gone;
// a wall-clock arm keeps the last sample until its stale-input watchdog (100 ms of wall time,
// two steps at time scale 2) lets go. Either way the hold lasts to the kill and ends at most 4
// steps after the step the arm showed just after it (that query takes up to ~100 ms: two steps
// on the wall clock), and the episode goes on with the pedal up.
TEST_F(ConsoleE2ETest, InputThatStopsIsLetGoUnderEitherClock) {
  StartServer({"--arm-dead-after-ms", "10000"});
  constexpr double kWallTimeScale = 2.0;
  auto arm_state = [&](const std::string& arm_id) {
    const json arms = json::parse(Console({"arms", "--json"}, 10.0).out, nullptr, false);
    if (arms.is_array()) {
      for (const json& arm : arms) {
        if (arm.value("arm_id", "") == arm_id) return arm;
      }
    }
    return json::object();
  };
  for (const std::string clock : {"lockstep", "wall"}) {
    SCOPED_TRACE(clock);
    const std::string arm_id = clock == "lockstep" ? "lock" : "wall";
    StartArm(arm_id, "harvest", kWallTimeScale, "none",
             {"--clock", clock, "--telemetry-hz", clock == "lockstep" ? "10" : "20",
              "--telemetry-frames-hz", "0"});
    WaitForArms({arm_id});
    drc::common::ChildProcess console =
        Spawn({DRC_CONSOLE_BINARY,
               "operate",
               "--input",
               "sim-expert",
               "--method",
               "teleop",
               "--episodes",
               "1",
               "--seed",
               "21",
               "--time-scale",
               std::to_string(kWallTimeScale),
               "--plain",
               "--arm",
               arm_id,
               "--clock",
               clock,
               "--time-limit-s",
               "30",
               "--expert-hand-speed-mps",
               "0.002",
               "--server",
               address_,
               "--token",
               kOperatorToken},
              (dir_ / "console.log").string(), /*capture_stdout=*/true);
    json state;
    PollUntil([&] { return (state = arm_state(arm_id)).value("pedal_held", false); }, 40.0, 20);
    ASSERT_TRUE(state.value("pedal_held", false))
        << "the expert never pressed: " << Log("console.log");
    const std::string episode = state.value("episode_id", "");
    const int seen_held = state.value("episode_step", -1);
    console.Signal(SIGKILL);
    const int shown_after_kill = arm_state(arm_id).value("episode_step", -1);
    console.WaitFor(10.0);

    // The episode runs on without the console to its 30 s limit.
    json detail;
    PollUntil([&] { return (detail = Steps(episode)).value("ended", false); }, 60.0, 250);
    ASSERT_TRUE(detail.value("ended", false)) << Log(arm_id + ".log");
    const std::vector<int> held = HeldStepIndices(detail);
    ASSERT_FALSE(held.empty());
    const int last_held = held.back();
    std::printf(
        "%s: pedal seen held at step %d, held until step %d, arm at step %d just after the "
        "kill, %zu steps\n",
        clock.c_str(), seen_held, last_held, shown_after_kill, detail["steps"].size());
    EXPECT_GE(last_held, seen_held);
    EXPECT_LE(last_held, shown_after_kill + 4);
    EXPECT_GT(static_cast<int>(detail["steps"].size()), last_held + 20)
        << "the arm did not go on after the console died";
    arms_.clear();
  }
}

TEST_F(ConsoleE2ETest, QueryCommandsReturnTheRightRowsAndStatistics) {
  StartArm("a1", "harvest");
  WaitForArms({"a1"});
  RunExpert("drc", 2, 31, {"--round", "1"});
  RunExpert("absolute", 2, 41, {"--round", "1"});
  RunExpert("drc", 1, 51, {"--round", "2", "--dataset-tag", "evaluation"});

  const json all = ConsoleJson({"episodes", "list"});
  ASSERT_EQ(all.size(), 5u) << all.dump(2);
  auto count = [&](const std::function<bool(const json&)>& keep) {
    return static_cast<size_t>(std::count_if(all.begin(), all.end(), keep));
  };
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--method", "drc"}).size(), 3u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--method", "absolute"}).size(), 2u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--round", "1"}).size(), 4u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--tag", "evaluation"}).size(), 1u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--arm", "a1", "--task", "harvest"}).size(), 5u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--arm", "nobody"}).size(), 0u);
  EXPECT_EQ(ConsoleJson({"episodes", "list", "--limit", "2"}).size(), 2u);
  const json full = ConsoleJson({"episodes", "list", "--min-score", "1"});
  EXPECT_EQ(full.size(), count([](const json& e) { return e["score"].get<double>() >= 1.0; }));
  for (const json& e : full) EXPECT_GE(e["score"].get<double>(), 1.0);
  const json seeded = ConsoleJson({"episodes", "list", "--method", "absolute"});
  std::vector<uint64_t> seeds;
  for (const json& e : seeded) seeds.push_back(e["seed"].get<uint64_t>());
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(seeds, (std::vector<uint64_t>{41, 42}));

  // Statistics, recomputed from the rows.
  const json stats = ConsoleJson({"episodes", "stats"});
  bool saw_drc_round1 = false;
  for (const json& group : stats["intervention"]) {
    std::vector<double> rates;
    for (const json& e : all) {
      if (e["task"] == group["task"] && e["round"] == group["round"] &&
          e["method"] == group["method"]) {
        rates.push_back(e["intervention_rate"].get<double>());
      }
    }
    ASSERT_EQ(rates.size(), group["episodes"].get<size_t>()) << group.dump();
    double mean = 0.0;
    for (double r : rates) mean += r / rates.size();
    double var = 0.0;
    for (double r : rates)
      var += rates.size() > 1 ? (r - mean) * (r - mean) / (rates.size() - 1) : 0;
    EXPECT_NEAR(group["mean_rate"].get<double>(), mean, 1e-9);
    EXPECT_NEAR(group["std_rate"].get<double>(), std::sqrt(var), 1e-9);
    saw_drc_round1 = saw_drc_round1 || (group["method"] == "drc" && group["round"] == 1);
  }
  EXPECT_TRUE(saw_drc_round1);
  size_t trials = 0;
  for (const json& group : stats["success"]) {
    std::vector<double> scores;
    for (const json& e : all) {
      if (e["policy_version"] == group["policy_version"] && e["object"] == group["object"] &&
          e["ended"].get<bool>()) {
        scores.push_back(e["score"].get<double>());
      }
    }
    ASSERT_EQ(scores.size(), group["trials"].get<size_t>());
    double mean = 0.0;
    for (double s : scores) mean += s / scores.size();
    EXPECT_NEAR(group["mean_score"].get<double>(), mean, 1e-9);
    trials += scores.size();
  }
  EXPECT_EQ(trials, 5u);
  const json filtered = ConsoleJson({"episodes", "stats", "--method", "absolute"});
  ASSERT_EQ(filtered["intervention"].size(), 1u);
  EXPECT_EQ(filtered["intervention"][0]["episodes"], 2);

  // Tables for people carry the same numbers.
  const ConsoleResult table = Console({"episodes", "stats"});
  EXPECT_EQ(table.code, 0);
  EXPECT_NE(table.out.find("±"), std::string::npos);
  const ConsoleResult arms = Console({"arms"});
  EXPECT_NE(arms.out.find("a1"), std::string::npos);
  EXPECT_NE(arms.out.find("connected"), std::string::npos);

  // Commands that need what this server lacks fail with the code's name and exit non-zero.
  const ConsoleResult train = Console({"train", "--task", "harvest"});
  EXPECT_NE(train.code, 0);
  EXPECT_NE(Log("console.log").find("error: FAILED_PRECONDITION"), std::string::npos);
  const ConsoleResult deploy = Console({"policies", "deploy", "no-such-version"});
  EXPECT_NE(deploy.code, 0);
  EXPECT_NE(Log("console.log").find("error: NOT_FOUND"), std::string::npos);
  const ConsoleResult missing = Console({"episodes", "show", "no-such-episode"});
  EXPECT_NE(missing.code, 0);
  EXPECT_TRUE(ConsoleJson({"jobs"}).is_array());
  EXPECT_TRUE(ConsoleJson({"policies", "list"}).contains("rollout"));
}

TEST_F(ConsoleE2ETest, OneExpertSupervisesTwoArms) {
  StartArm("a1", "harvest");
  StartArm("a2", "harvest");
  WaitForArms({"a1", "a2"});
  const json summary = RunExpert("drc", 2, 61, {"--arm", "a1", "--arm", "a2"});
  ASSERT_EQ(summary["episodes"].size(), 4u) << summary.dump(2);
  for (const std::string arm : {"a1", "a2"}) {
    const json& entry = summary["arms"][arm];
    EXPECT_EQ(entry["episodes"], 2);
    EXPECT_GE(entry["waiting_sim_s"].get<double>(), 0.0);
    EXPECT_GE(entry["mean_score"].get<double>(), 0.0);
  }
  EXPECT_TRUE(summary["expert"].contains("idle_sim_s"));
}

TEST_F(ConsoleE2ETest, EvdevDeviceDrivesTheArmThroughUinput) {
  const int uinput = ::open("/dev/uinput", O_RDWR | O_CLOEXEC);
  if (uinput < 0) {
    GTEST_SKIP() << "/dev/uinput cannot be opened here (" << std::strerror(errno)
                 << "): no virtual input device to test evdev with";
  }
  libevdev* device = libevdev_new();
  libevdev_set_name(device, "drc test spacemouse");
  libevdev_enable_event_type(device, EV_REL);
  for (int code = REL_X; code <= REL_RZ; ++code)
    libevdev_enable_event_code(device, EV_REL, code, nullptr);
  libevdev_enable_event_type(device, EV_KEY);
  libevdev_enable_event_code(device, EV_KEY, BTN_0, nullptr);
  libevdev_enable_event_code(device, EV_KEY, BTN_1, nullptr);
  libevdev_uinput* virtual_device = nullptr;
  const int created = libevdev_uinput_create_from_device(device, uinput, &virtual_device);
  if (created < 0) {
    libevdev_free(device);
    ::close(uinput);
    GTEST_SKIP() << "cannot create a uinput device: " << std::strerror(-created);
  }
  const std::string node = libevdev_uinput_get_devnode(virtual_device);
  // Slower simulated time, so the episode is still on when the test presses the pedal.
  StartArm("a1", "harvest", 2.0);
  WaitForArms({"a1"});
  const std::string recording = (dir_ / "evdev.jsonl").string();
  std::vector<std::string> argv = {DRC_CONSOLE_BINARY,
                                   "operate",
                                   "--input",
                                   "evdev:" + node,
                                   "--arm",
                                   "a1",
                                   "--method",
                                   "drc",
                                   "--episodes",
                                   "1",
                                   "--seed",
                                   "3",
                                   "--time-scale",
                                   "2",
                                   "--plain",
                                   "--json",
                                   "--record-input",
                                   recording,
                                   "--server",
                                   address_,
                                   "--token",
                                   kOperatorToken};
  drc::common::ChildProcess console =
      Spawn(argv, (dir_ / "console.log").string(), /*capture_stdout=*/true);
  // Let the console open the device and the episode start, then hold the pedal and push the
  // puck towards the user (Y+, i.e. the arm's -x) for half a second.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  libevdev_uinput_write_event(virtual_device, EV_KEY, BTN_0, 1);
  libevdev_uinput_write_event(virtual_device, EV_SYN, SYN_REPORT, 0);
  for (int i = 0; i < 50; ++i) {
    libevdev_uinput_write_event(virtual_device, EV_REL, REL_Y, 300);
    libevdev_uinput_write_event(virtual_device, EV_SYN, SYN_REPORT, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  libevdev_uinput_write_event(virtual_device, EV_KEY, BTN_0, 0);
  libevdev_uinput_write_event(virtual_device, EV_SYN, SYN_REPORT, 0);
  const int code = console.WaitFor(120.0).value_or(-1);
  libevdev_uinput_destroy(virtual_device);
  libevdev_free(device);
  ::close(uinput);
  ASSERT_EQ(code, 0) << Log("console.log");
  const json summary = json::parse(console.captured_stdout(), nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  ASSERT_EQ(summary["episodes"].size(), 1u);
  EXPECT_GT(summary["episodes"][0]["intervention_steps"].get<int>(), 0);
  std::ifstream in(recording);
  std::string line;
  double most_negative_x = 0.0;
  while (std::getline(in, line)) {
    const json sample = json::parse(line, nullptr, false);
    if (sample.contains("d"))
      most_negative_x = std::min(most_negative_x, sample["d"][0].get<double>());
  }
  EXPECT_LT(most_negative_x, -0.005) << "the puck moved the handle";
}

// operate ends with the reason, and what to do, where waiting cannot help: an arm the server
// has never seen (it used to wait 105 s for a DEADLINE_EXCEEDED, or forever without
// --episodes), an unknown token, or a viewer's token (retried every 0.3 s forever).
TEST_F(ConsoleE2ETest, OperateEndsWithTheReasonWhenWaitingCannotHelp) {
  StartArm("a1", "harvest");
  WaitForArms({"a1"});
  const auto started = Clock::now();
  const ConsoleResult unknown =
      Console({"operate", "--input", "sim-expert", "--arm", "nosuch", "--plain"}, 60.0);
  const double waited = std::chrono::duration<double>(Clock::now() - started).count();
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find("NOT_FOUND: no arm nosuch on the server after 10 s (it knows: a1)"),
            std::string::npos)
      << unknown.err;
  EXPECT_LT(waited, 30.0);

  const ConsoleResult viewer =
      Console({"operate", "--input", "sim-expert", "--arm", "a1", "--plain"}, 30.0, kViewerToken);
  EXPECT_EQ(viewer.code, 1);
  EXPECT_NE(viewer.err.find("PERMISSION_DENIED"), std::string::npos) << viewer.err;
  EXPECT_NE(viewer.err.find("--watch-only"), std::string::npos) << viewer.err;
  const ConsoleResult stranger =
      Console({"operate", "--input", "sim-expert", "--arm", "a1", "--plain"}, 30.0, "not-a-token");
  EXPECT_EQ(stranger.code, 1);
  EXPECT_NE(stranger.err.find("UNAUTHENTICATED"), std::string::npos) << stranger.err;
  EXPECT_NE(stranger.err.find("--token-file"), std::string::npos) << stranger.err;
  const ConsoleResult query = Console({"arms"}, 30.0, "not-a-token");
  EXPECT_EQ(query.code, 1);
  EXPECT_NE(query.err.find("UNAUTHENTICATED"), std::string::npos) << query.err;
  EXPECT_NE(query.err.find("check --token, --token-file or DRC_TOKEN"), std::string::npos)
      << query.err;
}

// operate --realtime-priority: where this process may use SCHED_FIFO the session runs on to the
// server (here: a viewer's token, refused there); where it may not, it stops first, exit 2, and
// says what would grant it. Out of range is refused by the flag's check.
TEST_F(ConsoleE2ETest, OperateTakesARealtimePriorityOrSaysWhyNot) {
  StartArm("a1", "harvest");
  WaitForArms({"a1"});
  const ConsoleResult session = Console(
      {"operate", "--input", "sim-expert", "--arm", "a1", "--plain", "--realtime-priority", "10"},
      30.0, kViewerToken);
  if (drc::common::RealtimeAllowed()) {
    EXPECT_EQ(session.code, 1) << session.err;
    EXPECT_NE(session.err.find("PERMISSION_DENIED"), std::string::npos) << session.err;
  } else {
    EXPECT_EQ(session.code, 2) << session.err;
    EXPECT_NE(session.err.find("CAP_SYS_NICE"), std::string::npos) << session.err;
  }
  const ConsoleResult too_high = Console(
      {"operate", "--input", "sim-expert", "--arm", "a1", "--realtime-priority", "99"}, 10.0);
  EXPECT_NE(too_high.code, 0);
  EXPECT_NE(too_high.err.find("--realtime-priority"), std::string::npos) << too_high.err;
}

// Every subcommand's help names the global flags (CLI11 lists them only at the top).
TEST_F(ConsoleE2ETest, SubcommandHelpNamesTheGlobalFlags) {
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"episodes", "list", "--help"},
        std::vector<std::string>{"policies", "import", "--help"},
        std::vector<std::string>{"operate", "--help"}}) {
    const ConsoleResult help = Console(command, 10.0);
    EXPECT_EQ(help.code, 0);
    EXPECT_NE(help.out.find("--server HOST:PORT, --token TOKEN or --token-file FILE"),
              std::string::npos)
        << help.out;
  }
}

// drc-arm refuses a flag it cannot honour before it connects, naming the choices.
TEST_F(ConsoleE2ETest, ArmFlagsThatCannotWorkAreRefusedAtStart) {
  auto arm_error = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = {DRC_ARM_BINARY, "--server", address_, "--arm-id", "x1",
                                     "--token",      kArmToken,  "--task", "harvest"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    drc::common::ChildProcess arm = Spawn(argv, (dir_ / "x1.log").string(), false);
    const int code = arm.WaitFor(20.0).value_or(-1);
    return std::make_pair(code, Log("x1.log"));
  };
  const auto [object_code, object_log] = arm_error({"--object", "banana"});
  EXPECT_EQ(object_code, 2);
  EXPECT_NE(object_log.find("--object 'banana' is not a harvest object (raspberry"),
            std::string::npos)
      << object_log;
  const auto [loss_code, loss_log] = arm_error({"--on-link-loss", "stop"});
  EXPECT_NE(loss_code, 0);
  EXPECT_NE(loss_log.find("--on-link-loss: stop not in {hold,continue}"), std::string::npos)
      << loss_log;
}

// The live view in a real terminal (tmux): keys change the arm's parameters, and the screen
// shows what the arm then reports through the server. The console used to draw its own
// defaults whatever the arm ran, and to send the server's never-set record back with every key,
// so `=` alone set the arm's decay rate to 0.
TEST_F(ConsoleE2ETest, LiveViewKeysChangeTheArmAndTheScreenShowsWhatItReports) {
  // No policy and real time: an episode started from the view runs until it is ended.
  StartArm("a1", "harvest", 1.0, "none");
  WaitForArms({"a1"});
  const std::string socket = (dir_ / "tmux.sock").string();
  auto tmux = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"/usr/bin/tmux", "-S", socket});
    drc::common::ChildProcess child =
        Spawn(args, (dir_ / "tmux.log").string(), /*capture_stdout=*/true);
    child.WaitFor(10.0);
    return child.captured_stdout();
  };
  const std::string command =
      std::string(DRC_CONSOLE_BINARY) + " operate --input keyboard --arm a1 --server " + address_ +
      " --token " + kOperatorToken + " 2>>" + (dir_ / "console.log").string();
  tmux({"new-session", "-d", "-s", "view", "-x", "200", "-y", "40", command});
  auto screen = [&] { return tmux({"capture-pane", "-p", "-t", "view"}); };
  auto arm = [&] {
    const json arms = ConsoleJson({"arms"});
    for (const json& a : arms) {
      if (a["arm_id"] == "a1") return a;
    }
    return json::object();
  };
  auto shows = [&](const std::string& text) {
    std::string last;
    PollUntil([&] { return (last = screen()).find(text) != std::string::npos; }, 20.0, 100);
    EXPECT_NE(last.find(text), std::string::npos) << "screen:\n" << last;
  };
  shows("method drc [m]   decay rate 0.050, halves in 14 steps (1.4 s)");
  shows("motion scale 1.00");

  tmux({"send-keys", "-t", "view", "="});
  json state;
  PollUntil([&] { return (state = arm()).value("motion_scale", 0.0) > 1.2; }, 20.0, 100);
  EXPECT_DOUBLE_EQ(state.value("motion_scale", 0.0), 1.25) << state.dump(2);
  EXPECT_DOUBLE_EQ(state.value("decay_rate", 0.0), 0.05) << state.dump(2);
  shows("motion scale 1.25");

  tmux({"send-keys", "-t", "view", "m"});
  PollUntil([&] { return (state = arm()).value("method", "") == "absolute"; }, 20.0, 100);
  EXPECT_EQ(state.value("method", ""), "absolute") << state.dump(2);
  shows("method absolute [m]");

  tmux({"send-keys", "-t", "view", "["});
  PollUntil([&] { return (state = arm()).value("decay_rate", 1.0) < 0.045; }, 20.0, 100);
  EXPECT_NEAR(state.value("decay_rate", 0.0), 0.04, 1e-9) << state.dump(2);
  shows("decay rate 0.040, halves in 17 steps (1.7 s)");
  EXPECT_DOUBLE_EQ(state.value("motion_scale", 0.0), 1.25);

  // Episodes from the view (issue 18, item 5): between episodes the pedal does nothing and the
  // view says so; S starts an episode on the selected arm, Z ends it as aborted.
  EXPECT_EQ(arm().value("episode_id", "x"), "");
  tmux({"send-keys", "-t", "view", "Space"});
  shows("DOWN (no episode running: S starts one)");
  shows("no episode is running on a1: the pedal does nothing until one starts");
  tmux({"send-keys", "-t", "view", "Space"});
  shows("PEDAL up");
  // Back to drc (m: absolute -> teleop -> drc) for the offset check below.
  tmux({"send-keys", "-t", "view", "m"});
  shows("method teleop [m]");
  tmux({"send-keys", "-t", "view", "m"});
  shows("method drc [m]");
  tmux({"send-keys", "-t", "view", "S"});
  std::string episode;
  PollUntil([&] { return !(episode = arm().value("episode_id", "")).empty(); }, 20.0, 100);
  ASSERT_FALSE(episode.empty()) << Log("console.log");
  shows("notice: a1: starting an episode (scene seed 1)");
  // The live intervention rate is the arm's own count: pedal down for a while, up, and the
  // screen shows the number of held steps the arm reports.
  tmux({"send-keys", "-t", "view", "Space"});
  shows("DOWN (correcting)");
  // One 5 mm step of the handle in x at motion scale 1.25: the arm's offset, read from the
  // server, and the OFFSET column agree while the pedal stays down.
  tmux({"send-keys", "-t", "view", "w"});
  double offset_mm = 0.0;
  PollUntil(
      [&] {
        const json o = arm().value("offset", json::object());
        offset_mm =
            1000.0 * std::hypot(o.value("dx_m", 0.0), o.value("dy_m", 0.0), o.value("dz_m", 0.0));
        return offset_mm > 1.0;
      },
      20.0, 100);
  EXPECT_NEAR(offset_mm, 6.25, 0.05);
  char offset_cell[32];
  std::snprintf(offset_cell, sizeof(offset_cell), "%.1f/50", offset_mm);
  shows(offset_cell);
  PollUntil([&] { return arm().value("episode_intervention_steps", 0) >= 5; }, 20.0, 100);
  tmux({"send-keys", "-t", "view", "Space"});
  int held = -1;
  PollUntil(
      [&] {
        const int before = held;
        held = arm().value("episode_intervention_steps", 0);
        return held == before && !arm().value("pedal_held", true);
      },
      20.0, 300);
  EXPECT_GE(held, 5);
  shows(absl::StrCat("% (", held, ")"));
  EXPECT_GT(arm().value("intervention_rate", 0.0), 0.0);
  tmux({"send-keys", "-t", "view", "Z"});
  shows(absl::StrCat("notice: a1: ending episode ", episode, " (aborted)"));
  json ended;
  PollUntil(
      [&] {
        ended = ConsoleJson({"episodes", "show", episode});
        return ended.value("outcome", "") == "aborted";
      },
      20.0, 200);
  EXPECT_EQ(ended.value("outcome", ""), "aborted") << ended.dump(2);
  EXPECT_EQ(ended.value("dataset_tag", ""), "corrected") << ended.dump(2);
  PollUntil([&] { return arm().value("episode_id", "x").empty(); }, 20.0, 100);
  EXPECT_EQ(arm().value("episode_id", "x"), "");
  tmux({"send-keys", "-t", "view", "Z"});
  shows("no episode is running on a1; S starts one");

  tmux({"send-keys", "-t", "view", "q"});
  tmux({"kill-server"});
}

// The loop a lab runs with its own learner: episodes out as robomimic HDF5 (checked against
// the store with h5py and sqlite3), a policy trained in PyTorch from that file
// (examples/python/train_bc.py), imported as TorchScript, deployed, and run by the arm; and the
// files an import must refuse.
TEST_F(ConsoleE2ETest, EpisodesExportedTrainAPythonPolicyThatTheArmRuns) {
  StartArm("a1", "harvest", kTimeScale, "scripted", {"--record-images"});
  WaitForArms({"a1"});
  RunExpert("drc", 2, 31);
  RunExpert("absolute", 1, 41);
  const std::string scripts = DRC_SOURCE_DIR "/tests/operator_console/";
  const std::string db = (dir_ / "drc.sqlite").string();

  const std::string exported = (dir_ / "episodes.hdf5").string();
  ConsoleResult out = Console({"episodes", "export", "--out", exported});
  ASSERT_EQ(out.code, 0) << out.err;
  EXPECT_NE(out.out.find("exported 3 episodes"), std::string::npos) << out.out;
  EXPECT_EQ(Python({scripts + "check_export.py", exported, db}), 0) << Log("python.log");
  const std::string with_images = (dir_ / "images.hdf5").string();
  ASSERT_EQ(
      Console({"episodes", "export", "--images", "--method", "drc", "--out", with_images}).code, 0);
  EXPECT_NE(Python({scripts + "check_export.py", with_images, db, "--images"}), 0)
      << "an export of the drc episodes only must not match the whole store";
  ASSERT_EQ(Console({"episodes", "export", "--images", "--out", with_images}).code, 0);
  EXPECT_EQ(Python({scripts + "check_export.py", with_images, db, "--images"}), 0)
      << Log("python.log");

  // Nothing selected, or nowhere to write: a clear error and no file at all.
  const ConsoleResult empty =
      Console({"episodes", "export", "--arm", "nobody", "--out", (dir_ / "empty.hdf5").string()});
  EXPECT_EQ(empty.code, 1);
  EXPECT_NE(empty.err.find("NOT_FOUND"), std::string::npos) << empty.err;
  const ConsoleResult no_dir =
      Console({"episodes", "export", "--out", (dir_ / "missing" / "x.hdf5").string()});
  EXPECT_EQ(no_dir.code, 1);
  EXPECT_NE(no_dir.err.find("does its directory exist"), std::string::npos) << no_dir.err;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name.find("empty.hdf5") == std::string::npos &&
                name.find(".partial-") == std::string::npos)
        << "left behind: " << name;
  }

  // Train in PyTorch on the export and import the TorchScript module.
  const std::string module = (dir_ / "policy.pt").string();
  ASSERT_EQ(Python({DRC_SOURCE_DIR "/examples/python/train_bc.py", exported, "--out", module,
                    "--epochs", "20"}),
            0)
      << Log("python.log");
  const json imported = ConsoleJson({"policies", "import", module, "--spec", module + ".json"});
  ASSERT_EQ(imported["policies"].size(), 1u) << imported.dump(2);
  const std::string version = imported["policies"][0]["version"];
  EXPECT_EQ(imported["policies"][0]["model"], "torchscript");
  EXPECT_EQ(imported["policies"][0]["task"], "harvest");

  // Deployed, the arm verifies it, runs it from the next episode on and records its version.
  ConsoleJson({"policies", "deploy", version});
  auto rollout = [&] {
    const json list = ConsoleJson({"policies", "list"});
    for (const json& r : list["rollout"]) {
      if (r["arm_id"] == "a1") return r;
    }
    return list;
  };
  auto run_episode = [&](uint64_t seed) {
    const json summary = RunExpert("drc", 1, seed);
    EXPECT_EQ(summary["episodes"].size(), 1u) << summary.dump(2);
    return ConsoleJson(
        {"episodes", "show", summary["episodes"][0]["episode_id"].get<std::string>()});
  };
  EXPECT_EQ(run_episode(51)["policy_version"], version);
  json after = rollout();
  EXPECT_EQ(after.value("acked_version", ""), version) << after.dump(2) << Log("a1.log");
  EXPECT_EQ(after.value("error", ""), "") << after.dump(2);

  // What does not fit is refused before it reaches the server.
  ASSERT_EQ(Python({scripts + "make_bad_modules.py", module, dir_.string()}), 0)
      << Log("python.log");
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"wrong_shape.pt", "FAILED_PRECONDITION"},
      {"truncated.pt", "not a TorchScript module"},
      {"not_torchscript.pt", "not a TorchScript module"}};
  for (const auto& [file, why] : refused) {
    const ConsoleResult bad =
        Console({"policies", "import", (dir_ / file).string(), "--spec", module + ".json"});
    EXPECT_EQ(bad.code, 1) << file;
    EXPECT_NE(bad.err.find(why), std::string::npos) << file << ": " << bad.err;
  }
  EXPECT_EQ(ConsoleJson({"policies", "list"})["policies"].size(), 1u);

  // A module that fits its own spec but not this arm (3 image features, the arm has 20) is
  // stored, and the arm refuses it and keeps running the version it had.
  const std::string other = (dir_ / "other_arm.pt").string();
  const json other_import = ConsoleJson({"policies", "import", other, "--spec", other + ".json"});
  ASSERT_EQ(other_import["policies"].size(), 1u);
  const std::string other_version = other_import["policies"][0]["version"];
  ConsoleJson({"policies", "deploy", other_version});
  PollUntil([&] { return !rollout().value("error", "").empty(); }, 30.0, 200);
  after = rollout();
  EXPECT_NE(after.value("error", "").find("image features"), std::string::npos) << after.dump(2);
  EXPECT_EQ(after.value("acked_version", ""), version) << after.dump(2);
  EXPECT_EQ(run_episode(52)["policy_version"], version);
}

}  // namespace
