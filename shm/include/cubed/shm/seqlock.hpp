#pragma once
// Seqlock<T>: one writer, any number of readers, placed in shared memory.
//
// Modelled on rigtorp/Seqlock, but race-free in the C++ memory model (Boehm, "Can seqlocks
// get along with programming language memory models?", MSPC 2012, its fence-based reader):
// the payload lives in std::atomic<uint64_t> words accessed
// with relaxed ordering, and fences order them against the sequence counter. A plain memcpy
// of the payload would be a data race, and compiler-only fences tear on ARM (the cube's Pi).
//
// Lock-free atomics are address-free ([atomics.lockfree]), which is what makes them valid
// across processes mapping the segment at different addresses. The object holds no pointers.
//
// The writer never waits, and keeps its counter in its own (private) memory: store() takes it
// by reference and only ever stores it into the shared one, never loads it from there. So a
// foreign write to the shared counter (a bug, or a process that could write the segment) costs
// at most the reads that overlap it until the writer's next store, never a permanent odd/even
// flip. Readers retry for at most `budget_ns` of CLOCK_MONOTONIC (the vDSO: no syscall) and then
// answer ReadResult::busy: a writer killed mid-write leaves the counter odd for ever. A reader
// that keeps a StuckCounter spins that budget once per odd value: a later read that finds the
// same odd value answers busy at once, so polling a dead writer every cycle costs nothing.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <cubed/shm/clock.hpp>

namespace cubed::shm {

enum class ReadResult : uint8_t {
  ok,    // `out` holds one consistent snapshot
  busy,  // the writer was mid-write on every attempt (or died mid-write); `out` untouched
};

// Default time bound of a read: an uncontended read takes tens of ns, a publish ~100 ns, so
// 2 ms rides out a writer preempted between its two counter stores on a loaded machine without
// letting a reader spin on a dead writer for long. The clock is read only after a first failed
// attempt: an uncontended read costs no clock read at all.
inline constexpr int64_t kDefaultReadBudgetNs = 2'000'000;

namespace detail {
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
  asm volatile("yield" ::: "memory");
#endif
}
}  // namespace detail

// A reader's note of the one odd counter value that outlasted a whole read budget: its writer
// died mid-write (or stays stopped in one). A read that finds that same odd value again answers
// busy at once instead of spinning its budget again; any other value (the writer's next store,
// another write) is read as usual, so a writer that resumes is read again at its next store.
// It lives in the reader's own memory, never in the segment. A relaxed atomic: threads sharing
// one reader may race on it, and it only ever decides how long a read may spin, never what an
// ok read returns (that is the counter's acquire/release protocol alone).
class StuckCounter {
 public:
  StuckCounter() noexcept = default;
  StuckCounter(const StuckCounter& o) noexcept : odd_(o.value()) {}
  StuckCounter& operator=(const StuckCounter& o) noexcept {
    odd_.store(o.value(), std::memory_order_relaxed);
    return *this;
  }
  // The odd value given up on, or 0 (even: none).
  [[nodiscard]] uint64_t value() const noexcept { return odd_.load(std::memory_order_relaxed); }
  void remember(uint64_t odd) noexcept { odd_.store(odd, std::memory_order_relaxed); }
  void forget() noexcept { remember(0); }

 private:
  std::atomic<uint64_t> odd_{0};
};

template <class T>
class alignas(64) Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock<T> copies T word by word");
  static_assert(std::atomic<uint64_t>::is_always_lock_free,
                "lock-free (address-free) atomics are required across processes");

 public:
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(uint64_t) - 1) / sizeof(uint64_t);

  Seqlock() noexcept = default;
  Seqlock(const Seqlock&) = delete;
  Seqlock& operator=(const Seqlock&) = delete;

  // Single writer only. Wait-free: two counter stores and kWords relaxed stores. `seq` is the
  // writer's private copy of the counter (even, 0 for a fresh Seqlock); it advances by 2.
  void store(const T& value, uint64_t& seq) noexcept {
    uint64_t buf[kWords] = {};
    std::memcpy(buf, &value, sizeof(T));
    const uint64_t s = seq & ~uint64_t{1};
    seq = s + 2;
    seq_.store(s + 1, std::memory_order_relaxed);
#if defined(__SANITIZE_THREAD__)
    // TSan does not model stand-alone fences (GCC warns -Wtsan). Release on every word is
    // strictly stronger than the fence below and orders the odd counter before each word.
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_release);
#else
    std::atomic_thread_fence(std::memory_order_release);  // odd counter before any word
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_relaxed);
#endif
    seq_.store(s + 2, std::memory_order_release);  // words before the even counter
  }

  // Any number of readers; no syscall, no allocation. `out` is written only on ok.
  [[nodiscard]] ReadResult load(T& out, int64_t budget_ns = kDefaultReadBudgetNs) const noexcept {
    return bounded_load(out, nullptr, budget_ns);
  }
  // The same, and busy at once on the odd value `stuck` holds; a read that spins its whole budget
  // on one odd value leaves that value in `stuck`.
  [[nodiscard]] ReadResult load(T& out, StuckCounter& stuck, int64_t budget_ns = kDefaultReadBudgetNs) const noexcept {
    return bounded_load(out, &stuck, budget_ns);
  }

  // The raw counter: even = at rest, odd = a write in progress (or a writer died in one).
  [[nodiscard]] uint64_t sequence() const noexcept { return seq_.load(std::memory_order_acquire); }

 private:
  ReadResult bounded_load(T& out, StuckCounter* stuck, int64_t budget_ns) const noexcept {
    uint64_t buf[kWords];
    int64_t give_up_ns = 0;  // 0 before the first attempt, -1 after it, then the deadline
    uint64_t odd_seen = 0;   // the odd value of every attempt so far, 0 if any differed or was even
    bool first = true;
    for (;; detail::cpu_relax()) {
      if (give_up_ns == 0) {
        give_up_ns = -1;  // the first attempt reads no clock
      } else {
        const int64_t now = monotonic_ns();
        if (give_up_ns < 0) give_up_ns = now + budget_ns;
        else if (now >= give_up_ns) {
          if (stuck != nullptr && odd_seen != 0) stuck->remember(odd_seen);
          return ReadResult::busy;
        }
      }
      const uint64_t s0 = seq_.load(std::memory_order_acquire);  // words after this load
      if (s0 & 1U) {
        if (first) {
          if (stuck != nullptr && s0 == stuck->value()) return ReadResult::busy;  // given up on before
          odd_seen = s0;
        } else if (s0 != odd_seen) {
          odd_seen = 0;  // the counter moved: a live writer, not a stuck one
        }
        first = false;
        continue;
      }
      first = false;
      odd_seen = 0;
#if defined(__SANITIZE_THREAD__)
      // Acquire on every word orders the final counter load after it (see store()).
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_acquire);
#else
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);  // words before the re-check
#endif
      const uint64_t s1 = seq_.load(std::memory_order_relaxed);
      if (s0 == s1) {
        std::memcpy(&out, buf, sizeof(T));
        return ReadResult::ok;
      }
    }
  }

  std::atomic<uint64_t> seq_{0};
  std::atomic<uint64_t> words_[kWords] = {};
};

}  // namespace cubed::shm
