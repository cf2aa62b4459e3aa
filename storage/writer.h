#ifndef DRC_STORAGE_WRITER_H_
#define DRC_STORAGE_WRITER_H_

// The single writer of a store: a thread and a queue that gather whatever work has arrived into
// one transaction (group commit), commit it, and then tell each submitter the outcome. With
// synchronous=FULL one fsync covers every batch of the group, which is what keeps durable
// acknowledgements cheap under load.
//
// Thread-safety: every public method may be called from any thread. Work and done callbacks run
// on the writer thread, in submission order; they must not block for long and must not call
// Flush() or Stop().

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "storage/store.h"

namespace drc::storage {

struct WriterOptions {
  // A transaction closes once its work adds up to this weight (steps count one each).
  size_t max_weight_per_transaction = 20000;
};

class Writer {
 public:
  // Runs inside the open transaction. Records its own results in what it captures.
  using Work = std::function<void(Store& store)>;
  // Runs after the commit: ok means everything the work wrote is durable.
  using Done = std::function<void(const absl::Status& commit)>;
  using StepsDone = std::function<void(const absl::Status& commit, StepInsertResult result)>;

  struct Counters {
    uint64_t transactions = 0;
    uint64_t failed_transactions = 0;
    uint64_t steps_inserted = 0;
    uint64_t steps_duplicate = 0;
    // Refused for good (StepInsertResult::rejected) and not stored for now (::failed).
    uint64_t steps_rejected = 0;
    uint64_t steps_failed = 0;
  };

  static absl::StatusOr<std::unique_ptr<Writer>> Open(const StoreOptions& store_options,
                                                      WriterOptions options = {});
  // Stops (committing what is queued).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Queues work. FAILED_PRECONDITION once Stop() has begun; then neither callback runs.
  absl::Status Submit(Work work, Done done, size_t weight = 1);
  // Queues steps for InsertSteps; `done` gets the commit status and what was stored.
  absl::Status SubmitSteps(std::vector<StepRow> steps, StepsDone done);

  // Blocks until everything submitted before the call has committed (or failed).
  void Flush();
  // Commits what is queued, then ends the thread. Idempotent.
  void Stop();

  // Total weight waiting (not yet in a transaction).
  size_t queued_weight() const;
  Counters counters() const;

 private:
  struct Item {
    Work work;
    Done done;
    size_t weight;
  };
  Writer(std::unique_ptr<Store> store, WriterOptions options);
  void Loop();

  std::unique_ptr<Store> store_;
  WriterOptions options_;
  mutable absl::Mutex mu_;
  absl::CondVar wake_;
  std::deque<Item> queue_ ABSL_GUARDED_BY(mu_);
  size_t queued_weight_ ABSL_GUARDED_BY(mu_) = 0;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  Counters counters_ ABSL_GUARDED_BY(mu_);
  std::thread thread_;
};

}  // namespace drc::storage

#endif  // DRC_STORAGE_WRITER_H_
