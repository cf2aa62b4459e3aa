#include "experiment/protocol.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <thread>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "client/server_client.h"
#include "common/child_process.h"
#include "common/stats.h"
#include "core/correction.h"
#include "core/status_macros.h"
#include "experiment/report.h"
#include "proto/convert.h"

namespace drc::experiment {
namespace {

using common::ChildProcess;
using common::PickFreePort;
using common::StartListening;
namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// How long the protocol waits for a process it started (drc-server, drc-policy, an arm) to
// come up. drc-policy re-executes itself and loads libtorch before it listens: on a 2-core
// machine running other experiments that took over 20 s (2026-12-24, load average 46), and arms
// started at nice 10 beside six runs took over 30 s to connect.
constexpr double kStartTimeoutS = 60.0;
// Starts of drc-server and drc-policy before a run gives up (a port taken between picking it and
// binding it).
constexpr int kHubStartAttempts = 3;

// One of ExperimentOptions::expert_flags ("NAME=VALUE", as Validate accepts it) as drc-console's
// flag and value: {"--expert-NAME", "VALUE"}.
std::pair<std::string, std::string> ExpertArgument(const std::string& flag) {
  const size_t equals = flag.find('=');
  return {"--expert-" + flag.substr(0, equals),
          equals == std::string::npos ? "" : flag.substr(equals + 1)};
}

// INVALID_ARGUMENT naming the first --expert NAME that drc-console's operate has no
// --expert-NAME for (its --help is the list), so a typo fails before anything starts.
absl::Status CheckExpertFlags(const std::vector<std::string>& expert_flags,
                              const std::string& build_dir) {
  if (expert_flags.empty()) return absl::OkStatus();
  DRC_ASSIGN_OR_RETURN(
      ChildProcess help,
      ChildProcess::StartCapturingStdout(
          {(fs::path(build_dir) / "operator_console/drc-console").string(), "operate", "--help"}));
  const std::string& text = help.ReadStdoutUntil([](const std::string&) { return false; }, 30.0);
  help.Stop();
  for (const std::string& flag : expert_flags) {
    const std::string name = ExpertArgument(flag).first;
    if (text.find(name + " ") == std::string::npos) {
      return absl::InvalidArgumentError("--expert " + flag + ": drc-console operate has no " +
                                        name + " (drc-console operate --help lists them)");
    }
  }
  return absl::OkStatus();
}

// Every episode matching the filter, in the order of the protocol: by scene seed, then arm,
// then start. The server lists by start time, which depends on how the arms' episodes
// interleaved on the wall clock; (seed, arm) depends only on the protocol, so datasets and lists
// repeat exactly.
absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> InSceneOrder(
    client::ServerClient& client, const drc::v1::EpisodeFilter& filter) {
  DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes,
                       client.ListEpisodes(filter, /*limit=*/0));
  std::sort(episodes.begin(), episodes.end(),
            [](const drc::v1::EpisodeSummary& a, const drc::v1::EpisodeSummary& b) {
              if (a.seed() != b.seed()) return a.seed() < b.seed();
              if (a.arm_id() != b.arm_id()) return a.arm_id() < b.arm_id();
              return a.start_ns() < b.start_ns();
            });
  return episodes;
}

std::string RandomToken(std::mt19937_64& rng) {
  static const char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 32; ++i) token += kHex[rng() % 16];
  return token;
}

std::string BuildDirOfSelf() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  // The binary lives in <build>/experiment/drc-experiment.
  return error ? std::string("build") : self.parent_path().parent_path().string();
}

// Prints one progress line per event: phase, what is done, elapsed and an ETA for the phase.
class Progress {
 public:
  void Phase(const std::string& name, int total) {
    absl::MutexLock lock(&mutex_);
    phase_ = name;
    total_ = total;
    done_ = 0;
    phase_start_ = Clock::now();
    Print("started");
  }
  void Step(const std::string& what) {
    absl::MutexLock lock(&mutex_);
    ++done_;
    Print(what);
  }
  void Note(const std::string& what) {
    absl::MutexLock lock(&mutex_);
    Print(what);
  }

 private:
  void Print(const std::string& what) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - run_start_).count();
    const double phase_elapsed = std::chrono::duration<double>(Clock::now() - phase_start_).count();
    std::string eta = "";
    if (done_ > 0 && total_ > done_) {
      eta = " ETA " + std::to_string(static_cast<int>(phase_elapsed / done_ * (total_ - done_))) +
            " s";
    }
    std::printf("[%6.0f s] %-28s %3d/%-3d %s%s\n", elapsed, phase_.c_str(), done_, total_,
                what.c_str(), eta.c_str());
    std::fflush(stdout);
  }

  absl::Mutex mutex_;
  std::string phase_ ABSL_GUARDED_BY(mutex_) = "setup";
  int total_ ABSL_GUARDED_BY(mutex_) = 0;
  int done_ ABSL_GUARDED_BY(mutex_) = 0;
  Clock::time_point run_start_ = Clock::now();
  Clock::time_point phase_start_ ABSL_GUARDED_BY(mutex_) = Clock::now();
};

// A number as a flag value or label part: "0.05", "1.4", "2".
std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

struct Tokens {
  std::string admin, operator_, arm, trainer;
};

// Scene seeds per arm. Scenes with the same seed are the same scene whichever arm runs them,
// so two phases given the same list run on the same (paired) scenes.
using ArmScenes = std::vector<std::vector<uint64_t>>;

// How the expert's episodes are spread over `arms` consoles: console a runs
// episodes / arms (+1 for the first episodes % arms) scenes from seed + 1000 a on.
ArmScenes ExpertScenes(int arms, int episodes, uint64_t seed) {
  ArmScenes scenes(arms);
  for (int a = 0; a < arms; ++a) {
    const int count = episodes / arms + (a < episodes % arms ? 1 : 0);
    for (int k = 0; k < count; ++k) scenes[a].push_back(seed + 1000 * a + k);
  }
  return scenes;
}

// `count` scenes seed, seed + 1, ... with scene i on arm i mod arms.
ArmScenes RoundRobinScenes(int arms, int count, uint64_t seed) {
  ArmScenes scenes(arms);
  for (int i = 0; i < count; ++i) scenes[i % arms].push_back(seed + i);
  return scenes;
}

// Everything the run started, stopped in reverse order when it goes out of scope.
class Fleet {
 public:
  Fleet(const ExperimentOptions& options, std::string build_dir, Progress* progress)
      : options_(options), build_dir_(std::move(build_dir)), progress_(progress) {}
  ~Fleet() {
    arms_.clear();
    trainer_.reset();
    server_.reset();
  }

