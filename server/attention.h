#ifndef DRC_SERVER_ATTENTION_H_
#define DRC_SERVER_ATTENTION_H_

// The needs-attention score the console uses to pick the arm to help next.
//
// Score in [0, 1] (0 = fine, 1 = needs the operator now), the maximum of these signals:
//   - e-stop latched: 1.0;
//   - sim ground truth says the episode is failing: 0.9;
//   - stuck: an episode is running, the arm is not held, and it has stood still
//     (core/stall_timer.h) for kStuckAfter_s; rises from 0.5 to 0.9 over the following 8 s;
//   - sim task error above kTaskErrorAlert_m: from 0.4 at that error to 0.8 at three times it;
//   - the operator is correcting it now: 0.5 (it has attention; the console shows why);
//   - the link is gone while an episode was running: 0.3.
//
// Thread-safety: ScoreAttention is pure.

#include <cstdint>
#include <string>
#include <vector>

namespace drc::server {

inline constexpr double kStuckAfter_s = 2.0;
inline constexpr double kTaskErrorAlert_m = 0.010;

struct AttentionInputs {
  bool connected = false;
  bool estop = false;
  bool hold = false;
  bool correcting = false;
  bool episode_running = false;
  bool has_ground_truth = false;
  bool failing = false;
  double task_error_m = 0;
  std::string phase;
  // Seconds the arm has stood still (core::StallTimer).
  double stalled_s = 0;
};

struct Attention {
  double score = 0;
  std::vector<std::string> reasons;
};

Attention ScoreAttention(const AttentionInputs& inputs);

}  // namespace drc::server

#endif  // DRC_SERVER_ATTENTION_H_
