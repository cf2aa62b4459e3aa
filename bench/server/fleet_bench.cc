// fleet_bench: drc-server as a fleet deploys it, every party in its own process on 127.0.0.1.
// The driver starts the real drc-server, N arm processes and one console process (this program
// again, with --role), and measures:
//  1. console -> server -> arm one-way latency of pedal inputs sent at --input-hz to one arm at a
//     time (the operator attends one arm; it turns to the next every 2 s; its view carries that
//     arm's camera frames), while every arm streams telemetry at 20 Hz with two 14 KiB camera
//     frames at 2 Hz, and a step at 10 Hz, as drc-arm does by default; beside it, from the
//     server's routing histogram, how much of that time the server itself held each input, and
//     the CPU each party used meanwhile (drc-server, the console, the arms together);
//  2. in the same run the floor: a gRPC ping-pong between two processes over the same API
//     (ArmLink's bidirectional stream, callback server, the fake arm's synchronous client with a
//     reader thread), whose round trip crosses the same two one-way hops an input does, once
//     while the fleet streams (the same host load) and once on the idle host; ratios printed;
//  3. durable step ingest through ArmLink, every arm sending 50-step batches as fast as the
//     server's acks allow (at most 800 steps unacknowledged per arm);
//  Throughout, /metrics is scraped every 200 ms for the largest arm-link queue and store-writer
//  queue seen in each phase (queues that must not grow under a steady load).
//  4. drc-server's own RSS (/proc/PID/status) at start, after warm-up (1-3; read at the end
//     of the ingest and again once the server is idle) and, idle, after each
//     of --hours hour-equivalents of the fleet's traffic (per arm 36,000 steps and 72,000 telemetry
//     messages; one operator's 360,000 inputs, pressing a fifth of the hour at 500 Hz), sent as
//     fast as the server takes them; beside each, where the memory is (malloc's bytes in use and
//     kept, SQLite's, the heap trims' count and duration, from /metrics).
//
//   fleet_bench [--arms 8] [--input-hz 500] [--seconds 10] [--ingest-seconds 5] [--hours 1]
//               [--realtime-priority 0] [--server-arg=--heap-trim-period-s=0 ...]
//
// --realtime-priority N runs every process's input path at SCHED_FIFO N, as a deployment with
// drc-server --realtime-priority and drc-arm --realtime-priority does: drc-server gets the
// flag, and the arm, console and floor processes (started by this driver, which switches itself
// first) inherit the policy. The floor runs at the same priority as drc, so the ratio compares
// like with like.
//
// The arms and the console share the machine with the server (2 cores here): the figures are a
// deployment on one host, not the server alone.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/child_process.h"
#include "common/lock_checks.h"
#include "common/scheduling.h"
#include "tests/server/fake_clients.h"

namespace {

namespace fs = std::filesystem;
using drc::common::ChildProcess;
using drc::testing::FakeArm;
using drc::testing::FakeConsole;
using drc::testing::MakeStep;
using drc::testing::NowNs;

constexpr char kArmToken[] = "fleet-arm-token";
constexpr char kOperatorToken[] = "fleet-operator";
// About the size of the simulated cameras' 320 x 240 JPEG frames.
constexpr size_t kJpegBytes = 14 * 1024;

std::shared_ptr<grpc::Channel> Dial(int port) {
  grpc::ChannelArguments args;
  args.SetInt("grpc.use_local_subchannel_pool", 1);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials(), args);
}

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()))];
}

// A process's resident memory, MiB: all of it (VmRSS) and its anonymous part (heap, stacks;
// the rest is mapped files: the binary, libraries, SQLite's shared WAL index).
struct Rss {
  double total_mib = 0.0;
  double anon_mib = 0.0;
};

Rss ReadRss(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  Rss rss;
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss.total_mib = std::atof(line.c_str() + 6) / 1024.0;
    if (line.rfind("RssAnon:", 0) == 0) rss.anon_mib = std::atof(line.c_str() + 8) / 1024.0;
  }
  return rss;
}

// User + system clock ticks of `pid` (/proc/PID/stat); 0 once it is gone. The benchmark adds
// these up per party rather than reading the host's totals in /proc/stat, which on this VM
// disagreed with the processes' sum (5 % of 2 cores against 22 % of one core).
uint64_t ReadProcessCpu(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Fields after the command name (which may hold spaces) in parentheses: state is field 3,
  // utime and stime are fields 14 and 15.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(stat.substr(close + 2));
  std::string field;
  uint64_t utime = 0, stime = 0;
  for (int k = 3; k <= 15 && fields >> field; ++k) {
    if (k == 14) utime = std::strtoull(field.c_str(), nullptr, 10);
    if (k == 15) stime = std::strtoull(field.c_str(), nullptr, 10);
  }
  return utime + stime;
}