  absl::Status StartHub() {
    std::mt19937_64 rng(std::random_device{}());
    tokens_ = {RandomToken(rng), RandomToken(rng), RandomToken(rng), RandomToken(rng)};
    const std::string tokens_path = Path("tokens.txt");
    {
      std::ofstream out(tokens_path);
      out << "admin " << tokens_.admin << "\noperator " << tokens_.operator_ << "\narm "
          << tokens_.arm << "\ntrainer " << tokens_.trainer << "\n";
    }
    fs::permissions(tokens_path, fs::perms::owner_read | fs::perms::owner_write);
    // Each of the two needs the other's address on its command line, so both listen on ports
    // picked a moment before, which another program (another run beside this one) may take
    // first: then they are started again on new ports.
    absl::Status started;
    for (int attempt = 1; attempt <= kHubStartAttempts; ++attempt) {
      started = StartServerAndTrainer(tokens_path);
      if (started.ok()) break;
      progress_->Note(absl::StrCat("start ", attempt, " of ", kHubStartAttempts,
                                   " failed: ", started.message()));
    }
    if (!started.ok()) return started;
    // Queries over a whole run's episodes can take seconds on a loaded machine.
    client::ConnectionOptions connection;
    connection.server = server_address_;
    connection.token = tokens_.admin;
    connection.deadline_s = 30.0;
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<client::ServerClient> client,
                         client::ServerClient::Create(connection));
    client_ = std::move(client);
    progress_->Note("server " + server_address_ + ", trainer " + trainer_address_);
    return absl::OkStatus();
  }

  // drc-server and drc-policy on ports picked now, each confirmed by the program's own
  // "listening on" line (something else answering there is not taken for it).
  absl::Status StartServerAndTrainer(const std::string& tokens_path) {
    server_.reset();
    trainer_.reset();
    DRC_ASSIGN_OR_RETURN(const int server_port, PickFreePort());
    DRC_ASSIGN_OR_RETURN(const int trainer_port, PickFreePort());
    server_address_ = "127.0.0.1:" + std::to_string(server_port);
    trainer_address_ = "127.0.0.1:" + std::to_string(trainer_port);
    // A fresh store: with its WAL and index, which SQLite would otherwise replay into it.
    for (const char* file : {"drc.db", "drc.db-wal", "drc.db-shm"}) fs::remove(Path(file));
    DRC_ASSIGN_OR_RETURN(
        ChildProcess server,
        StartListening({Binary("server/drc-server"), "--listen", server_address_, "--db",
                        Path("drc.db"), "--tokens", tokens_path, "--trainer", trainer_address_,
                        "--trainer-token", tokens_.trainer, "--retrain-every", "0",
                        "--arm-dead-after-ms", lockstep() ? "10000" : "1000"},
                       Path("logs/drc-server.log"), server_port, kStartTimeoutS));
    server_ = std::make_unique<ChildProcess>(std::move(server));
    DRC_ASSIGN_OR_RETURN(
        ChildProcess trainer,
        StartListening({Binary("policy_service/drc-policy"), "--listen", trainer_address_,
                        "--server", server_address_, "--token", tokens_.trainer, "--threads",
                        std::to_string(options_.trainer_threads)},
                       Path("logs/drc-policy.log"), trainer_port, kStartTimeoutS));
    trainer_ = std::make_unique<ChildProcess>(std::move(trainer));
    return absl::OkStatus();
  }

  // Starts the task's arms (no policy until one is deployed) and waits until all are connected.
  // `settle_scale` multiplies the sim's per-episode rail settle (drc-arm --sim-settle-scale);
  // `adaptive_decay` starts them with drc-arm --decay-adaptive.
  absl::StatusOr<std::vector<std::string>> StartArms(const std::string& task,
                                                     double settle_scale = 1.0,
                                                     bool adaptive_decay = false) {
    arms_.clear();
    std::vector<std::string> ids;
    for (int i = 1; i <= options_.arms; ++i) {
      const std::string id = task + "-" + std::to_string(i);
      fs::remove(Path(id + ".spool"));
      std::vector<std::string> argv = {
          Binary("arm_agent/drc-arm"), "--server", server_address_, "--arm-id", id, "--token",
          tokens_.arm, "--task", task, "--time-scale", Number(options_.time_scale), "--spool",
          Path(id + ".spool"), "--policy", "none", "--decay-rate", Number(options_.decay_rate),
          "--policy-pose", options_.policy_pose, "--chunk-blend-steps",
          std::to_string(options_.chunk_blend_steps), "--telemetry-hz",
          Number(kSimTelemetryHz * (lockstep() ? 1.0 : options_.time_scale)),
          "--telemetry-frames-hz", "0", "--sim-settle-scale", Number(settle_scale),
          // Lockstep needs no real-time liveness: a loaded 2-core machine
          // can stall a process past 1 s (it aborted episodes).
          "--link-dead-after-s", lockstep() ? "10" : "1", "--clock", options_.clock};
      if (adaptive_decay) argv.push_back("--decay-adaptive");
      DRC_ASSIGN_OR_RETURN(ChildProcess arm,
                           ChildProcess::Start(argv, Path("logs/" + id + ".log")));
      arms_.push_back(std::make_unique<ChildProcess>(std::move(arm)));
      ids.push_back(id);
    }
    const auto deadline = Clock::now() + std::chrono::duration<double>(kStartTimeoutS);
    while (Clock::now() < deadline) {
      absl::StatusOr<drc::v1::ListArmsResponse> arms = client_->ListArms();
      int connected = 0;
      if (arms.ok()) {
        for (const drc::v1::ArmState& arm : arms->arms()) {
          for (const std::string& id : ids) connected += arm.arm_id() == id && arm.connected();
        }
      }
      if (connected == static_cast<int>(ids.size())) return ids;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return absl::DeadlineExceededError("arms did not connect within " + Number(kStartTimeoutS) +
                                       " s; see " + Path("logs"));
  }

  // Runs drc-console's simulated expert and returns each console's JSON summary. Apart (one
  // console per arm), `episodes` in total are split over the arms as evenly as possible;
  // together (one expert watching every arm), each arm runs `episodes`.
  absl::StatusOr<std::vector<json>> RunExpert(const std::vector<std::string>& arm_ids,
                                              const std::string& method, int episodes,
                                              drc::v1::DatasetTag tag, int round,
                                              const std::string& object, const std::string& label,
                                              uint64_t seed, bool together) {
    std::vector<std::vector<std::string>> groups;
    std::vector<int> counts;
    if (together) {
      groups.push_back(arm_ids);
      counts.push_back(episodes);
    } else {
      const ArmScenes scenes = ExpertScenes(static_cast<int>(arm_ids.size()), episodes, seed);
      for (size_t i = 0; i < arm_ids.size(); ++i) {
        if (scenes[i].empty()) continue;
        groups.push_back({arm_ids[i]});
        counts.push_back(static_cast<int>(scenes[i].size()));
      }
    }
    std::vector<std::unique_ptr<ChildProcess>> consoles;
    std::vector<std::string> outputs;
    int index = 0;
    for (const std::vector<std::string>& group : groups) {
      std::vector<std::string> argv = {
          Binary("operator_console/drc-console"), "operate", "--server", server_address_, "--token",
          tokens_.operator_, "--input", "sim-expert", "--method", method, "--episodes",
          std::to_string(counts[index]), "--dataset-tag", TagName(tag), "--round",
          std::to_string(round), "--seed", std::to_string(seed + 1000 * index), "--decay-rate",
          Number(console_decay_rate_.value_or(options_.decay_rate)), "--time-scale",
          Number(options_.time_scale), "--label", label, "--rate-hz",
          Number(std::min(1000.0, kSimInputHz * options_.time_scale)), "--plain", "--json",
          // A hung session becomes an error instead of a wait
          // without end: far above an episode's wall time.
          "--timeout-s", Number(300.0 + 120.0 * counts[index]), "--clock", options_.clock};
      if (!object.empty()) argv.insert(argv.end(), {"--object", object});
      for (const std::string& flag : options_.expert_flags) {
        const auto [name, value] = ExpertArgument(flag);
        argv.insert(argv.end(), {name, value});
      }
      if (options_.episode_time_limit_s > 0.0) {
        argv.insert(argv.end(), {"--time-limit-s", Number(options_.episode_time_limit_s)});
      }
      for (const std::string& id : group) argv.insert(argv.end(), {"--arm", id});
      const std::string stem = "logs/console-" + label + "-" + std::to_string(index);
      outputs.push_back(Path(stem + ".json"));
      DRC_ASSIGN_OR_RETURN(ChildProcess console,
                           ChildProcess::Start(argv, Path(stem + ".log"), outputs.back()));
      consoles.push_back(std::make_unique<ChildProcess>(std::move(console)));
      ++index;
    }
    std::vector<json> summaries;
    for (size_t i = 0; i < consoles.size(); ++i) {
      const int code = consoles[i]->Wait();
      if (code != 0) {
        return absl::InternalError("drc-console exited with " + std::to_string(code) + "; see " +
                                   consoles[i]->log_path());
      }
      std::ifstream in(outputs[i]);
      std::stringstream text;
      text << in.rdbuf();
      // The console's summary carries the expert's load and the episodes it ran: a run whose
      // summary cannot be read is a failed run, not one with an empty row.
      json summary = json::parse(text.str(), nullptr, false);
      if (summary.is_discarded() || !summary.is_object()) {
        return absl::DataLossError("drc-console's summary " + outputs[i] +
                                   " is not a JSON object; see " + consoles[i]->log_path());
      }
      summaries.push_back(std::move(summary));
    }
    return summaries;
  }

  // Runs uncorrected episodes on the given scenes (scenes[a] on arm a, in order), each arm one
  // at a time, and waits until all have ended. Which arm ran which scene is the same in every run.
  absl::Status RunUncorrected(const std::vector<std::string>& arm_ids, const ArmScenes& scenes,
                              drc::v1::EpisodeCommand command, const std::string& task) {
    absl::Mutex error_mutex;
    absl::Status error;  // guarded by error_mutex
    std::vector<std::thread> workers;
    const int arms = static_cast<int>(arm_ids.size());
    // A liveness bound in wall seconds: the episode's own limit is in simulated time.
    const double episode_timeout_s = lockstep() ? 300.0 : 70.0 / options_.time_scale + 30.0;
    for (int a = 0; a < arms && a < static_cast<int>(scenes.size()); ++a) {
      workers.emplace_back([&, a] {
        const std::string& arm = arm_ids[a];
        int mine = 0;
        for (uint64_t scene : scenes[a]) {
          drc::v1::EpisodeCommand start = command;
          start.set_command(drc::v1::EpisodeCommand::COMMAND_START);
          start.set_seed(scene);
          drc::v1::CommandArmRequest request;
          request.set_arm_id(arm);
          *request.mutable_episode() = start;
          absl::Status status = client_->CommandArm(request);
          ++mine;
          if (status.ok())
            status = WaitForEnded(arm, task, command.label(), mine, episode_timeout_s);
          if (!status.ok()) {
            absl::MutexLock lock(&error_mutex);
            error = status;
            return;
          }
          progress_->Step(arm + " scene " + std::to_string(scene));
        }
      });
    }
    for (std::thread& worker : workers) worker.join();
    return error;
  }

  // Deploys nothing itself: the server deploys on success; this waits until every arm runs it.
  absl::Status WaitForPolicyOnArms(const std::vector<std::string>& arm_ids,
                                   const std::string& version) {
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (Clock::now() < deadline) {
      absl::StatusOr<drc::v1::ListArmsResponse> arms = client_->ListArms();
      int running = 0;
      if (arms.ok()) {
        for (const drc::v1::ArmState& arm : arms->arms()) {
          for (const std::string& id : arm_ids) {
            running += arm.arm_id() == id && arm.policy_version() == version;
          }
        }
      }
      if (running == static_cast<int>(arm_ids.size())) return absl::OkStatus();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return absl::DeadlineExceededError("policy " + version + " did not reach every arm in 60 s");
  }

  client::ServerClient& client() { return *client_; }
  // The decay rate the consoles send with every sample (the arms take it), until reset.
  void SetConsoleDecayRate(std::optional<double> rate) { console_decay_rate_ = rate; }

  // Waits until every arm has reported, after this call, that nothing is left in its spool: an
  // episode can be marked ended while its last steps are still being acknowledged, and the
  // statistics must count them all.
  absl::Status WaitForUploads(const std::vector<std::string>& arm_ids) {
    const int64_t since_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (Clock::now() < deadline) {
      absl::StatusOr<drc::v1::ListArmsResponse> arms = client_->ListArms();
      int drained = 0;
      if (arms.ok()) {
        for (const drc::v1::ArmState& arm : arms->arms()) {
          for (const std::string& id : arm_ids) {
            drained += arm.arm_id() == id && arm.telemetry().stamp_ns() > since_ns &&
                       arm.telemetry().link().unacked_steps() == 0;
          }
        }
      }
      if (drained == static_cast<int>(arm_ids.size())) return absl::OkStatus();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return absl::DeadlineExceededError("arms still had unacknowledged steps after 60 s");
  }

  // What the expert sees and sends must keep its rate in simulated time when the arms run K
  // times faster: telemetry 20 Hz, the server's view 20 Hz, handle input 25 Hz (the paper's
  // master ran at 12 Hz), all multiplied by K on the wall clock.
  static constexpr double kSimTelemetryHz = 20.0;
  static constexpr double kSimInputHz = 25.0;
  bool lockstep() const { return options_.clock == "lockstep"; }
  int ViewPeriodMs() const {
    return std::max(1, static_cast<int>(std::lround(50.0 / options_.time_scale)));
  }
  std::string Path(const std::string& name) const {
    return (fs::path(options_.out_dir) / name).string();
  }

 private:
  static std::string TagName(drc::v1::DatasetTag tag) {
    switch (tag) {
      case drc::v1::DATASET_TAG_DEMO:
        return "demo";
      case drc::v1::DATASET_TAG_CORRECTED:
        return "corrected";
      default:
        return "evaluation";
    }
  }
  std::string Binary(const std::string& relative) const {
    return (fs::path(build_dir_) / relative).string();
  }

  absl::Status WaitForEnded(const std::string& arm, const std::string& task,
                            const std::string& label, int expected, double timeout_s) {
    drc::v1::EpisodeFilter filter;
    filter.set_arm_id(arm);
    filter.set_task(task);
    filter.set_label(label);
    filter.set_ended_only(true);
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      absl::StatusOr<std::vector<drc::v1::EpisodeSummary>> ended = InSceneOrder(*client_, filter);
      if (ended.ok() && static_cast<int>(ended->size()) >= expected) return absl::OkStatus();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return absl::DeadlineExceededError("episode on " + arm + " did not end within " +
                                       std::to_string(timeout_s) + " s");
  }

  const ExperimentOptions& options_;
  std::string build_dir_;
  Progress* progress_;
  Tokens tokens_;
  std::string server_address_;
  std::string trainer_address_;
  std::unique_ptr<ChildProcess> server_;
  std::unique_ptr<ChildProcess> trainer_;
  std::vector<std::unique_ptr<ChildProcess>> arms_;
  std::unique_ptr<client::ServerClient> client_;
  std::optional<double> console_decay_rate_;
};

drc::v1::EpisodeFilter LabelFilter(const std::string& task, const std::string& label) {
  drc::v1::EpisodeFilter filter;
  filter.set_task(task);
  filter.set_label(label);
  filter.set_ended_only(true);
  return filter;
}

std::vector<std::string> Ids(const std::vector<drc::v1::EpisodeSummary>& episodes) {
  std::vector<std::string> ids;
  for (const drc::v1::EpisodeSummary& e : episodes) ids.push_back(e.episode_id());
  return ids;
}

// The expert's pedal time per task phase, summed over the consoles' summaries and their arms.
json PedalHeldByPhase(const std::vector<json>& summaries) {
  std::map<std::string, double> total;
  for (const json& summary : summaries) {
    if (!summary.contains("arms")) continue;
    for (const auto& [arm, entry] : summary["arms"].items()) {
      if (!entry.contains("pedal_held_sim_s_by_phase")) continue;
      for (const auto& [phase, seconds] : entry["pedal_held_sim_s_by_phase"].items()) {
        total[phase] += seconds.get<double>();
      }
    }
  }
  return total;
}

// Score per scene seed of a phase's episodes (the pairing key across phases).
json ScoresByScene(const std::vector<drc::v1::EpisodeSummary>& episodes) {
  json scores = json::object();
  for (const drc::v1::EpisodeSummary& e : episodes) scores[std::to_string(e.seed())] = e.score();
  return scores;
}

// How many of the episodes ended with each failure cause (docs/simulation.md, "Failure
// taxonomy"); full successes are not counted, an unknown cause counts as "unknown".
json FailureCounts(const std::vector<drc::v1::EpisodeSummary>& episodes) {
  json counts = json::object();
  for (const drc::v1::EpisodeSummary& e : episodes) {
    if (e.score() >= 1.0) continue;
    const std::string cause = e.failure().empty() ? "unknown" : e.failure();
    counts[cause] = counts.value(cause, 0) + 1;
  }
  return counts;
}

// Success of the ended episodes with this label: full successes out of trials with their 95 %
// Wilson interval, the mean score (the paper's success rate) and each scene's score.
absl::StatusOr<json> Success(client::ServerClient& client, const std::string& task,
                             const std::string& label, const std::string& object) {
  drc::v1::EpisodeFilter filter = LabelFilter(task, label);
  if (!object.empty()) filter.set_object(object);
  DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes, InSceneOrder(client, filter));
  double sum = 0.0;
  int full = 0;
  for (const drc::v1::EpisodeSummary& e : episodes) {
    sum += e.score();
    full += e.score() >= 1.0;
  }
  const int trials = static_cast<int>(episodes.size());
  const double n = static_cast<double>(trials);
  const stats::Interval interval = stats::WilsonInterval(full, trials);
  return json{{"trials", trials},
              {"successes", full},
              {"interval95", {interval.low, interval.high}},
              {"mean_score", n > 0 ? sum / n : 0.0},
              {"full_success_fraction", n > 0 ? full / n : 0.0},
              {"scores_by_scene", ScoresByScene(episodes)},
              {"failures", FailureCounts(episodes)},
              {"label", label}};
}

// Intervention rate of the labelled episodes, from the server's stats and recomputed here from
// every stored step (the two must agree; the CI test checks it).
absl::StatusOr<json> Intervention(client::ServerClient& client, const std::string& task,
                                  const std::string& label) {
  DRC_ASSIGN_OR_RETURN(drc::v1::GetStatsResponse stats, client.GetStats(LabelFilter(task, label)));
  DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes,
                       InSceneOrder(client, LabelFilter(task, label)));
  std::vector<double> rates;
  // Why a rate is what it is: held steps whose offset hit the arm's cap (a nudge cannot reach
  // further), and how the corrected episodes ended.
  int held_total = 0, held_at_cap = 0;
  // Each press's length in steps (a run of pedal-held steps): a short touch against a long
  // struggle (docs/console.md, drc_patience_s).
  std::vector<int> press_steps;
  // Intervention steps per scene (the pairing key), and those the operator drove as takeover
  // inside the episode (under DRC: corrections escalated to absolute).
  json steps_by_scene = json::object();
  int takeover_total = 0;
  double score_sum = 0.0;
  for (const drc::v1::EpisodeSummary& e : episodes) {
    DRC_ASSIGN_OR_RETURN(drc::v1::GetEpisodeResponse full,
                         client.GetEpisode(e.episode_id(), /*include_images=*/false));
    int held = 0, run = 0;
    for (const drc::v1::StepRecord& step : full.steps()) {
      held += step.pedal_held();
      if (step.pedal_held()) {
        ++run;
      } else if (run > 0) {
        press_steps.push_back(run);
        run = 0;
      }
      held_at_cap += step.pedal_held() && (step.safety().offset_translation_clamped() ||
                                           step.safety().offset_rotation_clamped());
    }
    if (run > 0) press_steps.push_back(run);
    held_total += held;
    takeover_total += static_cast<int>(e.takeover_steps());
    steps_by_scene[std::to_string(e.seed())] = held;
    score_sum += e.score();
    rates.push_back(full.steps_size() > 0 ? static_cast<double>(held) / full.steps_size() : 0.0);
  }
  const stats::MeanStd rate = stats::MeanAndSampleStd(rates);
  std::sort(press_steps.begin(), press_steps.end());
  const auto press_quantile = [&](double q) {
    return press_steps.empty() ? 0 : press_steps[static_cast<size_t>(q * (press_steps.size() - 1))];
  };
  constexpr int kLongPressSteps = 30;  // 3 s at the arms' 10 Hz: the expert's drc patience
  int held_in_long_presses = 0;
  for (int steps : press_steps) held_in_long_presses += steps > kLongPressSteps ? steps : 0;
  json out = {{"label", label},
              {"episodes", rates.size()},
              {"presses", press_steps.size()},
              {"press_steps_median", press_quantile(0.5)},
              {"press_steps_p90", press_quantile(0.9)},
              {"held_in_presses_over_3s_fraction",
               held_total > 0 ? static_cast<double>(held_in_long_presses) / held_total : 0.0},
              {"from_steps_mean", rate.mean},
              {"from_steps_std", rate.std},
              {"rates", rates},
              {"held_at_offset_cap_fraction",
               held_total > 0 ? static_cast<double>(held_at_cap) / held_total : 0.0},
              {"mean_score", rates.empty() ? 0.0 : score_sum / rates.size()},
              {"intervention_steps", held_total},
              {"takeover_steps", takeover_total},
              {"intervention_steps_by_scene", steps_by_scene},
              {"failures", FailureCounts(episodes)},
              {"scores_by_scene", ScoresByScene(episodes)}};
  if (stats.intervention_size() > 0) {
    out["server_mean"] = stats.intervention(0).mean_rate();
    out["server_std"] = stats.intervention(0).std_rate();
  }
  return out;
}

