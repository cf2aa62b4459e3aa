#ifndef DRC_ARM_AGENT_ARM_CLOCK_H_
#define DRC_ARM_AGENT_ARM_CLOCK_H_

// The time an arm's control loop runs on (DESIGN.md, "Clocks"; arm_link.proto, "Clocks").
//
//   wall      the loop wakes every period / time_scale on the steady clock; arm time is the
//             steady time since the clock was made, times time_scale (a time-scaled sim's
//             simulated seconds; a real arm's seconds at time_scale 1).
//   lockstep  the loop runs a step only when it has been answered; arm time is the number of
//             steps run times the control period, whatever the wall clock did meanwhile.
//
// The arm_time_s its telemetry reports reads this clock (the server's "stuck" rule uses it),
// and so does the stale-input watchdog in lockstep mode; on the wall clock the watchdog reads
// SteadyNs(), since it guards against input that stopped arriving in real time.
//
// Thread-safety: SteadyNs() may be called from any thread (an injected `steady_ns` must be
// thread-safe: the agent's control loop and recorder both read it); NowNs() and the
// accessors too in wall mode; in lockstep mode Advance() and NowNs() belong to the control
// loop's thread.

#include <atomic>
#include <cstdint>
#include <functional>

namespace drc::arm {

enum class ClockMode { kWall, kLockstep };

class ArmClock {
 public:
  // `steady_ns` reads a monotonic clock in nanoseconds (the process's steady clock when empty;
  // tests inject their own).
  ArmClock(ClockMode mode, double period_s, double time_scale,
           std::function<int64_t()> steady_ns = nullptr);

  ClockMode mode() const { return mode_; }
  bool lockstep() const { return mode_ == ClockMode::kLockstep; }

  // Arm time in nanoseconds since the clock was made.
  int64_t NowNs() const;

  // The steady clock itself (for wall-clock pacing and liveness timeouts, never for rules).
  int64_t SteadyNs() const;

  // Lockstep: the number of the step the clock will run next (1 for the first); the
  // Telemetry.clock_step of a step awaiting input. 0 in wall mode.
  uint64_t next_step() const { return lockstep() ? steps_run_ + 1 : 0; }

  // Lockstep: one control step has run (arm time moves on by one period). No-op in wall mode.
  void Advance() {
    if (lockstep()) steps_run_ += 1;
  }

 private:
  const ClockMode mode_;
  const int64_t period_ns_;
  const double time_scale_;
  const std::function<int64_t()> steady_ns_;
  const int64_t origin_ns_;
  uint64_t steps_run_ = 0;
};

// Calendar time: nanoseconds since the Unix epoch on the system clock, for the stamps of step
// records, episode events and telemetry. Never for pacing or rules (it may jump). Thread-safe.
int64_t UnixTimeNs();

}  // namespace drc::arm

#endif  // DRC_ARM_AGENT_ARM_CLOCK_H_
