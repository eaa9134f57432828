// The kernel's side of the two libgpiod doubles (fake_gpiod_v1.cpp, fake_gpiod_v2.cpp), as
// drivers/gpio/gpiolib-cdev.c keeps a requested line: rising edges at the period (a timerfd on
// CLOCK_MONOTONIC, one expiry an edge, stamped k·period as ktime_get_ns would), numbered per
// line as they reach the edge detector, queued in a kfifo of 16 that treats a full queue as
// the uAPI of the linked double does (kFullQueueDrops), and handed out by read(2): a blocking
// fd waits for an edge, a non-blocking one says EAGAIN. Neither reading nor queueing allocates.
// The pins themselves (direction, level, bias, holder) are shared across fork (line_state).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fake_gpiod.hpp"

namespace cubed::test::fake_gpiod {

extern std::vector<Chip> g_chips;
extern Options g_options;
extern Record g_record;

// Both uAPIs: 16 events for a one-line request (v1 DECLARE_KFIFO(events, ..., 16); v2
// linereq_create: event_buffer_size 0 -> 16 * num_lines).
inline constexpr unsigned kKernelQueueDepth = 16;

struct KernelEvent {
  int64_t timestamp_ns = 0;
  uint32_t line_seqno = 0;  // v2: this line's edges since the request, from 1 (edge_irq_thread)
  uint32_t seqno = 0;       // v2: the request's; line_seqno for a one-line request
};

class KernelLine {
 public:
  // A line of the chip at chip_path, requested. edges: arm the edge source (an input requested
  // with rising-edge detection); an output line's fd never becomes readable.
  KernelLine(std::string chip_path, unsigned offset, bool edges);
  ~KernelLine();
  KernelLine(const KernelLine&) = delete;
  KernelLine& operator=(const KernelLine&) = delete;

  int fd() const noexcept { return fd_; }
  unsigned offset() const noexcept { return offset_; }

  // An output: the pin driven at this physical level, with this pull (the request), then set.
  void drive(int physical_level, Bias bias) noexcept;
  void set_level(int physical_level) noexcept;

  // gpiolib's gpiod_request_user: a line has one consumer at a time, whichever chip handle,
  // uAPI or live process asked (EBUSY).
  static bool in_use(const std::string& chip_path, unsigned offset) noexcept;
  // The requested line whose fd this is, or nullptr.
  static KernelLine* by_fd(int fd) noexcept;

  // read(2) of up to max events into out: the number read, or -1 with errno (EAGAIN: nothing
  // queued and the fd is non-blocking; EINVAL: max 0, less than one event's size).
  int read(KernelEvent* out, unsigned max) noexcept;

 private:
  // Queues the timer's expiries since the last read; block: wait for one first. False when a
  // signal interrupted that wait (errno EINTR).
  bool take_edges(bool block) noexcept;
  void put(const KernelEvent& event) noexcept;

  int fd_ = -1;
  int pin_ = -1;  // index into the shared pin table
  std::string chip_path_;
  unsigned offset_ = 0;
  int64_t first_edge_ns_ = 0;
  uint64_t edges_ = 0;  // timer expiries so far: edge k (from 1) is at first_edge_ns_ + (k-1)·period
  uint32_t line_seqno_ = 0;
  std::array<KernelEvent, kKernelQueueDepth> fifo_{};
  unsigned head_ = 0;  // oldest queued
  unsigned count_ = 0;
};

}  // namespace cubed::test::fake_gpiod