class Protocol {
 public:
  Protocol(const ExperimentOptions& options, Fleet& fleet, Progress& progress)
      : options_(options), fleet_(fleet), progress_(progress) {}

  absl::Status RunTask(const std::string& task, json& out) {
    DRC_ASSIGN_OR_RETURN(std::vector<std::string> arms, fleet_.StartArms(task));
    arms_ = arms;
    task_ = task;
    // Each task learns from its own episodes only.
    demo_ids_.clear();
    corrected_ids_.clear();
    const bool harvest = task == "harvest";
    const int eval_trials = harvest ? options_.eval_trials_harvest : options_.eval_trials_wipe;
    const std::string object = harvest ? "raspberry" : "stain";
    uint64_t seed = options_.seed * 100000 + (harvest ? 0 : 50000);

    // 1. Demonstrations by teleop, spread over the arms.
    DRC_RETURN_IF_ERROR(Demonstrate(task, object, seed));
    DRC_ASSIGN_OR_RETURN(json demo_quality, Success(fleet_.client(), task, task + "-demo", ""));
    out["demonstrations"] = demo_quality;
    out["corrections"] = options_.CorrectionsFor(task);
    seed += 1000;

    // 2. Pretraining.
    absl::StatusOr<std::string> policy = Train("none", options_.pretrain_epochs, 0, "", out);
    if (!policy.ok()) return policy.status();
    const std::string pretrained = *policy;

    // 3. Rounds: evaluate, compare DRC with absolute on the same policy and scenes, retrain.
    // Scene blocks 10000 apart: every round's evaluation runs on the same scenes (paired across
    // rounds), and DRC, absolute and the uncorrected policy share each round's correction scenes.
    eval_scenes_ = RoundRobinScenes(static_cast<int>(arms_.size()), eval_trials, seed + 10000);
    eval_object_ = object;
    for (int round = 0; round <= options_.rounds; ++round) {
      DRC_ASSIGN_OR_RETURN(
          json success,
          Evaluate(task + "-r" + std::to_string(round) + "-eval-" + object, round, *policy));
      out["success"].push_back(success);
      if (round == options_.rounds) break;
      const uint64_t correction_seed = seed + 20000 + 10000 * static_cast<uint64_t>(round);
      DRC_RETURN_IF_ERROR(CorrectionRound(round, *policy, correction_seed, out));
      if (round == 0 && options_.ablation) {
        DRC_RETURN_IF_ERROR(Ablation(*policy, out));
      }
      const std::string parent = options_.retrain_from == "pretrained" ? pretrained : *policy;
      policy = Train(parent, options_.update_epochs, round + 1, options_.CorrectionsFor(task), out);
      if (!policy.ok()) return policy.status();
    }
    seed += 20000 + 10000 * static_cast<uint64_t>(options_.rounds);

    // 4. Transfer to the unseen fruits (harvest only).
    if (harvest && options_.transfer) {
      DRC_RETURN_IF_ERROR(Transfer(*policy, eval_trials, seed, out));
      seed += 10000;
    }

    // 5. One operator supervising all arms, DRC against absolute.
    if (options_.multi_arm) {
      for (const std::string method : {"drc", "absolute"}) {
        const std::string label = task + "-multi-" + method;
        progress_.Phase(label, options_.multi_arm_episodes_per_arm * options_.arms);
        DRC_ASSIGN_OR_RETURN(std::vector<json> summary,
                             fleet_.RunExpert(arms_, method, options_.multi_arm_episodes_per_arm,
                                              drc::v1::DATASET_TAG_EVALUATION, options_.rounds,
                                              object, label, seed, true));
        // Both methods on the same scenes (the seed is not advanced between them).
        DRC_RETURN_IF_ERROR(fleet_.WaitForUploads(arms_));
        absl::StatusOr<json> success = Success(fleet_.client(), task, label, "");
        absl::StatusOr<json> rate = Intervention(fleet_.client(), task, label);
        if (!success.ok()) return success.status();
        if (!rate.ok()) return rate.status();
        out["multi_arm"][method] = {{"success", *success},
                                    {"intervention", *rate},
                                    {"expert", summary.empty() ? json::object() : summary[0]}};
      }
    }
    return absl::OkStatus();
  }

