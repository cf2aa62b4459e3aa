#include "server/metrics.h"

#include <malloc.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <exception>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace drc::server {

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()) {
  using prometheus::BuildCounter;
  using prometheus::BuildGauge;
  using prometheus::BuildHistogram;
  auto& r = *registry_;
  arms_connected_ = &BuildGauge()
                         .Name("drc_arms_connected")
                         .Help("Arms with an open ArmLink stream")
                         .Register(r)
                         .Add({});
  consoles_connected_ = &BuildGauge()
                             .Name("drc_consoles_connected")
                             .Help("Open Operator streams")
                             .Register(r)
                             .Add({});
  auto& messages = BuildCounter()
                       .Name("drc_messages_total")
                       .Help("Stream messages by peer and direction")
                       .Register(r);
  arm_in_ = &messages.Add({{"peer", "arm"}, {"direction", "in"}});
  arm_out_ = &messages.Add({{"peer", "arm"}, {"direction", "out"}});
  console_in_ = &messages.Add({{"peer", "console"}, {"direction", "in"}});
  console_out_ = &messages.Add({{"peer", "console"}, {"direction", "out"}});
  messages_per_second_ = &BuildGauge()
                              .Name("drc_messages_per_second")
                              .Help("Stream messages per second, all peers and directions")
                              .Register(r)
                              .Add({});
  routing_ = &BuildHistogram()
                  .Name("drc_routing_latency_seconds")
                  .Help("Operator input arrival to hand-off to the arm's stream")
                  .Register(r)
                  .Add({}, prometheus::Histogram::BucketBoundaries{
                               1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 5e-3});
  auto& steps = BuildCounter()
                    .Name("drc_steps_ingested_total")
                    .Help(
                        "Step records by outcome (rejected: refused for good, by validation or "
                        "by the store, and answered as such; failed: not stored for a passing "
                        "reason, resent by the arm)")
                    .Register(r);
  steps_inserted_ = &steps.Add({{"outcome", "stored"}});
  steps_duplicate_ = &steps.Add({{"outcome", "duplicate"}});
  steps_rejected_ = &steps.Add({{"outcome", "rejected"}});
  steps_failed_ = &steps.Add({{"outcome", "failed"}});
  bad_messages_ = &BuildCounter()
                       .Name("drc_bad_messages_total")
                       .Help(
                           "Messages refused by validation (each invalid step of a batch counts "
                           "once)")
                       .Register(r)
                       .Add({});
  stale_inputs_ = &BuildCounter()
                       .Name("drc_stale_inputs_total")
                       .Help("Operator inputs dropped as not newer than their console's last")
                       .Register(r)
                       .Add({});
  db_size_ = &BuildGauge()
                  .Name("drc_db_size_bytes")
                  .Help("Size of the SQLite main file")
                  .Register(r)
                  .Add({});
  arm_link_queue_max_ = &BuildGauge()
                             .Name("drc_arm_link_queued_messages_max")
                             .Help("Messages waiting to be written to the arm with the most")
                             .Register(r)
                             .Add({});
  writer_queued_ = &BuildGauge()
                        .Name("drc_writer_queued_weight")
                        .Help("Steps and events queued for the store writer, not yet committing")
                        .Register(r)
                        .Add({});
  heap_in_use_ = &BuildGauge()
                      .Name("drc_heap_in_use_bytes")
                      .Help(
                          "Bytes allocated with malloc and not freed (every arena, mmapped blocks "
                          "included)")
                      .Register(r)
                      .Add({});
  heap_free_ = &BuildGauge()
                    .Name("drc_heap_free_bytes")
                    .Help("Freed bytes that malloc keeps in its arenas rather than returning them")
                    .Register(r)
                    .Add({});
  sqlite_memory_ = &BuildGauge()
                        .Name("drc_sqlite_memory_bytes")
                        .Help("Bytes SQLite holds in this process (page caches, statements)")
                        .Register(r)
                        .Add({});
  heap_trim_ = &BuildHistogram()
                    .Name("drc_heap_trim_seconds")
                    .Help("Returns of freed heap memory to the system (malloc_trim), by duration")
                    .Register(r)
                    .Add({}, prometheus::Histogram::BucketBoundaries{1e-4, 2e-4, 5e-4, 1e-3, 2e-3,
                                                                     5e-3, 1e-2, 2e-2, 5e-2});
  heap_trim_max_ = &BuildGauge()
                        .Name("drc_heap_trim_seconds_max")
                        .Help("Longest return of freed heap memory to the system (malloc_trim)")
                        .Register(r)
                        .Add({});
  heap_trimmed_ = &BuildCounter()
                       .Name("drc_heap_trimmed_bytes_total")
                       .Help("Resident bytes given back to the system by the heap trims")
                       .Register(r)
                       .Add({});
  auto& jobs = BuildGauge().Name("drc_training_jobs").Help("Training jobs by state").Register(r);
  const char* states[5] = {"queued", "running", "succeeded", "failed", "cancelled"};
  for (int i = 0; i < 5; ++i) jobs_[i] = &jobs.Add({{"state", states[i]}});
}

