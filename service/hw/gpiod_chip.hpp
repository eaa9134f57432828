// Opening a GPIO chip the way the configuration names it (gpio_chip_spec.hpp): shared by the
// data-ready line and cube-balancer's outputs. API-neutral: `gpiod_chip` is a type of libgpiod
// 1.6 and 2 alike, and gpiod_chip_v1.cpp or gpiod_chip_v2.cpp implements this for the API the
// build found (CUBED_GPIOD_API, top-level CMakeLists.txt).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/gpio_chip_spec.hpp"

struct gpiod_chip;

namespace cubed::hw {

// nullptr with errno set when no chip matches or it cannot be opened.
gpiod_chip* open_gpiod_chip(const GpioChipSpec& spec);

struct GpiodChipCloser {
  void operator()(gpiod_chip* chip) const noexcept;  // gpiod_chip_close
};
using GpiodChip = std::unique_ptr<gpiod_chip, GpiodChipCloser>;

// What the kernel says of a chip (GPIO_GET_CHIPINFO_IOCTL).
struct GpioChipInfo {
  std::string name;   // "gpiochip0"
  std::string label;  // "pinctrl-bcm2711"
  unsigned lines = 0;
};

// nullopt with errno set when the kernel does not answer (libgpiod 2 asks it on every call).
std::optional<GpioChipInfo> gpio_chip_info(gpiod_chip* chip);

// Every chip that can be opened, in the order gpiodetect lists them.
std::vector<GpioChipInfo> list_gpio_chips();

// "gpiochip0 [pinctrl-bcm2711] (54 lines), ..." or "none (...)": helps the operator pick a chip.
std::string available_gpio_chips();

// libgpiod 2 only, which has no chip iterator: the /dev entries that are GPIO chips
// (gpiod_is_gpiochip_device, symbolic links left out), in version order, as libgpiod 2's tools
// scan /dev (tools/tools-common.c). Its own file, gpiochip_devices.cpp, so that the tests'
// double of libgpiod stands for the kernel's /dev too.
std::vector<std::string> gpiochip_device_paths();

// The libgpiod the process runs against, "1.6.3" or "2.1.3", for --version and the start-up log.
const char* gpiod_library_version() noexcept;

}  // namespace cubed::hw
