// GpiodDataReady on libgpiod 2's C API (Raspberry Pi OS trixie; bookworm-backports): the line
// is requested once as an input with rising-edge detection and CLOCK_MONOTONIC timestamps; the
// wait reads the events into an edge event buffer allocated once, here.
// gpiod_line_request_read_edge_events is one read(2) of the request's fd into that buffer and
// allocates nothing (libgpiod 2.1 lib/edge-event.c, gpiod_edge_event_buffer_read_fd). The
// kernel's full queue drops its oldest event where uAPI v1 dropped the new one
// (gpiolib-cdev.c linereq_put_event); the timestamp gaps count either (edge_gap.hpp). The rest
// is gpiod_data_ready_common.hpp.
#include <cerrno>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hw/gpiod_data_ready.hpp"
#include "hw/gpiod_data_ready_common.hpp"
#include "hw/gpiod_v2.hpp"

namespace cubed::hw {

using namespace gpiod_data_ready;

struct GpiodDataReady::Impl {
  gpiod_line_request* request = nullptr;  // lives on without the chip, closed after the request
  gpiod_edge_event_buffer* events = nullptr;
  int fd = -1;

  ~Impl() {
    if (events != nullptr) gpiod_edge_event_buffer_free(events);
    if (request != nullptr) gpiod_line_request_release(request);
  }
};

namespace {

gpiod_line_request* request_rising_edges(gpiod_chip* chip, unsigned offset, const std::string& consumer) {
  const GpiodLineSettings settings(gpiod_line_settings_new());
  // The clock explicitly, though it is the default: the loop compares the timestamps with
  // CLOCK_MONOTONIC (gpiolib-cdev.c line_event_timestamp: ktime_get_ns unless REALTIME or HTE).
  if (!settings || gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_INPUT) != 0 ||
      gpiod_line_settings_set_edge_detection(settings.get(), GPIOD_LINE_EDGE_RISING) != 0 ||
      gpiod_line_settings_set_event_clock(settings.get(), GPIOD_LINE_CLOCK_MONOTONIC) != 0) {
    return nullptr;
  }
  return request_gpiod_line(chip, offset, consumer, settings.get());
}

}  // namespace

GpiodDataReady::GpiodDataReady(const GpioDataReadyParams& params) : impl_(std::make_unique<Impl>()) {
  const OpenChip open = open_chip(params);
  name_ = open.line_name;
  gaps_.period_ns = params.period_ns;
  impl_->request = request_rising_edges(open.chip.get(), params.line_offset, params.consumer);
  if (impl_->request == nullptr) throw_request_failed(name_, errno);
  impl_->fd = gpiod_line_request_get_fd(impl_->request);
  set_nonblocking(impl_->fd, name_);
  impl_->events = gpiod_edge_event_buffer_new(kKernelQueueDepth);
  if (impl_->events == nullptr) {
    throw std::runtime_error(fmt::format("data-ready: no memory for the event buffer of {}", name_));
  }
}

GpiodDataReady::~GpiodDataReady() = default;

Edge GpiodDataReady::wait(int64_t timeout_ns) noexcept {
  Impl& d = *impl_;
  return wait_for_edge(d.fd, timeout_ns, wait_mask(), gaps_, [&d](int64_t& newest_ns) noexcept {
    const int n = gpiod_line_request_read_edge_events(d.request, d.events, kKernelQueueDepth);
    if (n > 0) {
      gpiod_edge_event* newest = gpiod_edge_event_buffer_get_event(d.events, static_cast<unsigned long>(n - 1));
      newest_ns = static_cast<int64_t>(gpiod_edge_event_get_timestamp_ns(newest));
    }
    return n;
  });
}

}  // namespace cubed::hw
