// Simulated steps per second of lockstep arms, through the real processes on 127.0.0.1.
//
//   lockstep_bench [EPISODES]
//
// Starts drc-server and one drc-arm --clock lockstep (harvest, the sim's scripted policy) and
// measures two things in one run, so the figures compare as a ratio:
//   1. with its expert: drc-console operate --input sim-expert --clock lockstep drives EPISODES
//      DRC-corrected episodes; every step waits for the console's answer (arm -> server ->
//      console -> server -> arm);
//   2. without a console: the server answers each step with "nothing" (evaluation episodes).
// Prints wall seconds, stored steps and steps per second of each; 10 steps are one second of
// simulated time at the paper's 10 Hz, so steps/s / 10 is the speed-up over real time.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "client/server_client.h"
#include "common/child_process.h"

namespace {

namespace fs = std::filesystem;
using drc::common::ChildProcess;

std::string Binary(const std::string& relative) {
  return std::string(DRC_BUILD_DIR) + "/" + relative;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Steps stored for the ended episodes with `label` (waits until `episodes` have ended).
long StoredSteps(drc::client::ServerClient& client, const std::string& label, int episodes) {
  drc::v1::EpisodeFilter filter;
  filter.set_label(label);
  filter.set_ended_only(true);
  for (int attempt = 0; attempt < 600; ++attempt) {
    absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> ended =
        client.ListEpisodes(filter, /*limit=*/0);
    if (ended.ok() && static_cast<int>(ended->size()) >= episodes) {
      long steps = 0;
      for (const drc::v1::EpisodeSummary& e : *ended) steps += e.step_count();
      return steps;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return -1;
}

int Run(int episodes) {
  const fs::path dir =
      fs::temp_directory_path() / ("drc_lockstep_bench_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tokens") << "admin bench-admin\noperator bench-operator\narm bench-arm\n";
  absl::StatusOr<int> port = drc::common::PickFreePort();
  if (!port.ok()) return 1;
  const std::string address = "127.0.0.1:" + std::to_string(*port);
  absl::StatusOr<ChildProcess> server =
      ChildProcess::Start({Binary("server/drc-server"), "--listen", address, "--db",
                           (dir / "drc.db").string(), "--tokens", (dir / "tokens").string()},
                          (dir / "server.log").string());
  if (!server.ok() || !drc::common::WaitForPort(*port, 20.0)) {
    std::fprintf(stderr, "drc-server did not start\n");
    return 1;
  }
  absl::StatusOr<ChildProcess> arm = ChildProcess::Start(
      {Binary("arm_agent/drc-arm"), "--server", address, "--arm-id", "bench-1", "--token",
       "bench-arm", "--task", "harvest", "--clock", "lockstep", "--policy", "scripted", "--spool",
       (dir / "arm.spool").string(), "--telemetry-frames-hz", "0"},
      (dir / "arm.log").string());
  if (!arm.ok()) return 1;
  drc::client::ConnectionOptions connection;
  connection.server = address;
  connection.token = "bench-admin";
  absl::StatusOr<std::unique_ptr<drc::client::ServerClient>> made =
      drc::client::ServerClient::Create(connection);
  if (!made.ok()) return 1;
  drc::client::ServerClient& client = **made;
  for (int i = 0; i < 100; ++i) {
    absl::StatusOr<drc::v1::ListArmsResponse> arms = client.ListArms();
    if (arms.ok() && arms->arms_size() > 0 && arms->arms(0).connected()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }

  // 1. With the simulated expert answering every step.
  auto started = std::chrono::steady_clock::now();
  absl::StatusOr<ChildProcess> console =
      ChildProcess::Start({Binary("operator_console/drc-console"),
                           "operate",
                           "--server",
                           address,
                           "--token",
                           "bench-operator",
                           "--input",
                           "sim-expert",
                           "--clock",
                           "lockstep",
                           "--method",
                           "drc",
                           "--arm",
                           "bench-1",
                           "--episodes",
                           std::to_string(episodes),
                           "--label",
                           "bench-expert",
                           "--plain",
                           "--json"},
                          (dir / "console.log").string(), (dir / "console.json").string());
  if (!console.ok() || console->Wait() != 0) {
    std::fprintf(stderr, "drc-console failed; see %s\n", (dir / "console.log").c_str());
    return 1;
  }
  const double expert_s = Seconds(started);
  const long expert_steps = StoredSteps(client, "bench-expert", episodes);

  // 2. Nobody supervises: the server answers each step.
  started = std::chrono::steady_clock::now();
  for (int i = 0; i < episodes; ++i) {
    drc::v1::EpisodeCommand start;
    start.set_command(drc::v1::EpisodeCommand::COMMAND_START);
    start.set_seed(100 + i);
    start.set_label("bench-server");
    drc::v1::CommandArmRequest request;
    request.set_arm_id("bench-1");
    *request.mutable_episode() = start;
    if (!client.CommandArm(request).ok()) return 1;
    if (StoredSteps(client, "bench-server", i + 1) < 0) return 1;
  }
  const double server_s = Seconds(started);
  const long server_steps = StoredSteps(client, "bench-server", episodes);

  std::printf("lockstep arm (harvest, scripted policy), %d episodes each, on %u cores\n", episodes,
              std::thread::hardware_concurrency());
  std::printf("%-34s %8s %8s %10s %10s\n", "", "wall s", "steps", "steps/s", "x real");
  std::printf("%-34s %8.1f %8ld %10.0f %10.1f\n", "with its simulated expert", expert_s,
              expert_steps, expert_steps / expert_s, expert_steps / expert_s / 10.0);
  std::printf("%-34s %8.1f %8ld %10.0f %10.1f\n", "answered by the server", server_s, server_steps,
              server_steps / server_s, server_steps / server_s / 10.0);
  std::printf(
      "(expert wall time includes starting the console; episode ends are polled at 10 Hz)\n");
  arm->Stop();
  server->Stop();
  fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 5;
  if (episodes < 1) {
    std::fprintf(stderr, "usage: lockstep_bench [EPISODES >= 1]\n");
    return 2;
  }
  return Run(episodes);
}