  // Where DRC wins (issue 13, docs/results): for each rail-settle scale (x the paper's error
  // magnitude), fresh demonstrations and pretraining in that world; then on the same correction
  // scenes the policy alone, absolute, DRC at each half-life, and DRC with the adaptive rate
  // starting from the run's own half-life (--decay-rate). The scenes are the same for every
  // scale (the settle's direction is the same, its size scaled), so everything is paired.
  absl::Status Sweep(const std::string& task, json& out) {
    const bool harvest = task == "harvest";
    const std::string object = harvest ? "raspberry" : "stain";
    const uint64_t seed = options_.seed * 100000 + (harvest ? 0 : 50000) + 70000;
    task_ = task;
    eval_object_ = object;
    for (const double scale : options_.sweep_settle_scales) {
      absl::StatusOr<std::vector<std::string>> arms = fleet_.StartArms(task, scale);
      if (!arms.ok()) return arms.status();
      arms_ = *arms;
      demo_ids_.clear();
      corrected_ids_.clear();
      const std::string prefix = task + "-sweep-x" + Number(scale);
      json entry = {{"settle_scale", scale}};
      DRC_RETURN_IF_ERROR(Demonstrate(prefix, object, seed));
      DRC_ASSIGN_OR_RETURN(std::string policy,
                           Train("none", options_.pretrain_epochs, 0, "", entry));
      const uint64_t scenes_seed = seed + 20000;
      const ArmScenes scenes =
          ExpertScenes(static_cast<int>(arms_.size()), options_.corrections_per_round, scenes_seed);
      DRC_ASSIGN_OR_RETURN(json alone,
                           RunPolicyAlone(prefix + "-uncorrected", 0, policy, object, scenes));
      entry["uncorrected"] = alone;
      auto correct = [&](const std::string& method, const std::string& label) -> absl::Status {
        DRC_ASSIGN_OR_RETURN(json rate, CorrectedPhase(method, label, 0, scenes_seed));
        entry["rows"].push_back(rate);
        return absl::OkStatus();
      };
      DRC_RETURN_IF_ERROR(correct("absolute", prefix + "-absolute"));
      for (const double half_life_s : options_.sweep_half_lives_s) {
        fleet_.SetConsoleDecayRate(core::DecayRateForHalfLife(half_life_s, kArmPeriodS));
        const std::string label = prefix + "-drc-h" + Number(half_life_s);
        absl::Status s = correct("drc", label);
        fleet_.SetConsoleDecayRate(std::nullopt);
        if (!s.ok()) return s;
        entry["rows"].back()["half_life_s"] = half_life_s;
      }
      // The adaptive law lives in the arms: restart them with it (the server pushes the policy
      // they are meant to run when they reconnect).
      arms = fleet_.StartArms(task, scale, /*adaptive_decay=*/true);
      if (!arms.ok()) return arms.status();
      DRC_RETURN_IF_ERROR(fleet_.WaitForPolicyOnArms(arms_, policy));
      DRC_RETURN_IF_ERROR(correct("drc", prefix + "-drc-adaptive"));
      entry["rows"].back()["half_life_s"] = core::DecayHalfLife(options_.decay_rate, kArmPeriodS);
      entry["rows"].back()["adaptive"] = true;
      out["sweep"].push_back(entry);
    }
    return absl::OkStatus();
  }

