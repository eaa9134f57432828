// One GPIO output line through libgpiod's C API (the motor driver's enable, the brake, the
// heartbeat), requested at construction with its initial level (inactive unless asked) and
// its bias; set() is one ioctl, no allocation. The chip is named as in cubed's data-ready
// config (path, name, number or label, service/hw/gpio_chip_spec.hpp). Set back to its
// initial level, then released, on destruction. One header for both APIs: gpio_output_v1.cpp
// (libgpiod 1.6) or gpio_output_v2.cpp (libgpiod 2), as the build found (CUBED_GPIOD_API).
#pragma once

#include <memory>
#include <string>

#include "gpio_bias.hpp"

namespace cubed::balancer {

class GpioOutput {
 public:
  // Throws std::runtime_error naming the chip, the line and the cause.
  GpioOutput(const std::string& chip, unsigned line, bool active_low, const std::string& consumer,
             GpioBias bias = GpioBias::as_is, bool initial_active = false);
  ~GpioOutput();
  GpioOutput(const GpioOutput&) = delete;
  GpioOutput& operator=(const GpioOutput&) = delete;

  bool set(bool active) noexcept;
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  std::string name_;  // "gpiochip0:22"
  bool rest_;         // the level requested with, set again before the release
  struct Impl;        // the libgpiod API's line request
  std::unique_ptr<Impl> impl_;
};

}  // namespace cubed::balancer
