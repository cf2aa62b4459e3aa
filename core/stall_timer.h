#ifndef DRC_CORE_STALL_TIMER_H_
#define DRC_CORE_STALL_TIMER_H_

// How long an arm has stood still: neither its gripper moved by more than kStallMotion_m nor its
// task progress advanced. Fed one sample at a time (telemetry, or what an operator sees of it);
// a new episode restarts the clock. The server's needs-attention score ("stuck") and the
// simulated expert's engage rule both read it, each from the samples it gets.
//
// Thread-safety: none; one owner.

#include <cstdint>
#include <string>

namespace drc::core {

inline constexpr double kStallMotion_m = 0.002;

class StallTimer {
 public:
  // One sample at `now_ns` (a monotonic clock; a sample earlier than the last move restarts the
  // timer): the gripper position and the task progress (negative when unknown) in episode
  // `episode_id`.
  void Observe(int64_t now_ns, double x_m, double y_m, double z_m, double progress,
               const std::string& episode_id);
  // Seconds from the last move (or the episode's first sample) to `now_ns`; 0 before any sample.
  double StalledSeconds(int64_t now_ns) const;

 private:
  bool seen_ = false;
  int64_t last_move_ns_ = 0;
  double x_m_ = 0, y_m_ = 0, z_m_ = 0;
  double progress_ = -1;
  std::string episode_id_;
};

}  // namespace drc::core

#endif  // DRC_CORE_STALL_TIMER_H_
