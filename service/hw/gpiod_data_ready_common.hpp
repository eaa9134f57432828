// What GpiodDataReady's two backends share (gpiod_data_ready_v1.cpp, gpiod_data_ready_v2.cpp),
// none of it calling libgpiod: opening and checking the chip with the messages both give, the
// event fd made non-blocking, and the whole wait, so that both report edges, skipped and lost
// edges the same way. Private to those two files.
#pragma once

#include <poll.h>
#include <signal.h>

#include <cerrno>
#include <cstdint>
#include <ctime>
#include <string>

#include <cubed/shm/clock.hpp>

#include "hw/data_ready.hpp"
#include "hw/edge_gap.hpp"
#include "hw/gpiod_chip.hpp"
#include "hw/gpiod_data_ready.hpp"

namespace cubed::hw::gpiod_data_ready {

inline constexpr int64_t kNsPerS = 1'000'000'000;
// gpiolib-cdev queues at most 16 events of a one-line request in either uAPI
// (drivers/gpio/gpiolib-cdev.c: v1 lineevent_state DECLARE_KFIFO(events, ..., 16); v2
// linereq_create, event_buffer_size 0 -> 16 * num_lines): one read of 16 empties it.
inline constexpr unsigned kKernelQueueDepth = 16;

struct OpenChip {
  GpiodChip chip;
  std::string line_name;  // "gpiochip0:17"
};

// Opens params.chip and checks that params.line_offset is one of its lines; throws
// std::runtime_error naming the chip (and how it was looked up), the line and the cause.
OpenChip open_chip(const GpioDataReadyParams& params);

[[noreturn]] void throw_request_failed(const std::string& line_name, int err);

// Throws when fcntl fails: draining must stop at an empty queue instead of blocking.
void set_nonblocking(int fd, const std::string& line_name);

// errno first: nothing after the failed call may overwrite it.
inline Edge wait_error(int err, uint32_t skipped) noexcept {
  return Edge{Edge::Kind::error, shm::monotonic_ns(), skipped, err};
}

// DataReady::wait on a line's non-blocking event fd: ppoll with the wait mask, then drain the
// kernel's queue and return the newest edge, the older ones as `skipped`. read_batch is the
// API's read(2) of up to kKernelQueueDepth events, `int(int64_t& newest_ns) noexcept`: the
// number read (the newest one's CLOCK_MONOTONIC timestamp into newest_ns) or -1 with errno.
// No allocation, and no syscall but ppoll, read and the clock.
template <class ReadBatch>
Edge wait_for_edge(int fd, int64_t timeout_ns, const sigset_t* wait_mask, EdgeGaps& gaps,
                   ReadBatch&& read_batch) noexcept {
  const int64_t deadline = shm::monotonic_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (bool first = true;; first = false) {
    int64_t left = deadline - shm::monotonic_ns();
    // A timeout already spent still looks once: an edge queued meanwhile is taken, not polled over.
    if (left <= 0 && !first) return Edge{Edge::Kind::timeout, shm::monotonic_ns(), 0, 0};
    if (left < 0) left = 0;
    pollfd pfd{fd, POLLIN | POLLPRI, 0};
    const timespec ts{static_cast<time_t>(left / kNsPerS), static_cast<long>(left % kNsPerS)};
    const int r = ::ppoll(&pfd, 1, &ts, wait_mask);
    if (r < 0) return wait_error(errno, 0);  // EINTR too: a stop signal ends the wait now
    if (r == 0) return Edge{Edge::Kind::timeout, shm::monotonic_ns(), 0, 0};

    uint32_t drained = 0;
    int64_t newest_ns = 0;
    for (;;) {
      const int n = read_batch(newest_ns);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        return wait_error(errno, drained);
      }
      drained += static_cast<uint32_t>(n);
      if (n < static_cast<int>(kKernelQueueDepth)) break;  // a short read: the queue was empty
    }
    if (drained == 0) continue;  // spurious wake-up
    if (gaps.previous_edge_ns != 0) {
      gaps.lost += lost_edges(gaps.previous_edge_ns, newest_ns, drained - 1, gaps.period_ns);
    }
    gaps.previous_edge_ns = newest_ns;
    return Edge{Edge::Kind::edge, newest_ns, drained - 1, 0};
  }
}

}  // namespace cubed::hw::gpiod_data_ready