 private:
  // Runs `policy` (already on every arm) without an operator on `scenes` under `label`.
  absl::StatusOr<json> RunPolicyAlone(const std::string& label, int round,
                                      const std::string& policy, const std::string& object,
                                      const ArmScenes& scenes) {
    int trials = 0;
    for (const auto& arm : scenes) trials += static_cast<int>(arm.size());
    progress_.Phase(label, trials);
    drc::v1::EpisodeCommand command;
    command.set_object(object);
    command.set_dataset_tag(drc::v1::DATASET_TAG_EVALUATION);
    command.set_round(round);
    command.set_method(drc::v1::CORRECTION_METHOD_DRC);
    command.set_label(label);
    command.set_time_limit_s(options_.episode_time_limit_s);  // 0: the task's own
    DRC_RETURN_IF_ERROR(fleet_.RunUncorrected(arms_, scenes, command, task_));
    DRC_ASSIGN_OR_RETURN(json success, Success(fleet_.client(), task_, label, object));
    success["round"] = round;
    success["object"] = object;
    success["policy_version"] = policy;
    progress_.Note("success " + std::to_string(success["successes"].get<int>()) + "/" +
                   std::to_string(trials));
    return success;
  }

  // The evaluation of `policy` on the run's evaluation scenes.
  absl::StatusOr<json> Evaluate(const std::string& label, int round, const std::string& policy) {
    return RunPolicyAlone(label, round, policy, eval_object_, eval_scenes_);
  }

