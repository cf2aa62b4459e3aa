#include "core/stall_timer.h"

#include <algorithm>
#include <cmath>

namespace drc::core {

void StallTimer::Observe(int64_t now_ns, double x_m, double y_m, double z_m, double progress,
                         const std::string& episode_id) {
  const bool new_episode = !seen_ || episode_id != episode_id_;
  const bool progressed = progress >= 0 && progress > progress_ + 1e-6;
  const bool moved = std::hypot(x_m - x_m_, y_m - y_m_, z_m - z_m_) > kStallMotion_m;
  // A clock that went back (its source changed, e.g. from a wall clock to the arm's own) would
  // otherwise hold the stall at 0 until it caught up: start again from this sample.
  const bool clock_went_back = seen_ && now_ns < last_move_ns_;
  if (new_episode || progressed || moved || clock_went_back) {
    seen_ = true;
    last_move_ns_ = now_ns;
    x_m_ = x_m;
    y_m_ = y_m;
    z_m_ = z_m;
    episode_id_ = episode_id;
  }
  if (new_episode || progressed) progress_ = progress;
}

double StallTimer::StalledSeconds(int64_t now_ns) const {
  if (!seen_) return 0;
  return std::max<int64_t>(0, now_ns - last_move_ns_) * 1e-9;
}

}  // namespace drc::core
