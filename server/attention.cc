#include "server/attention.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace drc::server {

Attention ScoreAttention(const AttentionInputs& in) {
  Attention a;
  auto raise = [&a](double score, std::string reason) {
    a.score = std::max(a.score, score);
    a.reasons.push_back(std::move(reason));
  };
  if (!in.connected) {
    if (in.episode_running) raise(0.3, "link lost mid-episode");
    return a;
  }
  if (in.estop) raise(1.0, "e-stop latched");
  if (in.has_ground_truth && in.failing) {
    raise(0.9, in.phase.empty() ? "sim: failing" : absl::StrFormat("sim: failing in %s", in.phase));
  }
  if (in.episode_running && !in.hold && !in.estop && in.stalled_s >= kStuckAfter_s) {
    double extra = std::min(1.0, (in.stalled_s - kStuckAfter_s) / 8.0);
    raise(0.5 + 0.4 * extra, absl::StrFormat("stuck %.1f s", in.stalled_s));
  }
  if (in.has_ground_truth && in.task_error_m > kTaskErrorAlert_m) {
    double over = std::min(1.0, (in.task_error_m - kTaskErrorAlert_m) / (2 * kTaskErrorAlert_m));
    raise(0.4 + 0.4 * over,
          absl::StrFormat("sim: %s error %.0f mm", in.phase.empty() ? "task" : in.phase,
                          in.task_error_m * 1000));
  }
  if (in.correcting) raise(0.5, "correcting");
  return a;
}

}  // namespace drc::server
