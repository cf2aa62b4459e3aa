#include "server/outgoing_queue.h"

#include <utility>

namespace drc::server {
namespace {

// More spare inputs than inputs that can be waiting at once would only hold memory: the queue
// holds one in flight and a few queued behind a slow write.
constexpr size_t kMaxSpare = 16;

}  // namespace

void CopyInputReusing(const v1::OperatorInput& from, v1::OperatorInput* to) {
  to->set_arm_id(from.arm_id());
  to->set_input_seq(from.input_seq());
  to->set_stamp_ns(from.stamp_ns());
  to->set_pedal(from.pedal());
  if (from.has_handle_displacement()) {
    *to->mutable_handle_displacement() = from.handle_displacement();
  } else {
    to->clear_handle_displacement();
  }
  to->set_has_gripper(from.has_gripper());
  to->set_gripper_opening(from.gripper_opening());
  to->set_method(from.method());
  to->set_decay_rate(from.decay_rate());
  to->set_motion_scale(from.motion_scale());
  to->set_operator_id(from.operator_id());
  to->set_answers_step(from.answers_step());
  to->set_indexing(from.indexing());
  // Fields of a newer console pass through as they did before this copy existed.
  const google::protobuf::Reflection* reflection = from.GetReflection();
  if (!reflection->GetUnknownFields(from).empty()) {
    google::protobuf::UnknownFieldSet* unknown = reflection->MutableUnknownFields(to);
    unknown->Clear();
    unknown->MergeFrom(reflection->GetUnknownFields(from));
  } else if (!reflection->GetUnknownFields(*to).empty()) {
    reflection->MutableUnknownFields(to)->Clear();
  }
}

OutgoingQueue::OutgoingQueue() { spare_.reserve(kMaxSpare); }

void OutgoingQueue::Ring::pop_front() {
  slots_[head_].message.Clear();
  head_ = (head_ + 1) % slots_.size();
  --count_;
}

OutgoingQueue::Outgoing& OutgoingQueue::Ring::push_back() {
  if (count_ == slots_.size()) {
    // Full (or never used): unroll into a vector twice the size, oldest first.
    std::vector<Outgoing> grown(slots_.empty() ? 8 : 2 * slots_.size());
    for (size_t i = 0; i < count_; ++i) {
      grown[i] = std::move(slots_[(head_ + i) % slots_.size()]);
    }
    slots_ = std::move(grown);
    head_ = 0;
  }
  Outgoing& slot = slots_[(head_ + count_) % slots_.size()];
  ++count_;
  return slot;
}

void OutgoingQueue::Ring::clear() {
  while (!empty()) pop_front();
}

void OutgoingQueue::Push(v1::ServerToArm message, bool bulk) {
  Outgoing& slot = (bulk ? bulk_ : urgent_).push_back();
  slot.message = std::move(message);
  slot.received_ns = 0;
}

void OutgoingQueue::PushInput(const v1::OperatorInput& input, uint64_t input_seq,
                              int64_t received_ns) {
  Outgoing& slot = urgent_.push_back();
  if (!slot.message.has_input() && !spare_.empty()) {
    slot.message.Swap(&spare_.back());
    spare_.pop_back();
  }
  v1::OperatorInput* copy = slot.message.mutable_input();
  CopyInputReusing(input, copy);
  copy->set_input_seq(input_seq);
  slot.received_ns = received_ns;
}

bool OutgoingQueue::Take(v1::ServerToArm& out, int64_t& received_ns) {
  Ring& ring = !urgent_.empty() ? urgent_ : bulk_;
  if (ring.empty()) return false;
  Outgoing& next = ring.front();
  out.Swap(&next.message);
  received_ns = next.received_ns;
  // `next` now holds what `out` held: an input already written is kept to be copied into.
  if (next.message.has_input() && spare_.size() < kMaxSpare) {
    spare_.emplace_back();
    spare_.back().Swap(&next.message);
  }
  ring.pop_front();
  return true;
}

void OutgoingQueue::Clear() {
  urgent_.clear();
  bulk_.clear();
}

}  // namespace drc::server