// Who used the CPU between Start() and Report(): drc-server, the console and all arms together,
// each as % of one core.
class CpuWatch {
 public:
  CpuWatch(pid_t server, pid_t console, std::vector<pid_t> arms)
      : pids_{server, console}, arms_(std::move(arms)) {
    pids_.insert(pids_.end(), arms_.begin(), arms_.end());
  }
  void Start() {
    before_ = Read();
    start_ = std::chrono::steady_clock::now();
  }
  std::string Report() const {
    const std::vector<uint64_t> after = Read();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
    // A process gone meanwhile (reads 0) counts nothing.
    const auto used = [&](size_t k) {
      return after[k] > before_[k] ? static_cast<double>(after[k] - before_[k]) : 0.0;
    };
    const auto core_pct = [&](double ticks) { return 100.0 * ticks / ticks_per_s / seconds; };
    double arms = 0.0;
    for (size_t k = 2; k < after.size(); ++k) arms += used(k);
    return absl::StrFormat(
        "CPU (%% of one core; %ld cores): drc-server %.0f %%, console %.0f %%, %zu arms %.0f %%",
        sysconf(_SC_NPROCESSORS_ONLN), core_pct(used(0)), core_pct(used(1)), arms_.size(),
        core_pct(arms));
  }

 private:
  std::vector<uint64_t> Read() const {
    std::vector<uint64_t> ticks;
    for (pid_t pid : pids_) ticks.push_back(ReadProcessCpu(pid));
    return ticks;
  }
  std::vector<pid_t> pids_;
  std::vector<pid_t> arms_;
  std::vector<uint64_t> before_;
  std::chrono::steady_clock::time_point start_;
};

// One scrape of drc-server's /metrics on 127.0.0.1:port (HTTP/1.0; empty on any failure).
std::string Scrape(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  timeval timeout{.tv_sec = 1, .tv_usec = 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0) {
    const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
      char buffer[8192];
      for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) response.append(buffer, n);
    }
  }
  ::close(fd);
  return response;
}

// The value of an unlabelled gauge in a Prometheus text exposition (-1 when absent).
double GaugeValue(const std::string& exposition, const std::string& name) {
  const size_t at = exposition.find("\n" + name + " ");
  return at == std::string::npos ? -1.0 : std::atof(exposition.c_str() + at + name.size() + 2);
}

// drc-server's routing histogram from one /metrics exposition: the cumulative count of inputs
// whose arrival-to-hand-off time (OnReadDone to the arm stream's write) was at most each bound,
// in seconds (+Inf last). Empty when absent.
std::vector<std::pair<double, double>> RoutingBuckets(const std::string& exposition) {
  const std::string prefix = "\ndrc_routing_latency_seconds_bucket{le=\"";
  std::vector<std::pair<double, double>> buckets;
  for (size_t at = exposition.find(prefix); at != std::string::npos;
       at = exposition.find(prefix, at + 1)) {
    const char* bound = exposition.c_str() + at + prefix.size();
    const size_t close = exposition.find("} ", at);
    if (close == std::string::npos) break;
    const double le = std::strncmp(bound, "+Inf", 4) == 0 ? HUGE_VAL : std::atof(bound);
    buckets.emplace_back(le, std::atof(exposition.c_str() + close + 2));
  }
  return buckets;
}

// The server's own share of the inputs routed between two scrapes: the fraction of them handed
// to the arm's stream within each bound. What the arm measures beyond it is the two gRPC hops
// (the console's write, the server's read and write paths, the arm's read) and the scheduling of
// the three processes.
std::string RoutingShare(const std::string& before, const std::string& after) {
  const std::vector<std::pair<double, double>> a = RoutingBuckets(before);
  const std::vector<std::pair<double, double>> b = RoutingBuckets(after);
  if (a.size() != b.size() || b.empty()) return "no routing histogram on /metrics";
  const double routed = b.back().second - a.back().second;
  std::string out = absl::StrCat("drc-server's own part (input arrival -> hand-off to the arm's ",
                                 "stream), ", routed, " inputs:");
  for (size_t k = 0; k + 1 < b.size(); ++k) {
    if (b[k].first < 5e-5) continue;  // finer than the latencies it is read beside
    char item[48];
    std::snprintf(item, sizeof(item), "%s <= %.0f us %.2f %%", out.back() == ':' ? "" : ",",
                  b[k].first * 1e6,
                  routed > 0 ? 100.0 * (b[k].second - a[k].second) / routed : 0.0);
    out += item;
  }
  return out;
}

