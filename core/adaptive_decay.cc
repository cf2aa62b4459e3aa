#include "core/adaptive_decay.h"

#include <algorithm>
#include <cmath>

namespace drc::core {

namespace {
// The rate whose half-life is `factor` times that of `base_rate`:
// (1 - r)^(h factor) = 1/2 with (1 - base)^h = 1/2, so 1 - r = (1 - base)^(1 / factor).
double RateForFactor(double base_rate, double factor) {
  return 1.0 - std::pow(1.0 - base_rate, 1.0 / factor);
}
}  // namespace

void AdaptiveDecay::Reset(double base_rate) {
  base_rate_ = base_rate;
  factor_ = 1.0;
  rate_ = base_rate;
}

void AdaptiveDecay::OnPressEnded(const Offset& decaying_at_press, const Offset& at_release) {
  const Eigen::Vector3d before = decaying_at_press.translation_m;
  const Eigen::Vector3d added = at_release.translation_m - before;
  if (before.norm() < kMinOffsetM || added.norm() < kMinOffsetM) return;
  const double cosine = added.dot(before) / (added.norm() * before.norm());
  if (cosine > 0.5) {
    factor_ = std::min(factor_ * 2.0, kGrowLimit);
  } else if (cosine < -0.5) {
    factor_ = std::max(factor_ / 2.0, 1.0 / kShrinkLimit);
  }
  rate_ = base_rate_ <= 0.0 ? 0.0 : RateForFactor(base_rate_, factor_);
}

}  // namespace drc::core
