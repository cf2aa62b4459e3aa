// drc-server under load, in-process on 127.0.0.1 (clients in the same process, so RSS below
// includes them):
//  1. console -> server -> arm latency (one way, same clock) with 8 arms streaming telemetry at
//     20 Hz and steps at 10 Hz, inputs at 500 Hz;
//  2. sustained step ingest through ArmLink (8 arms sending batches as fast as acks allow);
//  3. RSS after one hour's worth of 8 arms' traffic (288k steps, 576k telemetry, 360k inputs).
// Usage: server_bench [latency_seconds=10]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/lock_checks.h"
#include "server/server.h"
#include "tests/server/fake_clients.h"

using drc::testing::FakeArm;
using drc::testing::FakeConsole;
using drc::testing::MakeStep;
using drc::testing::NowNs;

namespace {

double RssMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, rss = 0;
  statm >> pages >> rss;
  return rss * sysconf(_SC_PAGESIZE) / (1024.0 * 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  drc::common::TurnOffLockOrderChecks();  // before any thread starts (common/lock_checks.h)
  double latency_s = argc > 1 ? std::atof(argv[1]) : 10;
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("drc_server_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tokens") << "operator bench-operator\narm bench-arm-token\n";
  drc::server::ServerOptions o;
  o.listen = "127.0.0.1:0";
  o.db_path = (dir / "bench.db").string();
  o.tokens_file = (dir / "tokens").string();
  double rss_start = RssMiB();
  auto server = drc::server::Server::Start(o);
  if (!server.ok()) {
    std::fprintf(stderr, "%s\n", server.status().ToString().c_str());
    return 1;
  }
  auto channel = [&] {
    grpc::ChannelArguments args;
    args.SetInt("grpc.use_local_subchannel_pool",
                1);  // one connection per client, like real processes
    return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string((*server)->port()),
                                     grpc::InsecureChannelCredentials(), args);
  };
  constexpr int kArms = 8;
  std::vector<std::unique_ptr<FakeArm>> arms;
  std::mutex lat_mu;
  std::vector<double> latency_us;
  for (int i = 0; i < kArms; ++i) {
    arms.push_back(
        std::make_unique<FakeArm>(channel(), "bench-arm-token", "arm-" + std::to_string(i)));
    if (!arms.back()->Connect().ok()) return 1;
    arms.back()->set_on_input([&](const drc::v1::OperatorInput& in) {
      if (in.stamp_ns() == 0 || !in.pedal()) return;
      double us = (NowNs() - in.stamp_ns()) * 1e-3;
      std::lock_guard<std::mutex> lock(lat_mu);  // eight arms' reader threads append here
      latency_us.push_back(us);
    });
  }
  // 1. Latency with background telemetry and steps.
  std::atomic<bool> background{true};
  std::vector<std::thread> streams;
  for (int i = 0; i < kArms; ++i) {
    streams.emplace_back([&, i] {
      uint32_t step = 0;
      int tick = 0;
      while (background) {
        arms[i]->SendTelemetry(NowNs());
        if (++tick % 2 == 0) {
          arms[i]->SendSteps(step, {MakeStep("lat-arm" + std::to_string(i), step, false)});
          ++step;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  FakeConsole console(channel(), "bench-operator");
  if (!console.Open("bench")) return 1;
  auto t_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(latency_s);
  uint64_t seq = 0;
  while (std::chrono::steady_clock::now() < t_end) {
    int target = static_cast<int>((seq / 1000) % kArms);
    ++seq;
    console.SendInput("arm-" + std::to_string(target), true, 0.001 * (seq % 10), seq);
    std::this_thread::sleep_for(std::chrono::microseconds(2000));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  background = false;
  for (auto& t : streams) t.join();
  std::vector<double> lat;
  {
    std::lock_guard<std::mutex> lock(lat_mu);
    lat = latency_us;
  }
  std::sort(lat.begin(), lat.end());
  auto pct = [&](double q) {
    return lat.empty() ? 0.0 : lat[std::min(lat.size() - 1, size_t(q * lat.size()))];
  };
  std::printf(
      "console->server->arm one-way latency, %d arms streaming (20 Hz telemetry, 10 Hz steps), %zu "
      "inputs at 500 Hz:\n",
      kArms, lat.size());
  std::printf("  p50 %.0f us  p99 %.0f us  p99.9 %.0f us  max %.0f us\n", pct(0.5), pct(0.99),
              pct(0.999), lat.empty() ? 0 : lat.back());

  // 2. Ingest through gRPC: 8 arms, batches of 50 steps, at most 16 unacked batches each.
  {
    std::atomic<bool> run{true};
    std::vector<std::thread> senders;
    std::atomic<uint64_t> sent{0};
    size_t acked_before = 0;
    for (auto& a : arms) acked_before += a->acked().size();
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kArms; ++i) {
      senders.emplace_back([&, i] {
        uint64_t n = 0;
        uint32_t episode = 0, step = 0;
        while (run) {
          size_t acked = 0;
          arms[i]->WaitFor(
              [&] {
                acked = arms[i]->acked_locked().size();
                return true;
              },
              0);
          if (n > acked + 800) {
            arms[i]->WaitFor([&] { return arms[i]->acked_locked().size() + 800 >= n || !run; },
                             0.05);
            continue;
          }
          std::vector<drc::v1::StepRecord> batch;
          for (int k = 0; k < 50; ++k) {
            batch.push_back(MakeStep("ing-arm" + std::to_string(i) + "-" + std::to_string(episode),
                                     step, k % 5 == 0));
            if (++step == 600) {
              step = 0;
              ++episode;
            }
          }
          arms[i]->SendSteps(n, batch);
          n += 50;
          sent += 50;
        }
      });
    }
    std::this_thread::sleep_for(std::chrono::seconds(5));
    run = false;
    for (auto& t : senders) t.join();
    for (auto& a : arms) a->WaitFor([&] { return false; }, 0.3);
    double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    size_t acked_after = 0;
    for (auto& a : arms) acked_after += a->acked().size();
    std::printf(
        "step ingest through ArmLink (8 arms, 50-step batches, durable acks): %.0f steps/s acked "
        "(%zu in %.1f s)\n",
        (acked_after - acked_before) / elapsed, acked_after - acked_before, elapsed);
  }
  double rss_loaded = RssMiB();

  // 3. One hour of 8 arms: 36k steps, 72k telemetry each, plus 360k operator inputs.
  {
    std::vector<std::thread> senders;
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kArms; ++i) {
      senders.emplace_back([&, i] {
        for (int b = 0; b < 36000 / 50; ++b) {
          std::vector<drc::v1::StepRecord> batch;
          for (int k = 0; k < 50; ++k) {
            int s = b * 50 + k;
            batch.push_back(MakeStep("hour-arm" + std::to_string(i) + "-" + std::to_string(s / 600),
                                     s % 600, s % 9 == 0));
          }
          arms[i]->SendSteps(b, batch);
          for (int t = 0; t < 100; ++t) arms[i]->SendTelemetry(NowNs());
        }
      });
    }
    for (int k = 0; k < 360000; ++k) {
      ++seq;
      console.SendInput("arm-" + std::to_string(k % kArms), k % 3 == 0, 0.001, seq);
    }
    for (auto& t : senders) t.join();
    std::this_thread::sleep_for(std::chrono::seconds(2));
    double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "hour-equivalent traffic (288k steps, 576k telemetry, 360k inputs) replayed in %.1f s\n",
        elapsed);
  }
  double rss_hour = RssMiB();
  std::printf(
      "RSS (server + clients in one process): start %.1f MiB, after load tests %.1f MiB, after the "
      "hour %.1f MiB\n",
      rss_start, rss_loaded, rss_hour);
  (*server)->Shutdown();
  server->reset();
  arms.clear();
  std::filesystem::remove_all(dir);
  return 0;
}
