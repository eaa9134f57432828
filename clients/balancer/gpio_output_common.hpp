// What GpioOutput's two backends share (gpio_output_v1.cpp, gpio_output_v2.cpp), none of it
// calling libgpiod: opening the chip and checking the line, with the messages both give.
#pragma once

#include <string>

#include "hw/gpiod_chip.hpp"

namespace cubed::balancer::gpio_output {

struct OpenChip {
  hw::GpiodChip chip;
  std::string line_name;  // "gpiochip0:17"
};

// Throws std::runtime_error naming the consumer, the chip and the cause.
OpenChip open_chip(const std::string& chip, unsigned line, const std::string& consumer);

[[noreturn]] void throw_request_failed(const std::string& consumer, const std::string& line_name, int err);

}  // namespace cubed::balancer::gpio_output
