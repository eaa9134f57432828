// The API-neutral part of gpiod_chip.hpp, on top of the per-API list_gpio_chips().
#include <fmt/format.h>

#include "hw/gpiod_chip.hpp"

namespace cubed::hw {

std::string available_gpio_chips() {
  std::string list;
  for (const GpioChipInfo& c : list_gpio_chips()) {
    if (!list.empty()) list += ", ";
    list += fmt::format("{} [{}] ({} lines)", c.name, c.label, c.lines);
  }
  return list.empty() ? "none (no readable /dev/gpiochip*)" : list;
}

}  // namespace cubed::hw
