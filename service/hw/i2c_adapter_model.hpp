// What the kernel does with one ioctl(I2C_RDWR), per I²C adapter driver: the rules the fake bus
// enforces so that a transfer the cube's controller would refuse fails in the tests exactly as
// it fails on the cube, with the same errno. Nothing in the production path uses this file; it
// is the fake's model of the kernel (sources named at each rule in i2c_adapter_model.cpp).
//
//   i2c-dev (every adapter)  more than 42 messages, an empty list or a message over 8192 bytes:
//                            -EINVAL before anything reaches the bus.
//   generic                  the bit-banging algorithm (i2c-gpio, i2c-algo-bit) and the many
//                            SoC controllers that take any list: every message, in order, with
//                            repeated STARTs. A NACK is -ENXIO.
//   bcm2835                  i2c-bcm2835 (Raspberry Pi Zero to 4): a read that is not the last
//                            message is refused with -EOPNOTSUPP before anything reaches the bus
//                            ("only one read message supported, has to be last"). Writes may
//                            precede the read and may change address. A NACK is -EREMOTEIO.
//   designware               i2c-designware (the Pi 5's RP1): every message must go to the first
//                            message's address; the driver queues messages until it meets
//                            another address, then fails the transfer with -EINVAL ("invalid
//                            target address") after the queued ones have run. Several reads to
//                            one address are fine. A NACK is -EREMOTEIO.
// A transfer that outlives the adapter's timeout (I2C_TIMEOUT) is -ETIMEDOUT on all of them.
//
// The SCL rate. i2c-bcm2835 divides SCL from the VPU core clock, the divider set for the core
// clock it found; when the firmware scales the core clock down (core_freq_min below core_freq,
// the default on a Pi 3 and 4), SCL drops with it. Measured on Pis (raspberrypi/linux and
// raspberrypi/firmware issue threads): a configured 400 kHz ran at 250 kHz on a Pi 3, and on a
// Pi 4 halved a few seconds after boot. CoreClockScaling models those two.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hw/i2c_bus.hpp"

namespace cubed::hw {

enum class I2cAdapterModel : uint8_t { generic, bcm2835, designware };

// "generic", "bcm2835", "designware": the names of [bus] controller.
const char* to_string(I2cAdapterModel model) noexcept;

// The adapter's name as /sys/bus/i2c/devices/i2c-N/name shows it on the cube.
const char* kernel_adapter_name(I2cAdapterModel model) noexcept;

// The errno of a device that does not acknowledge its address.
int nack_error(I2cAdapterModel model) noexcept;

enum class CoreClockScaling : uint8_t {
  none,  // SCL runs at the configured rate (core clock pinned, or an adapter with its own clock)
  pi3,   // 250 of the configured 400: 0.625 of the rate, from the start
  pi4,   // the configured rate for the first 2 s, then half of it
};

// "none", "pi3", "pi4": the names of [bus] core_clock_scaling.
const char* to_string(CoreClockScaling scaling) noexcept;

// The fraction of the configured SCL rate the adapter runs at, `since_first_ns` after the
// first transfer.
double scl_fraction(CoreClockScaling scaling, int64_t since_first_ns) noexcept;

struct I2cTransferVerdict {
  int error = 0;                  // 0: the adapter executes the transfer; else its -errno
  std::size_t messages_run = 0;   // messages that reach the bus before the refusal (all if accepted)
  const char* reason = "";        // the kernel's own message for a refusal
};

// What the kernel (i2c-dev, then the adapter's driver) does with this message list.
I2cTransferVerdict judge_transfer(I2cAdapterModel model, std::span<const I2cMessage> messages) noexcept;

}  // namespace cubed::hw
