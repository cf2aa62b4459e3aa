#include "storage/writer.h"

#include <future>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "core/status_macros.h"

namespace drc::storage {

absl::StatusOr<std::unique_ptr<Writer>> Writer::Open(const StoreOptions& store_options,
                                                     WriterOptions options) {
  DRC_ASSIGN_OR_RETURN(std::unique_ptr<Store> store, Store::Open(store_options));
  return std::unique_ptr<Writer>(new Writer(std::move(store), options));
}

Writer::Writer(std::unique_ptr<Store> store, WriterOptions options)
    : store_(std::move(store)), options_(options), thread_([this] { Loop(); }) {}

Writer::~Writer() { Stop(); }

absl::Status Writer::Submit(Work work, Done done, size_t weight) {
  {
    absl::MutexLock lock(&mu_);
    if (stopping_) return absl::FailedPreconditionError("the store writer is shutting down");
    queue_.push_back(Item{std::move(work), std::move(done), weight});
    queued_weight_ += weight;
  }
  wake_.Signal();
  return absl::OkStatus();
}

absl::Status Writer::SubmitSteps(std::vector<StepRow> steps, StepsDone done) {
  auto result = std::make_shared<StepInsertResult>();
  size_t weight = steps.size() == 0 ? 1 : steps.size();
  auto shared_steps = std::make_shared<std::vector<StepRow>>(std::move(steps));
  return Submit(
      [result, shared_steps](Store& store) { *result = store.InsertSteps(*shared_steps); },
      [this, result, done = std::move(done)](const absl::Status& commit) {
        if (commit.ok()) {
          absl::MutexLock lock(&mu_);
          counters_.steps_inserted += result->inserted;
          counters_.steps_duplicate += result->duplicates;
          counters_.steps_rejected += result->rejected.size();
          counters_.steps_failed += result->failed.size();
        }
        done(commit, std::move(*result));
      },
      weight);
}

void Writer::Flush() {
  std::promise<void> flushed;
  std::future<void> wait = flushed.get_future();
  absl::Status s = Submit([](Store&) {}, [&flushed](const absl::Status&) { flushed.set_value(); });
  if (!s.ok()) return;
  wait.wait();
}

void Writer::Stop() {
  {
    absl::MutexLock lock(&mu_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.Signal();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

size_t Writer::queued_weight() const {
  absl::MutexLock lock(&mu_);
  return queued_weight_;
}

Writer::Counters Writer::counters() const {
  absl::MutexLock lock(&mu_);
  return counters_;
}

void Writer::Loop() {
  // This thread keeps the priority it inherits (real-time under drc-server
  // --realtime-priority): its done callbacks acknowledge steps on the arms' streams, whose locks
  // every routed input takes, so at normal priority a preempted callback would hold inputs
  // behind it (priority inversion). Its commits mostly wait on the disk, not the CPU. One
  // priority below the input path, as the view ticker runs, it left the 64-arm p99 where it was
  // (419-560 us against 385-476 us) and cut durable ingest from 130k-152k to 76k-95k steps/s,
  // gRPC's threads taking the CPU it commits with (bench/server/runs/rt_writer_ab.txt).
  std::vector<Item> group;
  for (;;) {
    {
      absl::MutexLock lock(&mu_);
      while (!stopping_ && queue_.empty()) wake_.Wait(&mu_);
      if (queue_.empty()) return;  // stopping and drained
      size_t weight = 0;
      while (!queue_.empty() && (group.empty() || weight < options_.max_weight_per_transaction)) {
        weight += queue_.front().weight;
        group.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      queued_weight_ -= weight;
    }
    absl::Status status = store_->Begin();
    if (status.ok()) {
      for (Item& item : group) item.work(*store_);
      status = store_->Commit();
    }
    {
      absl::MutexLock lock(&mu_);
      if (status.ok()) {
        ++counters_.transactions;
      } else {
        ++counters_.failed_transactions;
      }
    }
    for (Item& item : group) {
      if (item.done) item.done(status);
    }
    group.clear();
  }
}

}  // namespace drc::storage
