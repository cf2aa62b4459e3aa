// Sustained step ingest through storage::Writer (group commit, synchronous=FULL), as the server
// uses it: P producers each submitting batches of B steps, and the durable-ack latency.
// Usage: storage_ingest_bench [seconds=5] [producers=8] [batch=20] [db=/tmp/drc_ingest.db]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "storage/writer.h"

using drc::storage::StepRow;

int main(int argc, char** argv) {
  double seconds = argc > 1 ? std::atof(argv[1]) : 5;
  int producers = argc > 2 ? std::atoi(argv[2]) : 8;
  int batch = argc > 3 ? std::atoi(argv[3]) : 20;
  std::string path = argc > 4 ? argv[4] : "/tmp/drc_ingest_bench.db";
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(path + s);
  auto writer = drc::storage::Writer::Open({.path = path});
  if (!writer.ok()) {
    std::fprintf(stderr, "%s\n", writer.status().ToString().c_str());
    return 1;
  }
  std::atomic<uint64_t> acked{0};
  std::atomic<bool> run{true};
  std::mutex lat_mu;
  std::vector<double> latencies_ms;
  std::vector<std::thread> threads;
  auto start = std::chrono::steady_clock::now();
  for (int p = 0; p < producers; ++p) {
    threads.emplace_back([&, p] {
      uint32_t step = 0;
      std::atomic<int> in_flight{0};
      while (run) {
        if (in_flight.load() >= 8) {  // the server's per-stream cap on pending batches
          std::this_thread::sleep_for(std::chrono::microseconds(100));
          continue;
        }
        std::vector<StepRow> rows(batch);
        for (StepRow& r : rows) {
          r.episode_id = "bench-arm" + std::to_string(p) + "-ep" + std::to_string(step / 600);
          r.step_index = step++ % 600;
          r.image_features.assign(32, 0.5f);
          r.gripper_pose.qw = 1;
          r.pedal_held = step % 5 == 0;
        }
        auto t0 = std::chrono::steady_clock::now();
        ++in_flight;
        (*writer)
            ->SubmitSteps(std::move(rows),
                          [&, t0](const absl::Status& s, drc::storage::StepInsertResult r) {
                            if (s.ok()) acked += r.durable.size();
                            double ms = std::chrono::duration<double, std::milli>(
                                            std::chrono::steady_clock::now() - t0)
                                            .count();
                            std::lock_guard<std::mutex> lock(lat_mu);
                            latencies_ms.push_back(ms);
                            --in_flight;
                          })
            .IgnoreError();
      }
      while (in_flight.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  run = false;
  for (auto& t : threads) t.join();
  (*writer)->Flush();
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto c = (*writer)->counters();
  std::sort(latencies_ms.begin(), latencies_ms.end());
  auto pct = [&](double q) {
    return latencies_ms[std::min(latencies_ms.size() - 1, size_t(q * latencies_ms.size()))];
  };
  std::printf(
      "storage ingest (synchronous=FULL, WAL, group commit): %d producers x %d-step batches\n",
      producers, batch);
  std::printf("  %.0f steps/s durable (%llu steps in %.2f s), %llu transactions (%.0f steps/txn)\n",
              acked.load() / elapsed, (unsigned long long)acked.load(), elapsed,
              (unsigned long long)c.transactions,
              double(c.steps_inserted) / std::max<uint64_t>(1, c.transactions));
  std::printf("  submit->durable ack latency ms: p50 %.2f p99 %.2f max %.2f\n", pct(0.5), pct(0.99),
              latencies_ms.back());
  writer->reset();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(path + s);
  return 0;
}
