#ifndef DRC_SERVER_SERIAL_WRITE_REACTOR_H_
#define DRC_SERVER_SERIAL_WRITE_REACTOR_H_

// The write half of a server bidirectional stream, shared by the arm and console streams: gRPC
// allows one write in flight, so messages wait in the derived stream's queue (under mu_) and
// Pump() starts the next one when the last write completed. Closing drops what is still queued
// and calls Finish exactly once, after the write in flight (if any) is done.
//
// A derived stream queues under mu_ and then calls Pump() without it; it tells what to send
// next through TakeNextLocked and what to drop through DropQueuedLocked.
//
// Thread-safety: every public method may be called from any thread (gRPC's callbacks, the
// hub's fan-out threads).

#include <cstdint>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "grpcpp/grpcpp.h"

namespace drc::server {

template <typename Request, typename Response>
class SerialWriteReactor : public grpc::ServerBidiReactor<Request, Response> {
 public:
  // Ends the stream with `status` once the write in flight completes; queued messages are
  // dropped. Only the first close counts.
  void CloseWith(const grpc::Status& status) ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      if (finishing_) return;
      StartFinishingLocked(status);
    }
    Pump();
  }

  void OnWriteDone(bool ok) final {
    {
      absl::MutexLock lock(&mu_);
      writing_ = false;
      if (!ok && !finishing_) {
        StartFinishingLocked(grpc::Status(grpc::StatusCode::UNAVAILABLE, write_failed_message_));
      }
    }
    if (ok) OnWritten();
    Pump();
  }

 protected:
  // `write_failed_message` is the status message when a write fails (the peer went away).
  explicit SerialWriteReactor(const char* write_failed_message)
      : write_failed_message_(write_failed_message) {}

  // Moves the next message to send into `out` and returns true, or returns false when none
  // waits. `stamp_ns` is passed on to BeforeWrite (0 when the message carries none).
  virtual bool TakeNextLocked(Response& out, int64_t& stamp_ns)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) = 0;
  // Forgets every queued message (the stream is closing).
  virtual void DropQueuedLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) = 0;
  // Called without the lock just before a message taken with `stamp_ns` is written.
  virtual void BeforeWrite(int64_t /*stamp_ns*/) {}
  // Called without the lock after a write completed.
  virtual void OnWritten() {}

  // Starts the next write, or Finish once closing and nothing is in flight.
  void Pump() ABSL_LOCKS_EXCLUDED(mu_) {
    int64_t stamp_ns = 0;
    bool finish = false;
    grpc::Status status;  // finish_status_, read under the lock
    {
      absl::MutexLock lock(&mu_);
      if (writing_ || finish_called_) return;
      if (finishing_) {
        finish_called_ = true;
        finish = true;
        status = finish_status_;
      } else {
        if (!TakeNextLocked(current_, stamp_ns)) return;
        writing_ = true;
      }
    }
    if (finish) {
      this->Finish(status);
      return;
    }
    BeforeWrite(stamp_ns);
    this->StartWrite(&current_);
  }

  absl::Mutex mu_;
  // Set once the stream starts closing; a derived stream queues nothing after it.
  bool finishing_ ABSL_GUARDED_BY(mu_) = false;

 private:
  void StartFinishingLocked(const grpc::Status& status) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    finishing_ = true;
    finish_status_ = status;
    DropQueuedLocked();
  }

  const char* const write_failed_message_;
  // The message being written: gRPC reads it until OnWriteDone.
  Response current_;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finish_called_ ABSL_GUARDED_BY(mu_) = false;
  grpc::Status finish_status_ ABSL_GUARDED_BY(mu_);
};

}  // namespace drc::server

#endif  // DRC_SERVER_SERIAL_WRITE_REACTOR_H_
