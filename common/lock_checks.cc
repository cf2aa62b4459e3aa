#include "common/lock_checks.h"

#include "absl/synchronization/mutex.h"

namespace drc::common {

void TurnOffLockOrderChecks() {
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
}

}  // namespace drc::common
