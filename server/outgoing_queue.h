#ifndef DRC_SERVER_OUTGOING_QUEUE_H_
#define DRC_SERVER_OUTGOING_QUEUE_H_

// The messages waiting to be written to one arm: urgent ones (operator inputs, acks, commands)
// before bulk ones (policy chunks, pings), first in first out within each, each with the time
// its cause reached the server.
//
// An operator input is copied (CopyInputReusing) into a message that carried an earlier input
// and has been written: once a stream has forwarded a few inputs, forwarding one allocates
// nothing here (the copy reuses that message's strings and sub-message; the queues are rings
// that only grow, and cleared slots hold nothing). gRPC's own serialisation buffers are not
// counted.
//
// Not thread-safe: the arm stream guards it with its write lock.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "drc/v1/arm_link.pb.h"

namespace drc::server {

// `*to = from`, keeping what `to` has allocated: protobuf's own copy deletes the handle
// displacement and allocates it again, this copies into it. Every field of OperatorInput is
// copied (outgoing_queue_test checks each one by reflection, so a new field cannot be missed).
void CopyInputReusing(const v1::OperatorInput& from, v1::OperatorInput* to);

class OutgoingQueue {
 public:
  OutgoingQueue();

  void Push(v1::ServerToArm message, bool bulk);
  // Queues `input` as urgent, numbered `input_seq`, stamped `received_ns`.
  void PushInput(const v1::OperatorInput& input, uint64_t input_seq, int64_t received_ns);
  // Moves the next message (urgent first) into `out` and its stamp into `received_ns` (0 for
  // messages not caused by an input); what `out` held is kept for reuse when it was an input.
  // False when nothing waits.
  bool Take(v1::ServerToArm& out, int64_t& received_ns);
  // Forgets every queued message.
  void Clear();
  size_t size() const { return urgent_.size() + bulk_.size(); }

 private:
  struct Outgoing {
    v1::ServerToArm message;
    int64_t received_ns = 0;
  };
  // A first-in first-out ring over a vector that doubles when full and never shrinks.
  class Ring {
   public:
    bool empty() const { return count_ == 0; }
    size_t size() const { return count_; }
    Outgoing& front() { return slots_[head_]; }
    void pop_front();
    // The slot to fill at the back (already counted).
    Outgoing& push_back();
    void clear();

   private:
    std::vector<Outgoing> slots_;
    size_t head_ = 0;
    size_t count_ = 0;
  };

  Ring urgent_;
  Ring bulk_;
  // Written input messages, ready to be copied into; at most kMaxSpare.
  std::vector<v1::ServerToArm> spare_;
};

}  // namespace drc::server

#endif  // DRC_SERVER_OUTGOING_QUEUE_H_
