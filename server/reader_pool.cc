#include "server/reader_pool.h"

#include <utility>

namespace drc::server {

absl::StatusOr<std::unique_ptr<ReaderPool>> ReaderPool::Open(const storage::StoreOptions& options,
                                                             int threads) {
  std::vector<std::unique_ptr<storage::Store>> stores;
  for (int i = 0; i < threads; ++i) {
    absl::StatusOr<std::unique_ptr<storage::Store>> store = storage::Store::Open(options);
    if (!store.ok()) return store.status();
    stores.push_back(std::move(*store));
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
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return false;
    tasks_.push_back(std::move(task));
  }
  wake_.notify_one();
  return true;
}

void ReaderPool::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void ReaderPool::Loop(storage::Store* store) {
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task(*store);
  }
}

}  // namespace drc::server
