#include "arm_agent/loop_inbox.h"

#include <chrono>
#include <utility>

#include "common/log.h"

namespace drc::arm {

void LoopInbox::PushInput(const drc::v1::OperatorInput& input) {
  {
    std::lock_guard<std::mutex> lock(input_push_mutex_);
    if (!inputs_.Push(input)) ++dropped_inputs_;
  }
  CountArrival();
}

void LoopInbox::PushCommand(LoopCommand command) {
  {
    std::lock_guard<std::mutex> lock(command_push_mutex_);
    if (!commands_.Push(std::move(command))) {
      common::ComponentLogger("arm")->error("command mailbox full; command dropped");
    }
  }
  CountArrival();
}

void LoopInbox::CountArrival() {
  if (!lockstep_) return;
  {
    std::lock_guard<std::mutex> lock(arrival_mutex_);
    ++arrivals_;
  }
  arrival_.notify_one();
}

void LoopInbox::WaitForArrival(uint64_t* seen, int64_t timeout_ns, const std::atomic<bool>& stop) {
  std::unique_lock<std::mutex> lock(arrival_mutex_);
  arrival_.wait_for(lock, std::chrono::nanoseconds(timeout_ns),
                    [&] { return arrivals_ != *seen || stop; });
  *seen = arrivals_;
}

}  // namespace drc::arm
