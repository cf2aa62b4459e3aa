#ifndef DRC_CORE_INTERVENTION_H_
#define DRC_CORE_INTERVENTION_H_

// Intervention accounting (the paper's metric): an intervention step is a control step during
// which the pedal is held; the rate is intervention steps / steps of the episode. And what each
// recorded step was (its segment), the unit training selects corrections by.

#include <cstdint>

namespace drc::core {

// The segment of a recorded step; the values are drc.v1.StepSegment's.
enum class StepSegment : int {
  kAutonomous = 1,  // the policy alone
  kHeld = 2,        // DRC, pedal down: the operator's offset on the policy's target
  kDecaying = 3,    // DRC after release, while the offset keeps >= kDecayWindowFactor of itself
  kTakeover = 4,    // absolute or teleop, pedal down: the operator drives
};

// A released DRC offset counts as shaping the motion while its decay factor s is at least this
// (44 steps at r = 0.05): below it the policy's own target is over 90 % of what runs.
inline constexpr double kDecayWindowFactor = 0.1;

// `relative`: the step ran under DRC (the method recorded with it). `decay_factor`: the recorded
// s (1 while held, 0 when there is no offset).
constexpr StepSegment ClassifyStep(bool pedal_held, bool relative, double decay_factor) {
  if (pedal_held) return relative ? StepSegment::kHeld : StepSegment::kTakeover;
  if (relative && decay_factor >= kDecayWindowFactor) return StepSegment::kDecaying;
  return StepSegment::kAutonomous;
}

class InterventionCounter {
 public:
  void Reset() { steps_ = intervention_steps_ = 0; }
  void Record(bool pedal_held) {
    ++steps_;
    if (pedal_held) ++intervention_steps_;
  }
  int64_t steps() const { return steps_; }
  int64_t intervention_steps() const { return intervention_steps_; }
  // 0 for an episode without steps.
  double rate() const {
    return steps_ == 0 ? 0.0 : static_cast<double>(intervention_steps_) / steps_;
  }

 private:
  int64_t steps_ = 0;
  int64_t intervention_steps_ = 0;
};

}  // namespace drc::core

#endif  // DRC_CORE_INTERVENTION_H_