  // Teleop demonstrations by the expert under the label `name`-demo, spread over the arms; they
  // become the task's demonstration set (demo_ids_).
  absl::Status Demonstrate(const std::string& name, const std::string& object, uint64_t seed) {
    const std::string label = name + "-demo";
    progress_.Phase(name + ": demonstrations", options_.demos);
    DRC_ASSIGN_OR_RETURN(std::vector<json> demos, fleet_.RunExpert(arms_, "teleop", options_.demos,
                                                                   drc::v1::DATASET_TAG_DEMO, 0,
                                                                   object, label, seed, false));
    DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes,
                         InSceneOrder(fleet_.client(), LabelFilter(task_, label)));
    demo_ids_ = Ids(episodes);
    return absl::OkStatus();
  }

  // corrections_per_round episodes corrected by the expert with `method` on the scenes of
  // `scenes_seed`, under `label`: their Intervention() row, with the method and where the
  // pedal was held per phase, once every step is stored.
  absl::StatusOr<json> CorrectedPhase(const std::string& method, const std::string& label,
                                      int round, uint64_t scenes_seed) {
    progress_.Phase(label, options_.corrections_per_round);
    DRC_ASSIGN_OR_RETURN(std::vector<json> corrected,
                         fleet_.RunExpert(arms_, method, options_.corrections_per_round,
                                          drc::v1::DATASET_TAG_CORRECTED, round, eval_object_,
                                          label, scenes_seed, false));
    DRC_RETURN_IF_ERROR(fleet_.WaitForUploads(arms_));
    DRC_ASSIGN_OR_RETURN(json rate, Intervention(fleet_.client(), task_, label));
    rate["method"] = method;
    rate["pedal_held_sim_s_by_phase"] = PedalHeldByPhase(corrected);
    return rate;
  }

  // One round's corrections: DRC and absolute by the expert on the same scenes, and the same
  // policy alone on them, for the intervention rates and the corrected-against-uncorrected
  // outcome scene by scene. Every corrected episode joins the candidates the selection reads.
  absl::Status CorrectionRound(int round, const std::string& policy, uint64_t seed, json& out) {
    const std::string prefix = task_ + "-r" + std::to_string(round);
    const ArmScenes scenes =
        ExpertScenes(static_cast<int>(arms_.size()), options_.corrections_per_round, seed);
    DRC_ASSIGN_OR_RETURN(
        json alone, RunPolicyAlone(prefix + "-uncorrected", round, policy, eval_object_, scenes));
    for (const std::string method : {"drc", "absolute"}) {
      const std::string label = prefix + "-" + method;
      DRC_ASSIGN_OR_RETURN(json rate, CorrectedPhase(method, label, round, seed));
      rate["round"] = round;
      rate["policy_version"] = policy;
      rate["uncorrected"] = alone;
      out["intervention"].push_back(rate);
      DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes,
                           InSceneOrder(fleet_.client(), LabelFilter(task_, label)));
      for (const std::string& id : Ids(episodes)) corrected_ids_.push_back(id);
    }
    return absl::OkStatus();
  }

  // Which data teaches: the round-0 policy retrained once per correction mode (and on the
  // demonstrations alone) from round 0's corrections, each evaluated on the evaluation scenes.
  absl::Status Ablation(const std::string& parent, json& out) {
    std::vector<std::pair<std::string, std::string>> modes = {
        {"demos-only", "no corrections: D_P alone, the same update epochs"},
        {"whole", "every step of the DRC episodes (autonomous ones too)"},
        {"interventions", "the DRC episodes' held, decaying and takeover (escalated) steps"},
        {"successful", "whole DRC episodes that succeeded"},
        {"absolute", "the absolute episodes' takeover steps"},
        {"drc+absolute", "held, decaying and takeover steps of both"}};
    for (const auto& [mode, description] : modes) {
      DRC_ASSIGN_OR_RETURN(std::string version,
                           Train(parent, options_.update_epochs, 1, mode, out));
      DRC_ASSIGN_OR_RETURN(json success, Evaluate(task_ + "-ablation-" + mode, 1, version));
      out["ablation"].push_back({{"mode", mode},
                                 {"description", description},
                                 {"policy_version", version},
                                 {"corrected_episodes", last_corrected_episodes_},
                                 {"success", success}});
    }
    return absl::OkStatus();
  }

  // Trains from `parent` ("none": from scratch) on the demonstrations and the corrections `mode`
  // selects ("": none; "demos-only": none), deploys it and returns its version.
  absl::StatusOr<std::string> Train(const std::string& parent, int epochs, int round,
                                    const std::string& mode, json& out) {
    drc::v1::TriggerTrainingRequest request;
    request.set_base_policy_version(parent);
    request.set_task(task_);
    for (const std::string& id : demo_ids_) request.mutable_dataset()->add_demo_episode_ids(id);
    const bool with_corrections = !mode.empty() && mode != "demos-only";
    if (with_corrections) {
      for (const std::string& id : corrected_ids_) {
        request.mutable_dataset()->add_corrected_episode_ids(id);
      }
      DRC_ASSIGN_OR_RETURN(drc::v1::CorrectionSelection selection,
                           convert::CorrectionSelectionNamed(mode));
      selection.set_exclude_before_press_steps(
          static_cast<uint32_t>(options_.exclude_before_press_steps));
      selection.set_relabel_before_press_steps(
          static_cast<uint32_t>(options_.relabel_before_press_steps));
      *request.mutable_config()->mutable_corrections() = selection;
    }
    request.mutable_config()->set_model(options_.model);
    DRC_ASSIGN_OR_RETURN(drc::v1::TrainingConfig::Mixing mixing,
                         convert::MixingNamed(options_.mixing));
    request.mutable_config()->set_mixing(mixing);
    request.mutable_config()->set_action_frame(options_.action_frame);
    request.mutable_config()->set_epochs(static_cast<uint32_t>(epochs));
    const uint64_t training_seed =
        round == 0 ? options_.seed : options_.update_seed.value_or(options_.seed);
    request.mutable_config()->set_seed(training_seed + static_cast<uint64_t>(round));
    request.set_deploy_on_success(true);
    progress_.Phase(
        task_ + ": train round " + std::to_string(round) + (mode.empty() ? "" : " (" + mode + ")"),
        epochs);
    DRC_ASSIGN_OR_RETURN(drc::v1::TrainingJob job, fleet_.client().TriggerTraining(request));
    int last_reported = -1;
    absl::StatusOr<drc::v1::TrainingJob> done =
        fleet_.client().WatchJob(job.job_id(), 3600.0, [&](const drc::v1::TrainingJob& update) {
          const int epoch = static_cast<int>(update.progress().epoch());
          if (epoch >= last_reported + std::max(1, epochs / 10)) {
            last_reported = epoch;
            char line[96];
            std::snprintf(line, sizeof(line), "epoch %d loss %.4f eta %.0f s", epoch,
                          update.progress().loss(), update.progress().eta_s());
            progress_.Note(line);
          }
        });
    if (!done.ok()) return done.status();
    if (done->state() != drc::v1::JOB_STATE_SUCCEEDED) {
      return absl::InternalError("training job " + done->job_id() + " failed: " + done->error());
    }
    const std::string version = done->result_policy_version();
    DRC_RETURN_IF_ERROR(fleet_.WaitForPolicyOnArms(arms_, version));
    last_corrected_episodes_ = done->dataset().corrected_episode_ids_size();
    out["policies"].push_back(
        {{"round", round},
         {"version", version},
         {"parent", parent},
         {"corrections", mode},
         {"job_id", done->job_id()},
         {"epochs", epochs},
         {"demo_episodes", demo_ids_.size()},
         {"corrected_episodes", last_corrected_episodes_},
         {"final_loss", done->progress().loss()},
         {"train_seconds", (done->finished_ns() - done->started_ns()) / 1e9}});
    progress_.Note("policy " + version + " on every arm");
    return version;
  }

  absl::Status Transfer(const std::string& policy, int trials, uint64_t seed, json& out) {
    const std::vector<std::string> objects = {"raspberry", "orange_tomato", "green_tomato"};
    json& transfer = out["transfer"];
    // Each fruit has its scenes, the same for every policy evaluated on it (paired).
    const uint64_t scenes_seed = seed;
    auto evaluate_all = [&](const std::string& version, const std::string& name) -> absl::Status {
      for (size_t i = 0; i < objects.size(); ++i) {
        const std::string& object = objects[i];
        const ArmScenes scenes =
            RoundRobinScenes(static_cast<int>(arms_.size()), trials, scenes_seed + 1000 * i);
        DRC_ASSIGN_OR_RETURN(json success,
                             RunPolicyAlone(task_ + "-transfer-" + name + "-" + object,
                                            options_.rounds, version, object, scenes));
        transfer[name][object] = success;
      }
      return absl::OkStatus();
    };
    seed += 1000 * objects.size();
    if (absl::Status s = evaluate_all(policy, "round" + std::to_string(options_.rounds)); !s.ok()) {
      return s;
    }
    const std::vector<std::string> base_corrections = corrected_ids_;
    for (const std::string object : {"green_tomato", "orange_tomato"}) {
      const std::string label = task_ + "-transfer-corrections-" + object;
      progress_.Phase(label, options_.transfer_corrections);
      DRC_ASSIGN_OR_RETURN(std::vector<json> corrected,
                           fleet_.RunExpert(arms_, "drc", options_.transfer_corrections,
                                            drc::v1::DATASET_TAG_CORRECTED, options_.rounds, object,
                                            label, seed, false));
      seed += 1000;
      DRC_ASSIGN_OR_RETURN(std::vector<drc::v1::EpisodeSummary> episodes,
                           InSceneOrder(fleet_.client(), LabelFilter(task_, label)));
      corrected_ids_ = base_corrections;
      for (const std::string& id : Ids(episodes)) corrected_ids_.push_back(id);
      DRC_ASSIGN_OR_RETURN(std::string adapted,
                           Train(policy, options_.update_epochs, options_.rounds + 1,
                                 options_.CorrectionsFor(task_), out));
      DRC_RETURN_IF_ERROR(evaluate_all(adapted, "adapted-" + object));
    }
    corrected_ids_ = base_corrections;
    return absl::OkStatus();
  }

  const ExperimentOptions& options_;
  Fleet& fleet_;
  Progress& progress_;
  std::string task_;
  std::vector<std::string> arms_;
  std::vector<std::string> demo_ids_;
  // Every corrected episode of the task so far (DRC and absolute); the selection picks.
  std::vector<std::string> corrected_ids_;
  ArmScenes eval_scenes_;
  std::string eval_object_;
  int last_corrected_episodes_ = 0;
};

}  // namespace

