#ifndef DRC_COMMON_ALLOCATION_COUNTER_H_
#define DRC_COMMON_ALLOCATION_COUNTER_H_

// Counts the heap blocks the calling thread allocates through operator new while a counter is
// alive. Linking drc_allocation_counter replaces the global operator new and delete with
// malloc and free (the standard's replaceable functions): for tests and benchmarks only, never
// for a program that ships.

#include <cstdint>

namespace drc::common {

class ScopedAllocationCounter {
 public:
  ScopedAllocationCounter();
  ~ScopedAllocationCounter();
  ScopedAllocationCounter(const ScopedAllocationCounter&) = delete;
  ScopedAllocationCounter& operator=(const ScopedAllocationCounter&) = delete;

  // Blocks allocated on this thread since construction (nested counters each count all).
  int64_t count() const { return count_; }

 private:
  int64_t count_ = 0;
  int64_t* outer_ = nullptr;
};

}  // namespace drc::common

#endif  // DRC_COMMON_ALLOCATION_COUNTER_H_