// Where drc-server's memory is, from its /metrics (sampled there every second): malloc's bytes in
// use, the freed bytes its arenas keep, SQLite's share of the bytes in use, and the longest hold
// of malloc's locks by the periodic trim.
std::string MemoryBreakdown(int metrics_port) {
  const std::string text = Scrape(metrics_port);
  const auto mib = [&](const char* gauge) { return GaugeValue(text, gauge) / (1024.0 * 1024.0); };
  const double trims = GaugeValue(text, "drc_heap_trim_seconds_count");
  char line[240];
  std::snprintf(line, sizeof(line),
                "heap in use %.1f MiB (SQLite %.1f), freed but kept %.1f MiB; %.0f trims gave "
                "%.1f MiB back, mean %.2f ms, longest %.2f ms",
                mib("drc_heap_in_use_bytes"), mib("drc_sqlite_memory_bytes"),
                mib("drc_heap_free_bytes"), std::max(0.0, trims),
                std::max(0.0, mib("drc_heap_trimmed_bytes_total")),
                trims > 0 ? 1e3 * GaugeValue(text, "drc_heap_trim_seconds_sum") / trims : 0.0,
                1e3 * GaugeValue(text, "drc_heap_trim_seconds_max"));
  return line;
}

// Scrapes the server's queue gauges every 200 ms while alive and keeps the largest values: a
// queue that grows under a steady load shows as a maximum that rises with the phase's length.
class QueueWatch {
 public:
  explicit QueueWatch(int metrics_port)
      : thread_([this, metrics_port] {
          drc::common::UseNormalPriority();  // the watcher is not part of the input path
          while (!stop_) {
            const std::string text = Scrape(metrics_port);
            {
              std::lock_guard<std::mutex> lock(mu_);
              arm_link_max_ =
                  std::max(arm_link_max_, GaugeValue(text, "drc_arm_link_queued_messages_max"));
              writer_max_ = std::max(writer_max_, GaugeValue(text, "drc_writer_queued_weight"));
              ++scrapes_;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
          }
        }) {}
  ~QueueWatch() {
    stop_ = true;
    thread_.join();
  }
  std::string Report() {
    std::lock_guard<std::mutex> lock(mu_);
    return absl::StrCat("largest queues (", scrapes_, " scrapes of /metrics): arm link ",
                        arm_link_max_, " messages, store writer ", writer_max_, " steps/events");
  }

 private:
  std::atomic<bool> stop_{false};
  std::mutex mu_;
  double arm_link_max_ = -1.0;
  double writer_max_ = -1.0;
  int scrapes_ = 0;
  std::thread thread_;  // last: it starts once the members above exist
};

// drc-server's RSS once it is idle: its store writer drained (its queue gauge 0 on two scrapes
// a second apart, the metrics being sampled every second) and then two more seconds, past the
// next periodic heap trim (drc-server --heap-trim-period-s, 1 s by default). Read so both
// before and after the hour-equivalents, the comparison is between two idle servers, not
// between one still writing the last phase's steps and one at rest. Gives up waiting for the
// writer after 30 s (the reading then says so).
struct IdleRss {
  Rss rss;
  bool drained = false;  // false: the writer still had work after 30 s
  const char* WriterState() const {
    return drained ? "store writer drained" : "store writer NOT drained after 30 s";
  }
};
IdleRss SettledRss(pid_t pid, int metrics_port) {
  int idle_scrapes = 0;
  for (int tries = 0; tries < 30 && idle_scrapes < 2; ++tries) {
    const double queued = GaugeValue(Scrape(metrics_port), "drc_writer_queued_weight");
    idle_scrapes = queued == 0.0 ? idle_scrapes + 1 : 0;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  return {ReadRss(pid), idle_scrapes >= 2};
}

// ---- Child roles ---------------------------------------------------------------------------

// An arm: streams as drc-arm does, records the one-way latency of every pedal input.
int RunArm(int port, const std::string& arm_id, const std::string& mode, int round, double seconds,
           const std::string& out_path) {
  FakeArm arm(Dial(port), kArmToken, arm_id);
  std::vector<double> latency_us;
  latency_us.reserve(static_cast<size_t>(seconds * 1000) + 1024);
  std::mutex latency_mu;
  arm.set_on_input([&](const drc::v1::OperatorInput& in) {
    if (in.stamp_ns() == 0 || !in.pedal()) return;
    const double us = (NowNs() - in.stamp_ns()) * 1e-3;
    std::lock_guard<std::mutex> lock(latency_mu);
    latency_us.push_back(us);
  });
  if (!arm.Connect().ok()) {
    std::fprintf(stderr, "%s: no connection\n", arm_id.c_str());
    return 1;
  }
  std::printf("ready\n");
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  uint64_t sent = 0;
  if (mode == "stream") {
    // drc-arm's defaults: telemetry at 20 Hz, its two 320 x 240 camera frames in it at 2 Hz.
    std::vector<drc::v1::CameraFrame> frames(2);
    for (size_t c = 0; c < frames.size(); ++c) {
      frames[c].set_camera(c == 0 ? "wrist" : "top");
      frames[c].set_width_px(320);
      frames[c].set_height_px(240);
      frames[c].set_jpeg(std::string(kJpegBytes, static_cast<char>(0x55 + c)));
    }
    uint32_t step = 0;
    for (int tick = 0; std::chrono::steady_clock::now() < end; ++tick) {
      arm.SendTelemetry(NowNs(), tick % 10 == 0 ? frames : std::vector<drc::v1::CameraFrame>{});
      if (tick % 2 == 0) {
        arm.SendSteps(step, {MakeStep(arm_id + "-stream", step, false)});
        ++step;
      }
      std::this_thread::sleep_until(start + std::chrono::milliseconds(50) * (tick + 1));
    }
  } else {
    // ingest: as fast as acks allow; hour: a fixed amount, telemetry interleaved.
    // Telemetry goes on at 20 Hz while the arm waits for acks, as drc-arm's does: the server
    // closes a stream that is silent for a second.
    const bool hour = mode == "hour";
    uint32_t episode = 0, step = 0;
    auto last_telemetry = start;
    const auto keep_alive = [&] {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_telemetry < std::chrono::milliseconds(50)) return;
      arm.SendTelemetry(NowNs());
      last_telemetry = now;
    };
    while (hour ? sent < 36000 : std::chrono::steady_clock::now() < end) {
      if (!arm.connected()) {
        std::fprintf(stderr, "%s: the server closed the stream\n", arm_id.c_str());
        return 1;
      }
      keep_alive();
      if (!arm.WaitFor([&] { return arm.acked_locked().size() + 800 >= sent; }, 0.05)) continue;
      std::vector<drc::v1::StepRecord> batch;
      for (int k = 0; k < 50; ++k) {
        batch.push_back(
            MakeStep(absl::StrCat(arm_id, "-", mode, round, "-", episode), step, k % 5 == 0));
        if (++step == 600) {
          step = 0;
          ++episode;
        }
      }
      arm.SendSteps(sent, batch);
      sent += 50;
      if (hour) {
        for (int t = 0; t < 100; ++t) arm.SendTelemetry(NowNs());
      }
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (arm.connected() && std::chrono::steady_clock::now() < give_up &&
           !arm.WaitFor([&] { return arm.acked_locked().size() >= sent; }, 0.05)) {
      keep_alive();
    }
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ofstream out(out_path);
  {
    std::lock_guard<std::mutex> lock(latency_mu);
    for (double us : latency_us) out << us << "\n";
  }
  std::printf("done acked %zu elapsed %.3f\n", arm.acked().size(), elapsed);
  std::fflush(stdout);
  return 0;
}

// The operator: pedal inputs to one arm at a time at `hz` for `seconds`, or `flood` inputs as
// fast as the stream takes them.
int RunConsole(int port, int arms, double hz, double seconds, int flood) {
  FakeConsole console(Dial(port), kOperatorToken);
  // As the live view: frames of the arm it drives.
  if (!console.Open("fleet-bench", false, {}, true)) {
    std::fprintf(stderr, "console: no view\n");
    return 1;
  }
  std::printf("ready\n");
  std::fflush(stdout);
  uint64_t seq = 0;
  if (flood > 0) {
    for (int k = 0; k < flood; ++k) {
      ++seq;
      console.SendInput("arm-" + std::to_string(k % arms), k % 3 == 0, 0.001, seq);
    }
  } else {
    const auto start = std::chrono::steady_clock::now();
    const auto period = std::chrono::duration<double>(1.0 / hz);
    const auto per_arm = static_cast<uint64_t>(2.0 * hz);
    for (; std::chrono::steady_clock::now() < start + std::chrono::duration<double>(seconds);) {
      const int target = static_cast<int>((seq / per_arm) % arms);
      ++seq;
      console.SendInput("arm-" + std::to_string(target), true, 0.001 * (seq % 10), seq);
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * seq));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::printf("done sent %llu\n", static_cast<unsigned long long>(seq));
  std::fflush(stdout);
  return 0;
}

// The floor's server: echoes every ArmToServer as a ServerToArm input with the same stamp.
class EchoLink final : public drc::v1::ArmLink::CallbackService {
  grpc::ServerBidiReactor<drc::v1::ArmToServer, drc::v1::ServerToArm>* Connect(
      grpc::CallbackServerContext*) override {
    class Reactor : public grpc::ServerBidiReactor<drc::v1::ArmToServer, drc::v1::ServerToArm> {
     public:
      Reactor() { StartRead(&in_); }
      void OnReadDone(bool ok) override {
        if (!ok) {
          Finish(grpc::Status::OK);
          return;
        }
        out_.Clear();
        out_.mutable_input()->set_pedal(true);
        out_.mutable_input()->set_stamp_ns(in_.telemetry().stamp_ns());
        StartWrite(&out_);
      }
      void OnWriteDone(bool ok) override {
        if (ok) {
          StartRead(&in_);
        } else {
          Finish(grpc::Status::OK);
        }
      }
      void OnDone() override { delete this; }

     private:
      drc::v1::ArmToServer in_;
      drc::v1::ServerToArm out_;
    };
    return new Reactor;
  }
};

int RunEcho() {
  EchoLink service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server) return 1;
  std::printf("listening on 127.0.0.1:%d\n", port);
  std::fflush(stdout);
  server->Wait();
  return 0;
}

// ---- Driver --------------------------------------------------------------------------------

bool WaitForLine(ChildProcess& child, const std::string& word, double timeout_s) {
  return child
             .ReadStdoutUntil(
                 [&](const std::string& text) { return text.find(word) != std::string::npos; },
                 timeout_s)
             .find(word) != std::string::npos;
}

// The ping-pong floor: round trips through EchoLink, at the input rate, for `seconds`.
std::vector<double> MeasureFloor(const std::string& self, const fs::path& dir, double hz,
                                 double seconds) {
  absl::StatusOr<ChildProcess> echo =
      ChildProcess::StartCapturingStdout({self, "--role", "echo"}, (dir / "echo.log").string());
  if (!echo.ok()) return {};
  const int port = echo->ReadListeningPort();
  auto stub = drc::v1::ArmLink::NewStub(Dial(port));
  grpc::ClientContext context;
  auto stream = stub->Connect(&context);
  // A reader thread blocked in Read, as the arms read their inputs.
  std::vector<double> rtt_us;
  std::thread reader([&] {
    drc::v1::ServerToArm pong;
    for (int k = 0; stream->Read(&pong); ++k) {
      if (k >= 100) rtt_us.push_back((NowNs() - pong.input().stamp_ns()) * 1e-3);  // warm-up
    }
  });
  drc::v1::ArmToServer ping;
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / hz);
  for (int k = 0; std::chrono::steady_clock::now() < start + std::chrono::duration<double>(seconds);
       ++k) {
    ping.mutable_telemetry()->set_stamp_ns(NowNs());
    if (!stream->Write(ping)) break;
    std::this_thread::sleep_until(
        start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * (k + 1)));
  }
  stream->WritesDone();
  reader.join();
  stream->Finish();
  echo->Stop();
  std::sort(rtt_us.begin(), rtt_us.end());
  return rtt_us;
}

