// The real bus: /dev/i2c-N through i2c-dev. One transfer() is exactly one ioctl(I2C_RDWR),
// i.e. one combined transfer with repeated STARTs (Documentation/i2c/dev-interface). Which
// message lists the adapter takes is its driver's business (i2c_sequencer.hpp).
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <string>

#include "hw/i2c_bus.hpp"

namespace cubed::hw {

class LinuxI2cBus final : public I2cBus {
 public:
  // The kernel's limit on messages per I2C_RDWR (I2C_RDWR_IOCTL_MAX_MSGS in i2c-dev.c).
  static constexpr std::size_t kMaxMessages = 42;
  // I2C_TIMEOUT counts in units of 10 ms (i2c-dev.c: adapter->timeout = msecs_to_jiffies(arg * 10)).
  static constexpr uint32_t kTimeoutUnitMs = 10;

  // Opens the device once, checks that it is an i2c-dev adapter, reads the adapter's name and
  // sets the adapter's timeout (I2C_TIMEOUT, for every user of the adapter) to timeout_ms, a
  // multiple of 10 ms: a hung transfer then costs that long, not the driver's default (1 s on
  // i2c-bcm2835). Throws std::runtime_error naming the path, the step, the errno text and the
  // usual cause.
  LinuxI2cBus(std::string device_path, uint32_t timeout_ms);
  ~LinuxI2cBus() override;
  LinuxI2cBus(const LinuxI2cBus&) = delete;
  LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;

  // One ioctl; -EINVAL for an empty list or more than kMaxMessages; its answer as
  // i2c_rdwr_result() reads it.
  int transfer(std::span<I2cMessage> messages) noexcept override;
  const char* name() const noexcept override { return path_.c_str(); }
  const char* adapter_name() const noexcept override { return adapter_name_.c_str(); }

 private:
  std::string path_;
  std::string adapter_name_;
  int fd_ = -1;
};

// What one ioctl(I2C_RDWR) answered, as I2cBus::transfer() reports it. i2c-dev returns
// i2c_transfer()'s count of the messages the adapter executed, and an adapter driver may stop
// part-way and return the count so far instead of an errno: the later messages never ran, and
// i2c-dev still copies every read buffer back, so theirs hold the caller's old bytes. Anything
// but the whole list is therefore a failed transfer (-EIO); a failed ioctl is its -errno.
[[nodiscard]] constexpr int i2c_rdwr_result(long returned, int error, std::size_t asked) noexcept {
  if (returned < 0) return error > 0 ? -error : -EIO;
  return static_cast<std::size_t>(returned) == asked ? 0 : -EIO;
}

// The adapter's name from sysfs (<sysfs_root>/bus/i2c/devices/i2c-<number>/name, without the
// newline), or "i2c-<number> (name unreadable)".
std::string read_i2c_adapter_name(const std::string& sysfs_root, unsigned adapter_number);

}  // namespace cubed::hw
