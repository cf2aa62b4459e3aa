#include "common/scheduling.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <thread>

namespace drc::common {
namespace {

TEST(SchedulingTest, PrioritiesOutsideTheRangeAreRefusedWithoutChangingTheThread) {
  for (int priority : {0, -1, kMaxRealtimePriority + 1}) {
    const absl::Status status = UseRealtimePriority(priority);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << priority;
    EXPECT_NE(status.message().find("outside 1.."), std::string::npos) << status;
  }
  EXPECT_FALSE(RunsRealtime());
}

TEST(SchedulingTest, NormalPriorityOnANormalThreadChangesNothing) {
  UseNormalPriority();
  EXPECT_FALSE(RunsRealtime());
  // A flag left at 0 asks for nothing.
  EXPECT_TRUE(ApplyRealtimePriorityFlag(0).ok());
  EXPECT_FALSE(RunsRealtime());
  EXPECT_EQ(ApplyRealtimePriorityFlag(-3).code(), absl::StatusCode::kInvalidArgument);
}

// Runs in a thread of its own, so the test process's main thread is never real-time.
TEST(SchedulingTest, ThreadsInheritRealtimeAndBulkThreadsLeaveIt) {
  std::thread([] {
    const absl::Status status = UseRealtimePriority(5);
    if (status.code() == absl::StatusCode::kPermissionDenied) {
      // Without the right the thread stays as it was, and the message says how to grant it.
      EXPECT_NE(status.message().find("CAP_SYS_NICE"), std::string::npos) << status;
      EXPECT_FALSE(RunsRealtime());
      return;
    }
    ASSERT_TRUE(status.ok()) << status;
    EXPECT_TRUE(RunsRealtime());
    bool child_realtime = false;
    bool child_after_leaving = true;
    std::thread([&] {
      child_realtime = RunsRealtime();
      UseNormalPriority();
      child_after_leaving = RunsRealtime();
    }).join();
    EXPECT_TRUE(child_realtime) << "a thread started by a real-time thread inherits its policy";
    EXPECT_FALSE(child_after_leaving);
    EXPECT_TRUE(RunsRealtime()) << "leaving changes only the calling thread";
    UseNormalPriority();
    EXPECT_FALSE(RunsRealtime());
  }).join();
}

// The current thread's SCHED_FIFO priority, 0 when it runs under another policy.
int FifoPriority() {
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) != 0 || policy != SCHED_FIFO) {
    return 0;
  }
  return param.sched_priority;
}

// A bulk thread that shares the input path's locks goes one step below it and stays real-time;
// at priority 1 it stays there; under normal scheduling nothing changes.
TEST(SchedulingTest, BelowInputIsOneRealtimeStepDown) {
  std::thread([] {
    UseRealtimePriorityBelowInput();
    EXPECT_FALSE(RunsRealtime()) << "a normal thread stays normal";
    if (!UseRealtimePriority(5).ok()) GTEST_SKIP() << "no right to SCHED_FIFO here";
    std::thread([] {
      UseRealtimePriorityBelowInput();
      EXPECT_EQ(FifoPriority(), 4);
    }).join();
    EXPECT_EQ(FifoPriority(), 5) << "only the calling thread changes";
    ASSERT_TRUE(UseRealtimePriority(1).ok());
    UseRealtimePriorityBelowInput();
    EXPECT_EQ(FifoPriority(), 1) << "real-time's lowest priority is kept, not left";
    UseNormalPriority();
  }).join();
}

// The answer agrees with what a thread gets when it asks, and asking changes no thread of ours.
TEST(SchedulingTest, RealtimeAllowedSaysWhatAThreadWouldGetAndChangesNothing) {
  const bool allowed = RealtimeAllowed();
  EXPECT_FALSE(RunsRealtime());
  bool granted = false;
  std::thread([&granted] { granted = UseRealtimePriority(1).ok(); }).join();
  EXPECT_EQ(allowed, granted);
}

}  // namespace
}  // namespace drc::common
