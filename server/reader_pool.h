#ifndef DRC_SERVER_READER_POOL_H_
#define DRC_SERVER_READER_POOL_H_

// Threads that run database reads for the gRPC handlers, each with its own read connection, so
// that no reaction waits on SQLite.
//
// Thread-safety: Post may be called from any thread; tasks run on the pool's threads.

#include <deque>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "storage/store.h"

namespace drc::server {

class ReaderPool {
 public:
  using Task = std::function<void(storage::Store& store)>;

  static absl::StatusOr<std::unique_ptr<ReaderPool>> Open(const storage::StoreOptions& options,
                                                          int threads);
  // Runs the tasks already queued, then joins.
  ~ReaderPool();

  // Queues a task; false (and the task is dropped) once shutdown has begun.
  bool Post(Task task);
  void Shutdown();

 private:
  explicit ReaderPool(std::vector<std::unique_ptr<storage::Store>> stores);
  void Loop(storage::Store* store);

  std::vector<std::unique_ptr<storage::Store>> stores_;
  absl::Mutex mu_;
  absl::CondVar wake_;
  std::deque<Task> tasks_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_READER_POOL_H_
