#ifndef DRC_COMMON_LOCK_CHECKS_H_
#define DRC_COMMON_LOCK_CHECKS_H_

// Abseil's lock-order checks: off in the programs, on in the tests.
//
// Debian's Abseil is built without NDEBUG, so every absl::Mutex in a process that links it (ours
// and gRPC's) runs Abseil's debug-mode deadlock detection unless told otherwise: each Lock looks
// the mutex up in one process-wide lock-order graph under one global spin lock (and each Unlock
// updates the thread's list of held locks), and each destroyed Mutex is removed from the graph.
// Every thread's locking then passes through that one lock: 3.0-3.7 times the cost of a Lock and
// Unlock (bench/server/lock_check_bench, both settings in one run), and a thread preempted while it
// holds the spin lock stalls every other thread's next Lock.
//
// The programs (drc-server, drc-arm, drc-console, drc-policy, drc-experiment and the benchmarks
// that stand in for them) call TurnOffLockOrderChecks first thing in main. The unit tests do not,
// so a lock-order cycle in our code still aborts a test with both locks' stacks.
//
// Thread-safety: call it before the program starts a thread; Abseil reads the setting on every
// Lock.

namespace drc::common {

void TurnOffLockOrderChecks();

}  // namespace drc::common

#endif  // DRC_COMMON_LOCK_CHECKS_H_
