#ifndef DRC_COMMON_SCHEDULING_H_
#define DRC_COMMON_SCHEDULING_H_

// Real-time scheduling for the threads that carry an operator's correction (drc-server's gRPC
// threads, an arm's link and control loop) and for those holding locks they take, and normal
// scheduling for the bulk work beside them that shares none (the server's query readers, the
// arm's recorder and policy loading). Which thread is which is written where it starts.
//
// Why: on a loaded host the Linux fair scheduler lets a woken thread wait for the running one's
// time slice, so a correction's p99 is the slice (14-56 ms measured here under load), not the
// network's ~0.2 ms. A SCHED_FIFO thread preempts fair threads as soon as it wakes
// (bench/server/fleet_bench
// --realtime-priority; docs/deployment.md "Real-time priority").
//
// Threads inherit the policy of the thread that creates them. A program that wants its input
// path real-time calls UseRealtimePriority first thing in main, so every thread a library starts
// later (gRPC's included) inherits it; each bulk thread calls UseNormalPriority as it starts,
// which does nothing when the process never asked for real-time.
//
// Thread-safety: the functions change or read only the calling thread; safe from any thread.

#include "absl/status/status.h"

namespace drc::common {

// The largest SCHED_FIFO priority accepted (Linux's range is 1-99; the top is left to the
// kernel's own threads, e.g. watchdogs).
inline constexpr int kMaxRealtimePriority = 98;

// Makes the calling thread SCHED_FIFO at `priority` (1..kMaxRealtimePriority).
// INVALID_ARGUMENT outside that range; PERMISSION_DENIED when the process may not (it needs root,
// CAP_SYS_NICE or an RLIMIT_RTPRIO of at least `priority`), with how to grant it.
absl::Status UseRealtimePriority(int priority);

// What a program's --realtime-priority flag does: nothing for 0 (normal scheduling), else
// UseRealtimePriority(priority).
absl::Status ApplyRealtimePriorityFlag(int priority);

// Returns the calling thread to normal (SCHED_OTHER) scheduling when it runs under a real-time
// policy; otherwise leaves it as it is (its nice value included).
void UseNormalPriority();

// For a thread that does bulk work but takes locks the input path takes (drc-server's view
// ticker and housekeeping): under a real-time policy, one priority below the one it
// runs at (at least 1), so it still preempts every fair thread (a preempted holder of those
// locks would hold the inputs behind it) but no longer delays an input-path thread that wakes
// while it runs; under normal scheduling it changes nothing.
void UseRealtimePriorityBelowInput();

// True when the calling thread runs under SCHED_FIFO or SCHED_RR.
bool RunsRealtime();

// True when this process may use SCHED_FIFO (root, CAP_SYS_NICE or an RLIMIT_RTPRIO above 0):
// tried on a short-lived thread, so no thread of the caller's changes.
bool RealtimeAllowed();

}  // namespace drc::common

#endif  // DRC_COMMON_SCHEDULING_H_
