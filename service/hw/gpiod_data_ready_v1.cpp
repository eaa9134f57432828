// GpiodDataReady on libgpiod 1.6's C API (Debian bookworm): the line is requested for rising
// edges once (uAPI v1 stamps them with CLOCK_MONOTONIC); the wait reads the events into an
// array allocated once (the C++ bindings' event_wait and event_read_multiple build vectors on
// every call). The rest is gpiod_data_ready_common.hpp.
#include <gpiod.h>

#include <array>
#include <cerrno>
#include <string>

#include "hw/gpiod_data_ready.hpp"
#include "hw/gpiod_data_ready_common.hpp"

namespace cubed::hw {

using namespace gpiod_data_ready;

struct GpiodDataReady::Impl {
  GpiodChip chip;
  gpiod_line* line = nullptr;  // requested (owned by the chip; released before it closes)
  int fd = -1;
  std::array<gpiod_line_event, kKernelQueueDepth> events{};

  ~Impl() {
    if (line != nullptr) gpiod_line_release(line);
  }
};

GpiodDataReady::GpiodDataReady(const GpioDataReadyParams& params) : impl_(std::make_unique<Impl>()) {
  OpenChip open = open_chip(params);
  impl_->chip = std::move(open.chip);
  name_ = std::move(open.line_name);
  gaps_.period_ns = params.period_ns;
  gpiod_line* line = gpiod_chip_get_line(impl_->chip.get(), params.line_offset);
  if (line == nullptr || gpiod_line_request_rising_edge_events(line, params.consumer.c_str()) != 0) {
    throw_request_failed(name_, errno);
  }
  impl_->line = line;
  impl_->fd = gpiod_line_event_get_fd(line);
  set_nonblocking(impl_->fd, name_);
}

GpiodDataReady::~GpiodDataReady() = default;

Edge GpiodDataReady::wait(int64_t timeout_ns) noexcept {
  Impl& d = *impl_;
  return wait_for_edge(d.fd, timeout_ns, wait_mask(), gaps_, [&d](int64_t& newest_ns) noexcept {
    // One read(2) of the event fd into the caller's array.
    const int n = gpiod_line_event_read_fd_multiple(d.fd, d.events.data(), kKernelQueueDepth);
    if (n > 0) {
      const timespec& t = d.events[static_cast<std::size_t>(n - 1)].ts;
      newest_ns = static_cast<int64_t>(t.tv_sec) * kNsPerS + t.tv_nsec;
    }
    return n;
  });
}

}  // namespace cubed::hw
