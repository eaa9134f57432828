// GpioOutput on libgpiod 2's C API (Raspberry Pi OS trixie; bookworm-backports): an output
// request, inactive from the request on; gpiod_line_request_set_value is one ioctl
// (GPIO_V2_LINE_SET_VALUES_IOCTL) on values built on the stack (libgpiod 2.1
// lib/line-request.c). The request lives on without the chip, closed once it is made.
#include <cerrno>

#include "gpio_output.hpp"
#include "gpio_output_common.hpp"
#include "hw/gpiod_v2.hpp"

namespace cubed::balancer {

struct GpioOutput::Impl {
  gpiod_line_request* request = nullptr;
  unsigned offset = 0;
  ~Impl() {
    if (request != nullptr) gpiod_line_request_release(request);
  }
};

namespace {

gpiod_line_bias to_gpiod(GpioBias bias) {
  switch (bias) {
    case GpioBias::disabled: return GPIOD_LINE_BIAS_DISABLED;
    case GpioBias::pull_down: return GPIOD_LINE_BIAS_PULL_DOWN;
    case GpioBias::pull_up: return GPIOD_LINE_BIAS_PULL_UP;
    case GpioBias::as_is: break;
  }
  return GPIOD_LINE_BIAS_AS_IS;
}

gpiod_line_request* request_output(gpiod_chip* chip, unsigned offset, bool active_low, const std::string& consumer,
                                   GpioBias bias, bool initial_active) {
  const hw::GpiodLineSettings settings(gpiod_line_settings_new());
  // The initial level with the request itself: no glitch through the other level.
  if (!settings || gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_OUTPUT) != 0 ||
      gpiod_line_settings_set_output_value(settings.get(), initial_active ? GPIOD_LINE_VALUE_ACTIVE
                                                                          : GPIOD_LINE_VALUE_INACTIVE) != 0 ||
      gpiod_line_settings_set_bias(settings.get(), to_gpiod(bias)) != 0) {
    return nullptr;
  }
  gpiod_line_settings_set_active_low(settings.get(), active_low);
  return hw::request_gpiod_line(chip, offset, consumer, settings.get());
}

}  // namespace

GpioOutput::GpioOutput(const std::string& chip, unsigned line, bool active_low, const std::string& consumer,
                       GpioBias bias, bool initial_active)
    : rest_(initial_active), impl_(std::make_unique<Impl>()) {
  const gpio_output::OpenChip open = gpio_output::open_chip(chip, line, consumer);
  name_ = open.line_name;
  impl_->offset = line;
  impl_->request = request_output(open.chip.get(), line, active_low, consumer, bias, initial_active);
  if (impl_->request == nullptr) gpio_output::throw_request_failed(consumer, name_, errno);
}

GpioOutput::~GpioOutput() { set(rest_); }

bool GpioOutput::set(bool active) noexcept {
  return gpiod_line_request_set_value(impl_->request, impl_->offset,
                                      active ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) == 0;
}

}  // namespace cubed::balancer
