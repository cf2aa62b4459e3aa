#include "common/scheduling.h"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "absl/strings/str_cat.h"

namespace drc::common {
namespace {

// The calling thread's real-time priority (SCHED_FIFO or SCHED_RR, with that policy in
// *policy), or 0 when it runs under another policy.
int RealtimePriority(int* policy) {
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), policy, &param) != 0) return 0;
  return *policy == SCHED_FIFO || *policy == SCHED_RR ? param.sched_priority : 0;
}

}  // namespace

absl::Status UseRealtimePriority(int priority) {
  if (priority < 1 || priority > kMaxRealtimePriority) {
    return absl::InvalidArgumentError(
        absl::StrCat("real-time priority ", priority, " is outside 1..", kMaxRealtimePriority));
  }
  const sched_param param{.sched_priority = priority};
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error == EPERM) {
    return absl::PermissionDeniedError(absl::StrCat(
        "SCHED_FIFO priority ", priority,
        " is not allowed for this process: run it as root, grant it CAP_SYS_NICE (systemd: "
        "AmbientCapabilities=CAP_SYS_NICE) or raise its real-time limit (ulimit -r ",
        priority, ", systemd: LimitRTPRIO=", priority, "); or leave --realtime-priority at 0"));
  }
  if (error != 0) {
    return absl::InternalError(
        absl::StrCat("pthread_setschedparam(SCHED_FIFO, ", priority, "): ", std::strerror(error)));
  }
  return absl::OkStatus();
}

absl::Status ApplyRealtimePriorityFlag(int priority) {
  return priority == 0 ? absl::OkStatus() : UseRealtimePriority(priority);
}

void UseNormalPriority() {
  if (!RunsRealtime()) return;
  const sched_param param{.sched_priority = 0};
  // Lowering one's own priority is always allowed.
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

void UseRealtimePriorityBelowInput() {
  int policy = SCHED_OTHER;
  const int priority = RealtimePriority(&policy);
  if (priority <= 1) return;
  const sched_param param{.sched_priority = priority - 1};
  // Lowering one's own priority is always allowed.
  pthread_setschedparam(pthread_self(), policy, &param);
}

bool RunsRealtime() {
  int policy = SCHED_OTHER;
  return RealtimePriority(&policy) > 0;
}

bool RealtimeAllowed() {
  bool allowed = false;
  std::thread([&allowed] { allowed = UseRealtimePriority(1).ok(); }).join();
  return allowed;
}

}  // namespace drc::common
