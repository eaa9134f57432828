// The data-ready line as the loop sees it: block until the IMU signals a new sample, and say
// when that happened by the kernel's clock. On the cube this is a GPIO rising edge timestamped
// in the interrupt handler; in tests it is a timerfd on CLOCK_MONOTONIC at the configured period.
#pragma once

#include <signal.h>

#include <cstdint>

namespace cubed::hw {

struct Edge {
  enum class Kind : uint8_t {
    edge,     // a data-ready edge arrived
    timeout,  // none within the timeout: the caller polls the sensors' status registers instead
    error,    // the wait itself failed (errno in `error`)
  };

  Kind kind = Kind::timeout;
  // Edge: the kernel's timestamp of the (newest) edge, CLOCK_MONOTONIC ns.
  // Timeout/error: CLOCK_MONOTONIC ns when the wait gave up.
  int64_t edge_time_ns = 0;
  // Edges that arrived since the previous wait and were not returned: the source drains its
  // queue and reports the newest edge; this counts the older ones it skipped.
  uint32_t skipped = 0;
  int error = 0;
};

class DataReady {
 public:
  virtual ~DataReady() = default;

  // Blocks for at most timeout_ns; 0 (or less) looks once without blocking. Never allocates, never throws; the only syscalls are the
  // wait (ppoll) and the read of the event. A signal that interrupts the wait ends it at once:
  // Kind::error with error EINTR (the caller checks its stop flag).
  virtual Edge wait(int64_t timeout_ns) noexcept = 0;

  // For messages: "gpiochip0:17", "timerfd 5 ms".
  virtual const char* name() const noexcept = 0;

  // The signal mask in force during the wait only (ppoll's atomic mask): the loop's thread
  // keeps its stop signals blocked while it works and unblocks them here, so a SIGTERM can
  // never slip in between its check of the stop flag and the wait (ppoll(2)). Without it the
  // wait keeps the thread's own mask.
  void set_wait_mask(const sigset_t& mask) noexcept {
    wait_mask_ = mask;
    has_wait_mask_ = true;
  }

 protected:
  const sigset_t* wait_mask() const noexcept { return has_wait_mask_ ? &wait_mask_ : nullptr; }

 private:
  sigset_t wait_mask_{};
  bool has_wait_mask_ = false;
};

}  // namespace cubed::hw
