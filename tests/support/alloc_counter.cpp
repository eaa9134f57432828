#include "alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CUBED_INTERPOSE_MALLOC 0
#else
#define CUBED_INTERPOSE_MALLOC 1
#endif

namespace {

// A plain thread_local bool in the executable: static TLS, reading it never allocates, so the
// hooks below may use it even while glibc is setting up a thread.
thread_local bool t_counting = false;
std::atomic<uint64_t> g_new{0};
std::atomic<uint64_t> g_malloc{0};
std::atomic<uint64_t> g_free{0};

void note(std::atomic<uint64_t>& counter) noexcept {
  if (t_counting) counter.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

namespace cubed::test {
void count_allocations_on_this_thread(bool on) noexcept { t_counting = on; }
AllocationCounts allocation_counts() noexcept {
  return {g_new.load(std::memory_order_relaxed), g_malloc.load(std::memory_order_relaxed),
          g_free.load(std::memory_order_relaxed)};
}
void reset_allocation_counts() noexcept {
  g_new.store(0, std::memory_order_relaxed);
  g_malloc.store(0, std::memory_order_relaxed);
  g_free.store(0, std::memory_order_relaxed);
}
bool malloc_interposed() noexcept { return CUBED_INTERPOSE_MALLOC != 0; }
}  // namespace cubed::test

#if CUBED_INTERPOSE_MALLOC
// glibc 2.36 still exports its allocator under these names; calling them directly avoids the
// dlsym(RTLD_NEXT) bootstrap problem (dlsym itself calls calloc).
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  note(g_malloc);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  note(g_malloc);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  note(g_malloc);
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr) note(g_free);
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t n) {
  note(g_malloc);
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note(g_malloc);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  note(g_malloc);
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"
#endif

// The replacement pairs are malloc/free by design; GCC 12 cannot see that new and delete are
// both replaced here and warns about the pairing at inlined call sites.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
void* counted_new(std::size_t n, std::size_t alignment) {
  note(g_new);
  // With malloc interposed, the malloc below is seen as well; only the total must be zero.
  void* p = alignment <= alignof(std::max_align_t) ? std::malloc(n == 0 ? 1 : n)
                                                   : std::aligned_alloc(alignment, (n + alignment - 1) / alignment * alignment);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void counted_delete(void* p) noexcept {
#if !CUBED_INTERPOSE_MALLOC
  if (p != nullptr) note(g_free);
#endif
  std::free(p);
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n, 0); }
void* operator new[](std::size_t n) { return counted_new(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
