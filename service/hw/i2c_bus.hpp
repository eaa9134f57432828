// The I²C bus as the driver sees it: one call executes a list of messages as a single
// combined transfer (START, message, repeated START, ..., STOP). On Linux this is one
// ioctl(I2C_RDWR) on /dev/i2c-N; in tests it is the register-level LSM9DS0 model, which refuses
// what the cube's adapter refuses. Which lists an adapter takes differs (i2c_sequencer.hpp).
#pragma once

#include <cstdint>
#include <span>

namespace cubed::hw {

// The 7-bit addresses a device may have: 0x00-0x07 and 0x78-0x7F are reserved by the I²C
// specification (UM10204 §3.1.12).
inline constexpr uint16_t kFirstDeviceAddress = 0x08;
inline constexpr uint16_t kLastDeviceAddress = 0x77;
[[nodiscard]] constexpr bool is_device_address(int64_t a) noexcept {
  return a >= kFirstDeviceAddress && a <= kLastDeviceAddress;
}

// Same field order and widths as the kernel's struct i2c_msg (<linux/i2c.h>), so the Linux
// bus hands the caller's array to the kernel without copying (checked by static_assert there).
struct I2cMessage {
  static constexpr uint16_t kRead = 0x0001;  // I2C_M_RD: this message reads from the device

  uint16_t addr;   // 7-bit device address
  uint16_t flags;  // 0 = write, kRead = read
  uint16_t len;    // bytes in buf
  uint8_t* buf;
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;

  // Executes all messages as one transfer. Returns 0 when every message ran, otherwise a
  // negative errno: -ENXIO / -EREMOTEIO when a device did not acknowledge its address, -EIO for
  // a bus fault or a transfer the adapter ended part-way (linux_i2c_bus.hpp),
  // -ETIMEDOUT when the transfer outlived the adapter's timeout, -EOPNOTSUPP / -EINVAL when the
  // adapter refuses this form of message list. Never allocates, never throws.
  virtual int transfer(std::span<I2cMessage> messages) noexcept = 0;

  // For error messages: "/dev/i2c-1", "fake".
  virtual const char* name() const noexcept = 0;
  // The kernel's name of the adapter behind it (/sys/bus/i2c/devices/i2c-N/name), e.g.
  // "bcm2835 (i2c@7e804000)": what decides which transfers it accepts.
  virtual const char* adapter_name() const noexcept = 0;
};

}  // namespace cubed::hw
