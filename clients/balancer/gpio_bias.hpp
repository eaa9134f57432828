// The pull resistor of a GPIO line, set with its request (uAPI GPIO_V2_LINE_FLAG_BIAS_*,
// Documentation/userspace-api/gpio/gpio-v2-line-set-config-ioctl.rst). The Raspberry Pi's
// pinctrl keeps the pull while the pin is an output; it decides the level whenever nothing
// drives the pin (before the first request after boot unless the firmware drives it, or once
// something makes it an input). as_is leaves what the firmware or the last user set.
#pragma once

namespace cubed::balancer {

enum class GpioBias : unsigned char { as_is, disabled, pull_down, pull_up };

}  // namespace cubed::balancer
