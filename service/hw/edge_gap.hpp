// Lost data-ready edges, from timestamps: GPIO uAPI v1 has no sequence numbers (struct
// gpioevent_data in include/uapi/linux/gpio.h) and the kernel's queue is 16 events deep
// (lineevent_state in drivers/gpio/gpiolib-cdev.c), so a gap of k periods between two edges the
// loop saw means k − 1 edges in between, of which those not drained from the queue were lost
// (edges do get lost: libgpiod#83). The libgpiod 2 backend counts the same way (its sequence
// numbers would miss the edges whose interrupt never came), so both report lost edges alike.
// Pure arithmetic, so it is testable without a GPIO chip.
#pragma once

#include <cstdint>

namespace cubed::hw {

// previous_ns, newest_ns: kernel timestamps of the last edge returned before and the edge
// returned now; skipped: queued edges drained in between. period_ns > 0. Rounds the gap to
// whole periods (the chip's clock drifts against CLOCK_MONOTONIC by a few per cent at most).
constexpr uint32_t lost_edges(int64_t previous_ns, int64_t newest_ns, uint32_t skipped,
                              int64_t period_ns) noexcept {
  if (period_ns <= 0 || newest_ns <= previous_ns) return 0;
  const int64_t periods = (newest_ns - previous_ns + period_ns / 2) / period_ns;
  const int64_t lost = periods - 1 - static_cast<int64_t>(skipped);
  return lost > 0 ? static_cast<uint32_t>(lost) : 0;
}

// Lost edges since start and what they are counted from: the expected period (0: not counted)
// and the last edge returned.
struct EdgeGaps {
  int64_t period_ns = 0;
  int64_t previous_edge_ns = 0;
  uint64_t lost = 0;
};

}  // namespace cubed::hw
