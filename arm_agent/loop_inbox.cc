#include "arm_agent/loop_inbox.h"

#include <chrono>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "common/log.h"

namespace drc::arm {

void LoopInbox::PushInput(const drc::v1::OperatorInput& input) {
  {
    absl::MutexLock lock(&input_push_mutex_);
    if (!inputs_.Push(input)) ++dropped_inputs_;
  }
  CountArrival();
}

void LoopInbox::PushCommand(LoopCommand command) {
  {
    absl::MutexLock lock(&command_push_mutex_);
    if (!commands_.Push(std::move(command))) {
      common::ComponentLogger("arm")->error("command mailbox full; command dropped");
    }
  }
  CountArrival();
}

void LoopInbox::CountArrival() {
  if (!lockstep_) return;
  {
    absl::MutexLock lock(&arrival_mutex_);
    ++arrivals_;
  }
  arrival_.Signal();
}

void LoopInbox::WaitForArrival(uint64_t* seen, int64_t timeout_ns, const std::atomic<bool>& stop) {
  absl::MutexLock lock(&arrival_mutex_);
  const absl::Time deadline = absl::Now() + absl::Nanoseconds(timeout_ns);
  while (arrivals_ == *seen && !stop) {
    if (arrival_.WaitWithDeadline(&arrival_mutex_, deadline)) break;  // timed out
  }
  *seen = arrivals_;
}

}  // namespace drc::arm