Metrics::~Metrics() = default;

absl::Status Metrics::StartExposer(const std::string& address) {
  try {
    exposer_ = std::make_unique<prometheus::Exposer>(std::vector<std::string>{
        "listening_ports", address, "num_threads", std::to_string(kMetricsThreads),
        "request_timeout_ms", std::to_string(kMetricsRequestTimeoutMs)});
  } catch (const std::exception& e) {
    return absl::UnavailableError(absl::StrCat("metrics endpoint ", address, ": ", e.what()));
  }
  exposer_->RegisterCollectable(registry_);
  return absl::OkStatus();
}

int Metrics::port() const {
  if (exposer_ == nullptr) return 0;
  const std::vector<int> ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

void Metrics::SetArmsConnected(int n) { arms_connected_->Set(n); }
void Metrics::SetConsolesConnected(int n) { consoles_connected_->Set(n); }
void Metrics::CountArmIn() {
  arm_in_->Increment();
  ++messages_;
}
void Metrics::CountArmOut() {
  arm_out_->Increment();
  ++messages_;
}
void Metrics::CountConsoleIn() {
  console_in_->Increment();
  ++messages_;
}
void Metrics::CountConsoleOut() {
  console_out_->Increment();
  ++messages_;
}
void Metrics::ObserveRouting(double seconds) {
  routing_->Observe(seconds);
  ++routed_;
}
void Metrics::AddSteps(uint64_t inserted, uint64_t duplicate, uint64_t refused_by_store,
                       uint64_t failed) {
  steps_inserted_->Increment(static_cast<double>(inserted));
  steps_duplicate_->Increment(static_cast<double>(duplicate));
  steps_rejected_->Increment(static_cast<double>(refused_by_store));
  steps_failed_->Increment(static_cast<double>(failed));
  total_stored_ += inserted;
  total_duplicate_ += duplicate;
  total_refused_ += refused_by_store;
  total_failed_ += failed;
}
void Metrics::AddInvalidSteps(uint64_t n) {
  steps_rejected_->Increment(static_cast<double>(n));
  total_invalid_ += n;
}
Metrics::StepTotals Metrics::step_totals() const {
  return {.stored = total_stored_.load(),
          .duplicate = total_duplicate_.load(),
          .invalid = total_invalid_.load(),
          .refused_by_store = total_refused_.load(),
          .failed = total_failed_.load()};
}
void Metrics::CountBadMessage() { bad_messages_->Increment(); }
void Metrics::CountStaleInput() { stale_inputs_->Increment(); }
void Metrics::SampleMemory(int64_t sqlite_bytes) {
  const struct mallinfo2 heap = mallinfo2();
  heap_in_use_->Set(static_cast<double>(heap.uordblks + heap.hblkhd));
  heap_free_->Set(static_cast<double>(heap.fordblks));
  sqlite_memory_->Set(static_cast<double>(sqlite_bytes));
}

void Metrics::ObserveHeapTrim(const HeapTrim& trim) {
  const double seconds = trim.seconds;
  heap_trim_->Observe(seconds);
  heap_trimmed_->Increment(static_cast<double>(trim.released_bytes));
  // One caller (the housekeeping thread): reading and setting need no compare-exchange.
  if (seconds > heap_trim_max_->Value()) heap_trim_max_->Set(seconds);
}

void Metrics::SetDbSize(int64_t bytes) { db_size_->Set(static_cast<double>(bytes)); }
void Metrics::SetArmLinkQueueMax(size_t messages) {
  arm_link_queue_max_->Set(static_cast<double>(messages));
}
void Metrics::SetWriterQueued(size_t weight) { writer_queued_->Set(static_cast<double>(weight)); }
void Metrics::SetJobs(int queued, int running, int succeeded, int failed, int cancelled) {
  int values[5] = {queued, running, succeeded, failed, cancelled};
  for (int i = 0; i < 5; ++i) jobs_[i]->Set(values[i]);
}
void Metrics::UpdateRates(double elapsed_s) {
  uint64_t now = messages_.load();
  if (elapsed_s > 0) messages_per_second_->Set((now - messages_at_last_rate_) / elapsed_s);
  messages_at_last_rate_ = now;
}

}  // namespace drc::server
