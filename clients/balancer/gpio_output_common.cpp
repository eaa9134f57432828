#include "gpio_output_common.hpp"

#include <cerrno>
#include <cstring>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "hw/gpio_chip_spec.hpp"

namespace cubed::balancer::gpio_output {

OpenChip open_chip(const std::string& chip, unsigned line, const std::string& consumer) {
  const hw::GpioChipSpec spec = hw::parse_gpio_chip_spec(chip);
  hw::GpiodChip c(hw::open_gpiod_chip(spec));
  const std::optional<hw::GpioChipInfo> info = c ? hw::gpio_chip_info(c.get()) : std::nullopt;
  if (!info) {
    const int err = errno;
    throw std::runtime_error(fmt::format("{}: cannot open GPIO chip by {}: {} (is the user in group gpio?)", consumer,
                                         spec.describe(), std::strerror(err)));
  }
  if (line >= info->lines) {
    throw std::runtime_error(fmt::format("{}: line {} does not exist on {} [{}] ({} lines)", consumer, line, info->name,
                                         info->label, info->lines));
  }
  return {std::move(c), fmt::format("{}:{}", info->name, line)};
}

void throw_request_failed(const std::string& consumer, const std::string& line_name, int err) {
  throw std::runtime_error(fmt::format(
      "{}: cannot request {} as an output: {} (used by another consumer? see gpioinfo)", consumer, line_name,
      std::strerror(err)));
}

}  // namespace cubed::balancer::gpio_output