struct ArmResult {
  size_t acked = 0;
  double elapsed_s = 0.0;
};

// Starts one arm process per arm in `mode`, waits until each has connected, runs `during` (the
// console, if any) with the arms' pids, then collects what each arm reports.
std::vector<ArmResult> RunArms(const std::string& self, const fs::path& dir, int port, int arms,
                               const std::string& mode, double seconds,
                               const std::function<void(const std::vector<pid_t>&)>& during,
                               int round = 0) {
  std::vector<ChildProcess> children;
  for (int i = 0; i < arms; ++i) {
    const std::string id = "arm-" + std::to_string(i);
    absl::StatusOr<ChildProcess> child = ChildProcess::StartCapturingStdout(
        {self, "--role", "arm", "--port", std::to_string(port), "--arm-id", id, "--mode", mode,
         "--round", std::to_string(round), "--seconds", std::to_string(seconds), "--out",
         (dir / (id + "-" + mode + ".us")).string()},
        (dir / (id + ".log")).string());
    if (!child.ok()) {
      std::fprintf(stderr, "%s\n", child.status().ToString().c_str());
      return {};
    }
    children.push_back(std::move(*child));
  }
  for (ChildProcess& child : children) {
    if (!WaitForLine(child, "ready", 30.0)) std::fprintf(stderr, "an arm did not connect\n");
  }
  if (during) {
    std::vector<pid_t> pids;
    for (const ChildProcess& child : children) pids.push_back(child.pid());
    during(pids);
  }
  std::vector<ArmResult> results;
  for (ChildProcess& child : children) {
    WaitForLine(child, "done", seconds + 600.0);
    child.WaitFor(10.0);
    ArmResult r;
    const std::string& out = child.captured_stdout();
    const size_t at = out.find("done acked ");
    if (at != std::string::npos) {
      std::sscanf(out.c_str() + at, "done acked %zu elapsed %lf", &r.acked, &r.elapsed_s);
    }
    results.push_back(r);
  }
  return results;
}

