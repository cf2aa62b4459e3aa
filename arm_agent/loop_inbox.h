#ifndef DRC_ARM_AGENT_LOOP_INBOX_H_
#define DRC_ARM_AGENT_LOOP_INBOX_H_

// What the server link hands the control loop: operator input and commands, each through an
// SpscRing mailbox.
//
// Producers: the link's callbacks, on its reader thread (one per connection) and, for a
// disconnect, its run thread. A ring has one producer, so each mailbox's pushes are serialised by
// a mutex of its own; the control loop, the only consumer, never takes those mutexes: popping is
// lock-free.
//
// Lockstep: the loop waits for an arrival instead of sleeping a period, so every push also
// counts an arrival and wakes it (WaitForArrival). In wall mode pushes wake nothing.

#include <atomic>
#include <cstdint>
#include <optional>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "arm_agent/spsc_ring.h"
#include "drc/v1/arm_link.pb.h"

namespace drc::arm {

// A message from the link other than operator input.
struct LoopCommand {
  enum class Kind { kMode, kEpisode, kLinkUp, kLinkDown, kParameters };
  Kind kind = Kind::kMode;
  drc::v1::ModeCommand mode;
  drc::v1::EpisodeCommand episode;
  // kLinkUp: the hello's answer's parameters; kParameters: new parameters.
  drc::v1::ArmParameters parameters;
};

// Thread-safety: PushInput and PushCommand from any thread; PopInput, PopCommand and
// WaitForArrival from the control loop's thread only.
class LoopInbox {
 public:
  explicit LoopInbox(bool lockstep) : lockstep_(lockstep) {}

  // Queues a sample; a full mailbox (256 samples) drops it and counts the drop.
  void PushInput(const drc::v1::OperatorInput& input);
  // Queues a command; a full mailbox (64 commands) drops it with an error in the log.
  void PushCommand(LoopCommand command);

  std::optional<drc::v1::OperatorInput> PopInput() { return inputs_.Pop(); }
  std::optional<LoopCommand> PopCommand() { return commands_.Pop(); }

  // Lockstep: waits until something was pushed since the arrival count `*seen` (then sets
  // `*seen` to the count now), `timeout_ns` passed or `stop` became true.
  void WaitForArrival(uint64_t* seen, int64_t timeout_ns, const std::atomic<bool>& stop);

  uint64_t dropped_inputs() const { return dropped_inputs_.load(); }

 private:
  void CountArrival();

  const bool lockstep_;
  SpscRing<drc::v1::OperatorInput, 256> inputs_;
  SpscRing<LoopCommand, 64> commands_;
  absl::Mutex input_push_mutex_;
  absl::Mutex command_push_mutex_;
  std::atomic<uint64_t> dropped_inputs_{0};

  absl::Mutex arrival_mutex_;
  absl::CondVar arrival_;
  uint64_t arrivals_ ABSL_GUARDED_BY(arrival_mutex_) = 0;
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_LOOP_INBOX_H_
