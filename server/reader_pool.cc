#include "server/reader_pool.h"

#include <utility>

#include "absl/synchronization/mutex.h"
#include "common/scheduling.h"
#include "core/status_macros.h"

namespace drc::server {

absl::StatusOr<std::unique_ptr<ReaderPool>> ReaderPool::Open(const storage::StoreOptions& options,
                                                             int threads) {
  std::vector<std::unique_ptr<storage::Store>> stores;
  for (int i = 0; i < threads; ++i) {
    DRC_ASSIGN_OR_RETURN(std::unique_ptr<storage::Store> store, storage::Store::Open(options));
    stores.push_back(std::move(store));
  }
  return std::unique_ptr<ReaderPool>(new ReaderPool(std::move(stores)));
}

ReaderPool::ReaderPool(std::vector<std::unique_ptr<storage::Store>> stores)
    : stores_(std::move(stores)) {
  for (auto& store : stores_) threads_.emplace_back([this, s = store.get()] { Loop(s); });
}

ReaderPool::~ReaderPool() { Shutdown(); }

bool ReaderPool::Post(Task task) {
  {
    absl::MutexLock lock(&mu_);
    if (stopping_) return false;
    tasks_.push_back(std::move(task));
  }
  wake_.Signal();
  return true;
}

void ReaderPool::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
  }
  wake_.SignalAll();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void ReaderPool::Loop(storage::Store* store) {
  // Queries and exports run for seconds of CPU and share no lock with routed inputs (a deploy or
  // rollback they start takes the registry lock once, briefly): below a real-time input path.
  common::UseNormalPriority();
  for (;;) {
    Task task;
    {
      absl::MutexLock lock(&mu_);
      while (!stopping_ && tasks_.empty()) wake_.Wait(&mu_);
      if (tasks_.empty()) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task(*store);
  }
}

}  // namespace drc::server
