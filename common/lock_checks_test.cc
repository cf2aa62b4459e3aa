#include "common/lock_checks.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "absl/synchronization/mutex.h"

namespace drc::common {
namespace {

// Takes two mutexes in one order and then in the other: a lock-order cycle, which Abseil's
// checks abort on where they are on (Debian's build, and this test binary, which keeps them).
void LockInBothOrders() {
  absl::Mutex a;
  absl::Mutex b;
  {
    absl::MutexLock first(&a);
    absl::MutexLock second(&b);
  }
  {
    absl::MutexLock first(&b);
    absl::MutexLock second(&a);
  }
}

TEST(LockChecksTest, AProgramThatTurnsThemOffDoesNotAbortOnALockOrderCycle) {
  EXPECT_EXIT(
      {
        TurnOffLockOrderChecks();
        LockInBothOrders();
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace drc::common
