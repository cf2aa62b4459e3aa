#ifndef DRC_CORE_INTERVENTION_H_
#define DRC_CORE_INTERVENTION_H_

// Intervention accounting (the paper's metric): an intervention step is a control step during
// which the pedal is held; the rate is intervention steps / steps of the episode.

#include <cstdint>

namespace drc::core {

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
