// GpioOutput on libgpiod 1.6's C API (Debian bookworm): the C++ line::set_value builds a
// line_bulk (vectors) on every call; gpiod_line_set_value is one ioctl.
#include <gpiod.h>

#include <cerrno>

#include "gpio_output.hpp"
#include "gpio_output_common.hpp"

namespace cubed::balancer {

struct GpioOutput::Impl {
  hw::GpiodChip chip;
  gpiod_line* line = nullptr;  // requested (owned by the chip; released before it closes)
  ~Impl() {
    if (line != nullptr) gpiod_line_release(line);
  }
};

namespace {

int bias_flags(GpioBias bias) {
  switch (bias) {
    case GpioBias::disabled: return GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
    case GpioBias::pull_down: return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
    case GpioBias::pull_up: return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
    case GpioBias::as_is: break;
  }
  return 0;
}

}  // namespace

GpioOutput::GpioOutput(const std::string& chip, unsigned line, bool active_low, const std::string& consumer,
                       GpioBias bias, bool initial_active)
    : rest_(initial_active), impl_(std::make_unique<Impl>()) {
  gpio_output::OpenChip open = gpio_output::open_chip(chip, line, consumer);
  impl_->chip = std::move(open.chip);
  name_ = std::move(open.line_name);
  gpiod_line* l = gpiod_chip_get_line(impl_->chip.get(), line);
  const int flags = (active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0) | bias_flags(bias);
  // The initial level with the request itself: no glitch through the other level.
  if (l == nullptr || gpiod_line_request_output_flags(l, consumer.c_str(), flags, initial_active ? 1 : 0) != 0)
    gpio_output::throw_request_failed(consumer, name_, errno);
  impl_->line = l;
}

GpioOutput::~GpioOutput() { set(rest_); }

bool GpioOutput::set(bool active) noexcept { return gpiod_line_set_value(impl_->line, active ? 1 : 0) == 0; }

}  // namespace cubed::balancer
