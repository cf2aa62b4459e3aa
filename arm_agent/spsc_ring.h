#ifndef DRC_ARM_AGENT_SPSC_RING_H_
#define DRC_ARM_AGENT_SPSC_RING_H_

// A bounded single-producer single-consumer ring: the mailbox between the control loop and the
// agent's other threads. Push and Pop never block, never allocate and never take a lock, so the
// control loop can use them every cycle.

#include <array>
#include <atomic>
#include <cstddef>
#include <optional>
#include <utility>

namespace drc::arm {

// Thread-safety: exactly one thread may Push and exactly one (other) thread may Pop.
template <typename T, size_t kCapacity>
class SpscRing {
  static_assert(kCapacity >= 2 && (kCapacity & (kCapacity - 1)) == 0,
                "capacity must be a power of two");

 public:
  // False (and `value` untouched) when the ring is full.
  bool Push(T&& value) {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == kCapacity) return false;
    slots_[head & (kCapacity - 1)] = std::move(value);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool Push(const T& value) {
    T copy = value;
    return Push(std::move(copy));
  }

  // The oldest value, or nullopt when empty.
  std::optional<T> Pop() {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return std::nullopt;
    std::optional<T> out(std::move(slots_[tail & (kCapacity - 1)]));
    tail_.store(tail + 1, std::memory_order_release);
    return out;
  }

  bool Empty() const {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }

 private:
  std::array<T, kCapacity> slots_{};
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_SPSC_RING_H_
