// How the configuration names a GPIO chip: by path (/dev/gpiochip0), by name (gpiochip0), by
// number (0) or by label (pinctrl-rp1). On a Raspberry Pi 5 the numbers changed between kernel
// releases, so a label is the stable choice. Pure parsing, separate from libgpiod so it is
// testable anywhere.
#pragma once

#include <string>
#include <string_view>

namespace cubed::hw {

struct GpioChipSpec {
  enum class By { path, name, number, label };
  By by = By::path;
  std::string text;  // as given

  // "path /dev/gpiochip0", "label pinctrl-rp1": for error messages.
  std::string describe() const;
};

// Throws std::invalid_argument for an empty string.
GpioChipSpec parse_gpio_chip_spec(std::string_view chip);

}  // namespace cubed::hw
