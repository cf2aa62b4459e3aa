#include "common/allocation_counter.h"

#include <cstdlib>
#include <new>

namespace drc::common {
// The innermost live counter of this thread (an inner one hands its count to the outer one
// when it ends); read by operator new below.
thread_local int64_t* active_allocation_counter = nullptr;

ScopedAllocationCounter::ScopedAllocationCounter() : outer_(active_allocation_counter) {
  active_allocation_counter = &count_;
}

ScopedAllocationCounter::~ScopedAllocationCounter() {
  if (outer_ != nullptr) *outer_ += count_;
  active_allocation_counter = outer_;
}

}  // namespace drc::common

// GCC pairs the malloc in a replacement operator new with the delete it sees and would warn that
// free() meets new; the pair below is the standard's replacement, consistent by construction.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  if (int64_t* counter = drc::common::active_allocation_counter) ++*counter;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

#pragma GCC diagnostic pop