std::vector<double> ReadLatencies(const fs::path& dir, int arms, const std::string& mode) {
  std::vector<double> all;
  for (int i = 0; i < arms; ++i) {
    std::ifstream in(dir / ("arm-" + std::to_string(i) + "-" + mode + ".us"));
    for (double us; in >> us;) all.push_back(us);
  }
  std::sort(all.begin(), all.end());
  return all;
}

std::optional<ChildProcess> StartConsole(const std::string& self, const fs::path& dir, int port,
                                         int arms, double hz, double seconds, int flood) {
  absl::StatusOr<ChildProcess> child = ChildProcess::StartCapturingStdout(
      {self, "--role", "console", "--port", std::to_string(port), "--arms", std::to_string(arms),
       "--input-hz", std::to_string(hz), "--seconds", std::to_string(seconds), "--flood",
       std::to_string(flood)},
      (dir / "console.log").string());
  if (!child.ok() || !WaitForLine(*child, "ready", 30.0)) {
    std::fprintf(stderr, "the console did not start\n");
    return std::nullopt;
  }
  return std::move(*child);
}

int RunDriver(const std::string& self, int arms, double hz, double seconds, double ingest_s,
              int hours, const std::string& server_wrapper,
              const std::vector<std::string>& server_args, int realtime_priority) {
  // Every child started from here inherits it (arms, console, the floor's echo server).
  if (absl::Status status = drc::common::ApplyRealtimePriorityFlag(realtime_priority);
      !status.ok()) {
    std::fprintf(stderr, "fleet_bench: %s\n", std::string(status.message()).c_str());
    return 2;
  }
  const fs::path dir = fs::temp_directory_path() / ("drc_fleet_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "tokens") << "operator " << kOperatorToken << "\narm " << kArmToken << "\n";
  absl::StatusOr<int> metrics_port = drc::common::PickFreePort();
  if (!metrics_port.ok()) return 1;
  std::vector<std::string> server_argv = {DRC_SERVER_BINARY,
                                          "--listen",
                                          "127.0.0.1:0",
                                          "--db",
                                          (dir / "fleet.db").string(),
                                          "--tokens",
                                          (dir / "tokens").string(),
                                          "--metrics",
                                          "127.0.0.1:" + std::to_string(*metrics_port),
                                          "--realtime-priority",
                                          std::to_string(realtime_priority)};
  server_argv.insert(server_argv.end(), server_args.begin(), server_args.end());
  if (!server_wrapper.empty()) server_argv.insert(server_argv.begin(), server_wrapper);
  absl::StatusOr<ChildProcess> server =
      ChildProcess::StartCapturingStdout(server_argv, (dir / "server.log").string());
  if (!server.ok()) {
    std::fprintf(stderr, "%s\n", server.status().ToString().c_str());
    return 1;
  }
  const int port = server->ReadListeningPort();
  if (port == 0) {
    std::fprintf(stderr, "drc-server did not say its port (log: %s)\n",
                 (dir / "server.log").c_str());
    return 1;
  }
  const Rss rss_start = ReadRss(server->pid());
  std::printf("fleet_bench: %d arm processes, 1 console process, drc-server pid %d (logs in %s)\n",
              arms, server->pid(), dir.c_str());
  std::printf("scheduling of every process's input path: %s\n",
              realtime_priority > 0
                  ? absl::StrCat("SCHED_FIFO ", realtime_priority, " (bulk threads normal)").c_str()
                  : "normal (SCHED_OTHER)");

  // 1. Latency under the fleet's streams.
  // The arms stream through the console's inputs and then through the floor's ping-pong, so the
  // floor is also measured with the same host load (the fleet's processes and the server busy
  // with their streams); then once more on an idle host.
  std::vector<double> loaded_floor;
  std::string latency_queues, routing_share, latency_cpu;
  RunArms(
      self, dir, port, arms, "stream", 2.0 * seconds + 4.0, [&](const std::vector<pid_t>& pids) {
        {
          QueueWatch queues(*metrics_port);
          const std::string before = Scrape(*metrics_port);
          std::optional<ChildProcess> console = StartConsole(self, dir, port, arms, hz, seconds, 0);
          CpuWatch cpu(server->pid(), console ? console->pid() : -1, pids);
          cpu.Start();
          if (console) WaitForLine(*console, "done", seconds + 30.0);
          latency_cpu = cpu.Report();
          latency_queues = queues.Report();
          routing_share = RoutingShare(before, Scrape(*metrics_port));
        }
        loaded_floor = MeasureFloor(self, dir, hz, seconds);
      });
  const std::vector<double> latency = ReadLatencies(dir, arms, "stream");
  const std::vector<double> idle_floor = MeasureFloor(self, dir, hz, seconds);
  const auto print = [](const char* what, const std::vector<double>& us) {
    std::printf("  %-44s n %6zu  p50 %5.0f us  p99 %5.0f us  p99.9 %6.0f us  max %6.0f us\n", what,
                us.size(), Percentile(us, 0.5), Percentile(us, 0.99), Percentile(us, 0.999),
                us.empty() ? 0.0 : us.back());
  };
  const auto ratio = [&](const char* what, const std::vector<double>& floor) {
    if (floor.empty() || latency.empty()) return;
    std::printf("  ratio drc / %-31s p50 %5.2f     p99 %5.2f     p99.9 %6.2f\n", what,
                Percentile(latency, 0.5) / Percentile(floor, 0.5),
                Percentile(latency, 0.99) / Percentile(floor, 0.99),
                Percentile(latency, 0.999) / Percentile(floor, 0.999));
  };
  std::printf("%d arms (20 Hz telemetry and 10 Hz steps each), operator input at %.0f Hz:\n", arms,
              hz);
  print("drc: console -> drc-server -> arm, one way", latency);
  print("floor: ping-pong round trip, fleet streaming", loaded_floor);
  print("floor: ping-pong round trip, idle host", idle_floor);
  ratio("floor with the fleet streaming", loaded_floor);
  ratio("floor on the idle host", idle_floor);
  std::printf("  %s\n", routing_share.c_str());
  std::printf("  during the drc measurement, %s\n", latency_queues.c_str());
  std::printf("  during the drc measurement, %s\n", latency_cpu.c_str());

  // 3. Ingest.
  std::string ingest_queues;
  std::vector<ArmResult> ingest;
  {
    QueueWatch queues(*metrics_port);
    ingest = RunArms(self, dir, port, arms, "ingest", ingest_s, {});
    ingest_queues = queues.Report();
  }
  size_t acked = 0;
  double longest = 0.0;
  for (const ArmResult& r : ingest) {
    acked += r.acked;
    longest = std::max(longest, r.elapsed_s);
  }
  std::printf(
      "durable step ingest through ArmLink, %d arms (50-step batches, <= 800 unacked): "
      "%.0f steps/s (%zu in %.1f s)\n",
      arms, longest > 0 ? acked / longest : 0.0, acked, longest);
  std::printf("  during ingest, %s\n", ingest_queues.c_str());
  const Rss rss_busy = ReadRss(server->pid());
  std::printf(
      "drc-server RSS: start %.1f MiB (anonymous %.1f), at the end of the ingest %.1f MiB "
      "(%.1f); %s\n",
      rss_start.total_mib, rss_start.anon_mib, rss_busy.total_mib, rss_busy.anon_mib,
      MemoryBreakdown(*metrics_port).c_str());
  const IdleRss warm = SettledRss(server->pid(), *metrics_port);
  const Rss& rss_warm = warm.rss;
  std::printf("drc-server RSS after warm-up, idle (%s): %.1f MiB (anonymous %.1f); %s\n",
              warm.WriterState(), rss_warm.total_mib, rss_warm.anon_mib,
              MemoryBreakdown(*metrics_port).c_str());

  // 4. Hour-equivalents, each with episodes of its own. The first one is the real warm-up: it
  // is the first to drive the gRPC buffers and the store's caches as hard as a fleet does.
  Rss rss_first_hour;
  for (int round = 1; round <= hours; ++round) {
    const auto start = std::chrono::steady_clock::now();
    const int inputs = 360000;
    std::optional<ChildProcess> console;
    std::string hour_queues;
    {
      QueueWatch queues(*metrics_port);
      RunArms(
          self, dir, port, arms, "hour", 0.0,
          [&](const std::vector<pid_t>&) {
            console = StartConsole(self, dir, port, arms, hz, 0.0, inputs);
          },
          round);
      if (console) WaitForLine(*console, "done", 300.0);
      hour_queues = queues.Report();
    }
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const IdleRss idle = SettledRss(server->pid(), *metrics_port);
    const Rss& rss = idle.rss;
    if (round == 1) rss_first_hour = rss;
    std::printf(
        "hour-equivalent %d (%d x 36,000 steps, %d x 72,000 telemetry, %d inputs) in "
        "%.1f s: drc-server RSS idle (%s) %.1f MiB (%+.1f %% against warm-up, %+.1f %% against "
        "hour 1), anonymous %.1f MiB; %s\n",
        round, arms, arms, inputs, took, idle.WriterState(), rss.total_mib,
        100.0 * (rss.total_mib - rss_warm.total_mib) / rss_warm.total_mib,
        100.0 * (rss.total_mib - rss_first_hour.total_mib) / rss_first_hour.total_mib, rss.anon_mib,
        MemoryBreakdown(*metrics_port).c_str());
    std::printf("  during hour-equivalent %d, %s\n", round, hour_queues.c_str());
  }
  server->Stop();
  fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  CLI::App app{"drc-server under a fleet of arm processes, with a gRPC ping-pong floor"};
  std::string role = "driver", arm_id, mode = "stream", out, server_wrapper;
  int arms = 8, port = 0, flood = 0, round = 0, hours = 1, realtime_priority = 0;
  double hz = 500.0, seconds = 10.0, ingest_s = 5.0;
  app.add_option("--role", role, "driver (default), or a child: arm, console, echo");
  app.add_option("--arms", arms, "arm processes")->check(CLI::Range(1, 256));
  app.add_option("--input-hz", hz, "operator input rate")->check(CLI::Range(1.0, 5000.0));
  app.add_option("--seconds", seconds, "latency measurement time")->check(CLI::NonNegativeNumber);
  app.add_option("--ingest-seconds", ingest_s, "ingest measurement time")
      ->check(CLI::PositiveNumber);
  app.add_option("--hours", hours, "hour-equivalents of traffic after the warm-up (0: none)")
      ->check(CLI::Range(0, 24));
  app.add_option("--server-wrapper", server_wrapper,
                 "a program to run drc-server under, e.g. heaptrack (its RSS is then the "
                 "wrapper's)");
  std::vector<std::string> server_args;
  app.add_option("--server-arg", server_args,
                 "an argument added to drc-server's command line (repeat for more), e.g. "
                 "--server-arg=--heap-trim-period-s=0");
  app.add_option("--realtime-priority", realtime_priority,
                 "SCHED_FIFO priority of every process's input path (0: normal scheduling)")
      ->check(CLI::Range(0, drc::common::kMaxRealtimePriority));
  app.add_option("--port", port, "(child) the server's port");
  app.add_option("--arm-id", arm_id, "(arm) its id");
  app.add_option("--mode", mode, "(arm) stream, ingest or hour");
  app.add_option("--round", round, "(arm) which hour-equivalent");
  app.add_option("--out", out, "(arm) where its latencies go");
  app.add_option("--flood", flood, "(console) inputs to send as fast as possible");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const std::string self = fs::canonical("/proc/self/exe").string();
  if (role == "arm") return RunArm(port, arm_id, mode, round, seconds, out);
  if (role == "console") return RunConsole(port, arms, hz, seconds, flood);
  if (role == "echo") return RunEcho();
  return RunDriver(self, arms, hz, seconds, ingest_s, hours, server_wrapper, server_args,
                   realtime_priority);
}