std::string ExperimentOptions::CorrectionsFor(const std::string& task) const {
  return convert::CorrectionModeFor(corrections, task);
}

void ExperimentOptions::ApplyQuick(const std::function<bool(const std::string& flag)>& given) {
  auto set = [&](const char* flag, auto& field, auto quick_value) {
    if (!given || !given(flag)) field = quick_value;
  };
  set("--demonstrations", demos, 3);
  set("--rounds", rounds, 1);
  set("--corrections-per-round", corrections_per_round, 3);
  eval_trials_harvest = 3;
  eval_trials_wipe = 3;
  set("--pretrain-epochs", pretrain_epochs, 20);
  set("--update-epochs", update_epochs, 10);
  transfer_corrections = 3;
  multi_arm_episodes_per_arm = 1;
  // Its barely trained policies run to the time limit: 600 steps per episode made --quick take
  // 166 s; 300 still leave a demonstration (about 110 steps) the time to finish.
  set("--episode-time-limit-s", episode_time_limit_s, 30.0);
}

absl::Status ExperimentOptions::Validate() const {
  if (arms < 1 || arms > 8) return absl::InvalidArgumentError("--arms must be 1..8");
  for (const std::string& flag : expert_flags) {
    const size_t equals = flag.find('=');
    const bool name_ok = equals != std::string::npos && equals > 0 &&
                         std::all_of(flag.begin(), flag.begin() + equals, [](char c) {
                           return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
                         });
    if (!name_ok || equals + 1 == flag.size()) {
      return absl::InvalidArgumentError(
          "--expert takes NAME=VALUE (drc-console's --expert-NAME "
          "VALUE, e.g. handle-range-m=0.15), not '" +
          flag + "'");
    }
  }
  if (clock != "lockstep" && clock != "wall") {
    return absl::InvalidArgumentError("--clock must be lockstep or wall, not '" + clock + "'");
  }
  if (!(time_scale > 0 && time_scale <= 40)) {
    return absl::InvalidArgumentError(
        "--time-scale must be in (0, 40] (the console sends at most 1 kHz, 25 Hz of simulated "
        "time)");
  }
  for (const std::string& task : tasks) {
    if (task != "harvest" && task != "wipe") {
      return absl::InvalidArgumentError("--task must be harvest or wipe, not '" + task + "'");
    }
  }
  if (policy_pose != "measured" && policy_pose != "uncorrected") {
    return absl::InvalidArgumentError("--policy-pose must be measured or uncorrected, not '" +
                                      policy_pose + "'");
  }
  if (corrections != kPerTaskCorrections && !convert::CorrectionSelectionNamed(corrections).ok()) {
    return absl::InvalidArgumentError("--corrections '" + corrections.substr(0, 32) + "' is not " +
                                      kPerTaskCorrections + ", " +
                                      convert::CorrectionSelectionChoices());
  }
  if (action_frame != "base" && action_frame != "gripper") {
    return absl::InvalidArgumentError("--action-frame must be base or gripper, not '" +
                                      action_frame + "'");
  }
  if (retrain_from != "previous" && retrain_from != "pretrained") {
    return absl::InvalidArgumentError("--retrain-from must be previous or pretrained, not '" +
                                      retrain_from + "'");
  }
  if (demos < 1 || rounds < 0 || corrections_per_round < 1 || pretrain_epochs < 1 ||
      update_epochs < 1) {
    return absl::InvalidArgumentError("protocol sizes must be positive");
  }
  return absl::OkStatus();
}

