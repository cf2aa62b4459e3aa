// lock_check_bench: what Abseil's lock-order checks cost every absl::Mutex in a process
// (common/lock_checks.h), measured with them on (Debian's default) and then off, in one run.
//
// Each phase locks and unlocks a mutex of its own per thread (no contention in the program's own
// locks), alone or while holding a second one (gRPC takes nested locks on each message), on one
// thread and on two at once; with the checks on, every Lock also takes Abseil's one global spin
// lock, which is what the two-thread figures show. The on phases run first: Abseil cannot turn
// the checks back on under locks taken while they were off.
//
//   lock_check_bench [--locks 2000000] [--repeats 3]
//
// Prints ns per Lock + Unlock (the fastest of the repeats, the least disturbed by other work on
// the host) and the ratio on / off.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iterator>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "common/lock_checks.h"

namespace {

struct Case {
  const char* name;
  int threads;
  bool nested;
};

constexpr Case kCases[] = {
    {"1 thread, one lock", 1, false},
    {"2 threads, one lock each", 2, false},
    {"1 thread, a lock inside another", 1, true},
    {"2 threads, a lock inside another", 2, true},
};

// ns per Lock + Unlock of the inner mutex (an outer Lock + Unlock included when nested).
double Measure(const Case& c, int locks) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < c.threads; ++t) {
    threads.emplace_back([&c, locks] {
      absl::Mutex outer;
      absl::Mutex inner;
      for (int i = 0; i < locks; ++i) {
        if (c.nested) {
          absl::MutexLock hold(&outer);
          absl::MutexLock take(&inner);
        } else {
          absl::MutexLock take(&inner);
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  const std::chrono::duration<double, std::nano> elapsed = std::chrono::steady_clock::now() - start;
  return elapsed.count() / locks;
}

double Fastest(const Case& c, int locks, int repeats) {
  double best = Measure(c, locks);
  for (int r = 1; r < repeats; ++r) best = std::min(best, Measure(c, locks));
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int locks = 2000000;
  int repeats = 3;
  CLI::App app{"what Abseil's lock-order checks cost each absl::Mutex, on and then off"};
  app.add_option("--locks", locks, "Lock + Unlock pairs per thread and measurement")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--repeats", repeats, "measurements per case; the fastest is printed")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  constexpr int kCaseCount = static_cast<int>(std::size(kCases));
  double on[kCaseCount];
  for (int i = 0; i < kCaseCount; ++i) on[i] = Fastest(kCases[i], locks, repeats);
  drc::common::TurnOffLockOrderChecks();
  std::printf("absl::Mutex Lock + Unlock, ns (fastest of %d x %d), lock-order checks on / off:\n",
              repeats, locks);
  for (int i = 0; i < kCaseCount; ++i) {
    const double off = Fastest(kCases[i], locks, repeats);
    std::printf("  %-34s on %7.1f  off %7.1f  ratio %5.2f\n", kCases[i].name, on[i], off,
                on[i] / off);
  }
  return 0;
}
