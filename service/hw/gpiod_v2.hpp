// What the libgpiod 2 sources share beyond gpiod_chip.hpp: requesting one line. libgpiod 2
// builds a request from line settings (direction, edges, clock, ...), a line config (which
// offsets get which settings) and a request config (the consumer); gpiod_chip_request_lines
// copies what it needs into the request, which then lives on without the chip (<gpiod.h> 2.1).
// Included only by the _v2.cpp files.
#pragma once

#include <gpiod.h>

#include <memory>
#include <string>

namespace cubed::hw {

struct GpiodLineSettingsFree {
  void operator()(gpiod_line_settings* settings) const noexcept { gpiod_line_settings_free(settings); }
};
using GpiodLineSettings = std::unique_ptr<gpiod_line_settings, GpiodLineSettingsFree>;

// Requests `offset` of `chip` for `consumer` with `settings` (still the caller's). nullptr with
// errno set (EBUSY: the line is in use).
gpiod_line_request* request_gpiod_line(gpiod_chip* chip, unsigned offset, const std::string& consumer,
                                       gpiod_line_settings* settings);

}  // namespace cubed::hw
