// Counts heap allocations made by one chosen thread (every no-allocation test links it as
// cubed_alloc_counter, in its own executable): alloc_counter.cpp replaces the global
// operator new/delete of the test executable and interposes malloc/calloc/realloc/free
// (forwarding to glibc's __libc_* entry points), so an allocation by the loop through either
// path is seen. Interposition is off under ASan/TSan, which bring their own malloc.
#pragma once

#include <cstdint>

namespace cubed::test {

struct AllocationCounts {
  uint64_t operator_new = 0;  // operator new / new[] (any alignment)
  uint64_t malloc_family = 0; // malloc, calloc, realloc, memalign, posix_memalign, aligned_alloc
  uint64_t frees = 0;         // free and operator delete of a non-null pointer
  uint64_t total_allocations() const noexcept { return operator_new + malloc_family; }
};

// Starts / stops counting for the calling thread only; other threads are never counted.
void count_allocations_on_this_thread(bool on) noexcept;
AllocationCounts allocation_counts() noexcept;
void reset_allocation_counts() noexcept;
// False under sanitizers: only operator new is counted then.
bool malloc_interposed() noexcept;

}  // namespace cubed::test
