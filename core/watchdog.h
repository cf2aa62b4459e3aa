#ifndef DRC_CORE_WATCHDOG_H_
#define DRC_CORE_WATCHDOG_H_

// Stale-input watchdog: an operator command is trusted only while messages keep arriving. When
// the pedal is held but nothing arrived for `timeout_ns` (100 ms by default), the pedal counts as
// released, so a stale non-zero command is never kept applied (DRC then decays; absolute and
// teleop hold the pose).

#include <cstdint>

namespace drc::core {

// Not thread-safe: owned by the control loop. Time is any monotonic clock in nanoseconds.
class StaleInputWatchdog {
 public:
  static constexpr int64_t kDefaultTimeoutNs = 100'000'000;

  explicit StaleInputWatchdog(int64_t timeout_ns = kDefaultTimeoutNs) : timeout_ns_(timeout_ns) {}

  // A message arrived at now_ns.
  void Feed(int64_t now_ns) {
    last_feed_ns_ = now_ns;
    fed_ = true;
  }
  // Forget every message (e.g. when the link to the server drops).
  void Clear() { fed_ = false; }

  // True when the last message is at most timeout_ns old.
  bool IsFresh(int64_t now_ns) const { return fed_ && now_ns - last_feed_ns_ <= timeout_ns_; }

  int64_t timeout_ns() const { return timeout_ns_; }

 private:
  int64_t timeout_ns_;
  int64_t last_feed_ns_ = 0;
  bool fed_ = false;
};

}  // namespace drc::core

#endif  // DRC_CORE_WATCHDOG_H_