absl::Status RunExperiment(const ExperimentOptions& options) {
  DRC_RETURN_IF_ERROR(options.Validate());
  fs::create_directories(fs::path(options.out_dir) / "logs");
  const std::string build_dir = options.build_dir.empty() ? BuildDirOfSelf() : options.build_dir;
  Progress progress;
  const auto started = Clock::now();
  json results;
  results["options"] = {{"quick", options.quick},
                        {"seed", options.seed},
                        {"update_seed", options.update_seed.value_or(options.seed)},
                        {"clock", options.clock},
                        {"time_scale", options.time_scale},
                        {"tasks", options.tasks},
                        {"arms", options.arms},
                        {"demos", options.demos},
                        {"rounds", options.rounds},
                        {"corrections_per_round", options.corrections_per_round},
                        {"eval_trials_harvest", options.eval_trials_harvest},
                        {"eval_trials_wipe", options.eval_trials_wipe},
                        {"pretrain_epochs", options.pretrain_epochs},
                        {"update_epochs", options.update_epochs},
                        {"transfer_corrections", options.transfer_corrections},
                        {"multi_arm_episodes_per_arm", options.multi_arm_episodes_per_arm},
                        {"episode_time_limit_s", options.episode_time_limit_s},
                        {"model", options.model},
                        {"decay_rate", options.decay_rate},
                        {"decay_half_life_s", core::DecayHalfLife(options.decay_rate, kArmPeriodS)},
                        {"policy_pose", options.policy_pose},
                        {"chunk_blend_steps", options.chunk_blend_steps},
                        {"corrections", options.corrections},
                        {"exclude_before_press_steps", options.exclude_before_press_steps},
                        {"relabel_before_press_steps", options.relabel_before_press_steps},
                        {"mixing", options.mixing},
                        {"action_frame", options.action_frame},
                        {"retrain_from", options.retrain_from},
                        {"ablation", options.ablation},
                        {"transfer", options.transfer},
                        {"multi_arm", options.multi_arm},
                        {"sweep", options.sweep},
                        {"expert", options.expert_flags}};
  if (options.sweep) {
    results["options"]["sweep_settle_scales"] = options.sweep_settle_scales;
    results["options"]["sweep_half_lives_s"] = options.sweep_half_lives_s;
  }
  results["paper"] = PaperFigures();
  DRC_RETURN_IF_ERROR(CheckExpertFlags(options.expert_flags, build_dir));
  Fleet fleet(options, build_dir, &progress);
  DRC_RETURN_IF_ERROR(fleet.StartHub());
  Protocol protocol(options, fleet, progress);
  for (const std::string& task : options.tasks) {
    json& out = results["tasks"][task];
    absl::Status status = options.sweep ? protocol.Sweep(task, out) : protocol.RunTask(task, out);
    results["duration_s"] = std::chrono::duration<double>(Clock::now() - started).count();
    WriteJson(results, fleet.Path("results.json"));
    if (!status.ok()) return status;
  }
  progress.Phase("report", 1);
  DRC_RETURN_IF_ERROR(WriteReport(results, options.out_dir));
  progress.Step("wrote " + fleet.Path("report.md"));
  return absl::OkStatus();
}

}  // namespace drc::experiment
