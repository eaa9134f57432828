#include "hw/gpiod_data_ready_common.hpp"

#include <fcntl.h>

#include <cstring>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "hw/gpio_chip_spec.hpp"

namespace cubed::hw::gpiod_data_ready {

OpenChip open_chip(const GpioDataReadyParams& params) {
  const GpioChipSpec spec = parse_gpio_chip_spec(params.chip);
  GpiodChip chip(open_gpiod_chip(spec));
  const std::optional<GpioChipInfo> info = chip ? gpio_chip_info(chip.get()) : std::nullopt;
  if (!info) {
    const int err = errno;
    throw std::runtime_error(fmt::format(
        "data-ready: cannot open GPIO chip by {}: {}; available: {}; is the user in group gpio?",
        spec.describe(), std::strerror(err), available_gpio_chips()));
  }
  if (params.line_offset >= info->lines) {
    throw std::runtime_error(fmt::format("data-ready: line {} does not exist on {} [{}], which has {} lines (0..{})",
                                         params.line_offset, info->name, info->label, info->lines,
                                         info->lines == 0 ? 0 : info->lines - 1));
  }
  return {std::move(chip), fmt::format("{}:{}", info->name, params.line_offset)};
}

void throw_request_failed(const std::string& line_name, int err) {
  throw std::runtime_error(fmt::format("data-ready: cannot request {} for rising edges: {} (in use by another "
                                       "process? see gpioinfo)",
                                       line_name, std::strerror(err)));
}

void set_nonblocking(int fd, const std::string& line_name) {
  const int fl = ::fcntl(fd, F_GETFL);
  if (fl < 0 || ::fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0) {
    throw std::runtime_error(fmt::format("data-ready: fcntl(O_NONBLOCK) on {}: {}", line_name, std::strerror(errno)));
  }
}

}  // namespace cubed::hw::gpiod_data_ready
