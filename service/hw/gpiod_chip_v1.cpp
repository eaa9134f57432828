// gpiod_chip.hpp on libgpiod 1.6's C API (Debian bookworm): it opens chips by path, name,
// number and label itself and iterates over the chips (gpiod_chip_iter).
#include <gpiod.h>

#include <string>

#include "hw/gpiod_chip.hpp"

namespace cubed::hw {

gpiod_chip* open_gpiod_chip(const GpioChipSpec& spec) {
  switch (spec.by) {
    case GpioChipSpec::By::path: return gpiod_chip_open(spec.text.c_str());
    case GpioChipSpec::By::name: return gpiod_chip_open_by_name(spec.text.c_str());
    case GpioChipSpec::By::number: return gpiod_chip_open_by_number(static_cast<unsigned>(std::stoul(spec.text)));
    case GpioChipSpec::By::label: return gpiod_chip_open_by_label(spec.text.c_str());
  }
  return nullptr;
}

void GpiodChipCloser::operator()(gpiod_chip* chip) const noexcept { gpiod_chip_close(chip); }

// 1.6 read the chip info once, at open: these never fail.
std::optional<GpioChipInfo> gpio_chip_info(gpiod_chip* chip) {
  return GpioChipInfo{gpiod_chip_name(chip), gpiod_chip_label(chip), gpiod_chip_num_lines(chip)};
}

std::vector<GpioChipInfo> list_gpio_chips() {
  std::vector<GpioChipInfo> chips;
  if (gpiod_chip_iter* it = gpiod_chip_iter_new()) {
    for (gpiod_chip* c = gpiod_chip_iter_next(it); c != nullptr; c = gpiod_chip_iter_next(it)) {
      chips.push_back(*gpio_chip_info(c));
    }
    gpiod_chip_iter_free(it);
  }
  return chips;
}

const char* gpiod_library_version() noexcept { return gpiod_version_string(); }

}  // namespace cubed::hw
