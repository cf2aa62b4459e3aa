#ifndef DRC_SERVER_METRICS_H_
#define DRC_SERVER_METRICS_H_

// The server's Prometheus metrics (all named drc_*). Exposed over HTTP by StartExposer.
//
// Thread-safety: every method is thread-safe (prometheus-cpp metrics are atomic).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "server/heap_trim.h"

namespace prometheus {
class Counter;
class Exposer;
class Gauge;
class Histogram;
class Registry;
}  // namespace prometheus

namespace drc::server {

// civetweb's defaults (2 threads, 30 s request timeout) let two idle TCP connections stall
// every scrape for 30 s (issue 14): these bound one connection's hold to a second.
inline constexpr int kMetricsThreads = 8;
inline constexpr int kMetricsRequestTimeoutMs = 1000;

class Metrics {
 public:
  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // Serves /metrics on `address` (host:port; port 0 picks one). UNAVAILABLE when it cannot bind.
  // Idle or half-sent connections cannot stall a scrape for long: a connection that has not
  // sent its request within kMetricsRequestTimeoutMs is closed, and kMetricsThreads serve.
  absl::Status StartExposer(const std::string& address);
  // The port /metrics is served on; 0 when it is not.
  int port() const;

  void SetArmsConnected(int n);
  void SetConsolesConnected(int n);
  // Messages from arms / consoles and to arms / consoles.
  void CountArmIn();
  void CountArmOut();
  void CountConsoleIn();
  void CountConsoleOut();
  // Seconds from an operator input's arrival to its hand-off to the arm's stream.
  void ObserveRouting(double seconds);
  // Steps by what became of them; drc_steps_ingested_total{outcome} and the server's shutdown
  // line both come from these counts. `rejected` is every step refused for good: the ones that
  // failed validation (also counted, one each, in drc_bad_messages_total) and the ones the
  // store refused. `failed` steps were not stored for a passing reason and are not answered,
  // so the arm sends them again.
  struct StepTotals {
    uint64_t stored = 0;
    uint64_t duplicate = 0;
    uint64_t invalid = 0;
    uint64_t refused_by_store = 0;
    uint64_t failed = 0;
    uint64_t rejected() const { return invalid + refused_by_store; }
  };
  // What one commit did with a batch's valid steps.
  void AddSteps(uint64_t inserted, uint64_t duplicate, uint64_t refused_by_store, uint64_t failed);
  // Steps that failed validation and never reached the store.
  void AddInvalidSteps(uint64_t n);
  StepTotals step_totals() const;
  // A message (or one step of a batch) refused by validation.
  void CountBadMessage();
  // An operator input dropped because its input_seq was not newer than its console's last.
  void CountStaleInput();
  void SetDbSize(int64_t bytes);
  // Queues that must not grow under a steady load: messages waiting to be written to the arm
  // with the longest queue, and the store writer's queued weight (steps and events).
  void SetArmLinkQueueMax(size_t messages);
  void SetWriterQueued(size_t weight);
  void SetJobs(int queued, int running, int succeeded, int failed, int cancelled);
  // Where the process's memory is, for a resident size that must stay flat under a steady load:
  // drc_heap_in_use_bytes and drc_heap_free_bytes (glibc's mallinfo2, every arena; free is what
  // malloc holds and has not returned to the system) and drc_sqlite_memory_bytes (SQLite's own
  // allocations, page caches included, given by the caller). Reads every arena under its lock:
  // call about once a second, not per message.
  void SampleMemory(int64_t sqlite_bytes);
  // One return of freed heap pages to the system: drc_heap_trim_seconds (histogram), _max (the
  // longest since the start) and drc_heap_trimmed_bytes_total.
  void ObserveHeapTrim(const HeapTrim& trim);
  // Called about once a second: turns the message counts into drc_messages_per_second.
  void UpdateRates(double elapsed_s);

  uint64_t messages_total() const { return messages_.load(); }
  uint64_t routed_inputs() const { return routed_.load(); }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Gauge* arms_connected_;
  prometheus::Gauge* consoles_connected_;
  prometheus::Counter* arm_in_;
  prometheus::Counter* arm_out_;
  prometheus::Counter* console_in_;
  prometheus::Counter* console_out_;
  prometheus::Gauge* messages_per_second_;
  prometheus::Histogram* routing_;
  prometheus::Counter* steps_inserted_;
  prometheus::Counter* steps_duplicate_;
  prometheus::Counter* steps_rejected_;
  prometheus::Counter* steps_failed_;
  prometheus::Counter* bad_messages_;
  prometheus::Counter* stale_inputs_;
  prometheus::Gauge* db_size_;
  prometheus::Gauge* arm_link_queue_max_;
  prometheus::Gauge* writer_queued_;
  prometheus::Gauge* jobs_[5];
  prometheus::Gauge* heap_in_use_;
  prometheus::Gauge* heap_free_;
  prometheus::Gauge* sqlite_memory_;
  prometheus::Histogram* heap_trim_;
  prometheus::Gauge* heap_trim_max_;
  prometheus::Counter* heap_trimmed_;
  std::atomic<uint64_t> messages_{0};
  std::atomic<uint64_t> routed_{0};
  std::atomic<uint64_t> total_stored_{0};
  std::atomic<uint64_t> total_duplicate_{0};
  std::atomic<uint64_t> total_invalid_{0};
  std::atomic<uint64_t> total_refused_{0};
  std::atomic<uint64_t> total_failed_{0};
  uint64_t messages_at_last_rate_ = 0;
};

}  // namespace drc::server

#endif  // DRC_SERVER_METRICS_H_
