#include "arm_agent/arm_clock.h"

#include <chrono>
#include <cmath>
#include <utility>

namespace drc::arm {
namespace {

int64_t ProcessSteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int64_t UnixTimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

ArmClock::ArmClock(ClockMode mode, double period_s, double time_scale,
                   std::function<int64_t()> steady_ns)
    : mode_(mode),
      period_ns_(static_cast<int64_t>(std::llround(period_s * 1e9))),
      time_scale_(time_scale),
      steady_ns_(steady_ns ? std::move(steady_ns) : std::function<int64_t()>(ProcessSteadyNs)),
      origin_ns_(steady_ns_()) {}

int64_t ArmClock::SteadyNs() const { return steady_ns_(); }

int64_t ArmClock::NowNs() const {
  if (lockstep()) return static_cast<int64_t>(steps_run_) * period_ns_;
  return static_cast<int64_t>(static_cast<double>(steady_ns_() - origin_ns_) * time_scale_);
}

}  // namespace drc::arm
