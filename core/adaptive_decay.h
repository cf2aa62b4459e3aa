#ifndef DRC_CORE_ADAPTIVE_DECAY_H_
#define DRC_CORE_ADAPTIVE_DECAY_H_

// An adaptive DRC decay rate (the paper's future work), driven by what the operator does next.
//
// The fixed law lets every released offset fade with one half-life. Whether that was too fast
// or too slow shows at the operator's next press on the same arm:
//   - if the new press pushes on in the direction of the offset still decaying (the correction
//     was still needed when it faded), the half-life doubles;
//   - if it pulls back against it (a counter-correction: the offset outlived its use), the
//     half-life halves;
//   - otherwise (no offset left at the press, or a push across it) it stays.
// "On in the direction" means the translation the press added makes an angle of less than 60°
// with the translation still decaying when it began ("back against it": more than 120°),
// counted only when the decaying offset is at least kMinOffsetM and the press added at least
// kMinOffsetM. The half-life stays within
// [base / kShrinkLimit, base * kGrowLimit] and goes back to the base at each episode.
//
// Promises (core/adaptive_decay_test.cc): the rate is always within those bounds; it changes
// only when a press ends (so with the operator idle the decay factor falls monotonically, as in
// the fixed law); and since the law it feeds starts every press from the offset as decayed by
// then, a change of rate never makes the target jump.
//
// Not thread-safe: owned by the correction law.

#include "core/pose.h"

namespace drc::core {

class AdaptiveDecay {
 public:
  static constexpr double kGrowLimit = 8.0;
  static constexpr double kShrinkLimit = 2.0;
  static constexpr double kMinOffsetM = 0.001;

  // `base_rate` in [0, 1): the configured rate per control step.
  explicit AdaptiveDecay(double base_rate = 0.05) { Reset(base_rate); }

  // Back to `base_rate` (start of an episode, or a new configured rate).
  void Reset(double base_rate);

  // A press ended: `decaying_at_press` is the offset that was still decaying when it began,
  // `at_release` the full offset when it ended.
  void OnPressEnded(const Offset& decaying_at_press, const Offset& at_release);

  // The rate per control step to decay with now.
  double rate() const { return rate_; }
  double base_rate() const { return base_rate_; }
  // The half-life now as a multiple of the base one (1 = unchanged).
  double half_life_factor() const { return factor_; }

 private:
  double base_rate_ = 0.05;
  double factor_ = 1.0;
  double rate_ = 0.05;
};

}  // namespace drc::core

#endif  // DRC_CORE_ADAPTIVE_DECAY_H_
