#include "hw/linux_i2c_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace cubed::hw {
namespace {

// include/uapi/linux/major.h: the character devices of i2c-dev.
constexpr unsigned kI2cMajor = 89;

}  // namespace

// The caller's array goes to the kernel as it is, so I2cMessage must be struct i2c_msg.
static_assert(sizeof(I2cMessage) == sizeof(i2c_msg));
static_assert(offsetof(I2cMessage, addr) == offsetof(i2c_msg, addr));
static_assert(offsetof(I2cMessage, flags) == offsetof(i2c_msg, flags));
static_assert(offsetof(I2cMessage, len) == offsetof(i2c_msg, len));
static_assert(offsetof(I2cMessage, buf) == offsetof(i2c_msg, buf));
static_assert(I2cMessage::kRead == I2C_M_RD);
static_assert(LinuxI2cBus::kMaxMessages == I2C_RDWR_IOCTL_MAX_MSGS);

std::string read_i2c_adapter_name(const std::string& sysfs_root, unsigned adapter_number) {
  std::ifstream in(fmt::format("{}/bus/i2c/devices/i2c-{}/name", sysfs_root, adapter_number));
  std::string name;
  if (!in || !std::getline(in, name) || name.empty()) return fmt::format("i2c-{} (name unreadable)", adapter_number);
  return name;
}

LinuxI2cBus::LinuxI2cBus(std::string device_path, uint32_t timeout_ms) : path_(std::move(device_path)) {
  if (timeout_ms == 0 || timeout_ms % kTimeoutUnitMs != 0)
    throw std::invalid_argument(
        fmt::format("I2C bus {}: timeout {} ms: expected a positive multiple of {} ms (the unit of I2C_TIMEOUT)",
                    path_, timeout_ms, kTimeoutUnitMs));
  fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error(fmt::format(
        "cannot open I2C bus {}: {}; is i2c enabled in config.txt (dtparam=i2c_arm=on), is i2c-dev loaded "
        "(/etc/modules-load.d), and is the user in group i2c?",
        path_, std::strerror(err)));
  }
  // Everything after open: close on failure (the destructor does not run for a throwing constructor).
  const auto fail = [this](std::string message) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(std::move(message));
  };
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISCHR(st.st_mode) || major(st.st_rdev) != kI2cMajor)
    fail(fmt::format("I2C bus {}: not an i2c-dev character device (expected major {}, as /dev/i2c-N)", path_,
                     kI2cMajor));
  adapter_name_ = read_i2c_adapter_name("/sys", minor(st.st_rdev));
  if (::ioctl(fd_, I2C_TIMEOUT, static_cast<unsigned long>(timeout_ms / kTimeoutUnitMs)) < 0) {
    const int err = errno;
    fail(fmt::format("I2C bus {} ({}): I2C_TIMEOUT {} ms: {}", path_, adapter_name_, timeout_ms, std::strerror(err)));
  }
}

LinuxI2cBus::~LinuxI2cBus() {
  if (fd_ >= 0) ::close(fd_);
}

int LinuxI2cBus::transfer(std::span<I2cMessage> messages) noexcept {
  if (messages.empty() || messages.size() > kMaxMessages) return -EINVAL;
  i2c_rdwr_ioctl_data rdwr{};
  rdwr.msgs = reinterpret_cast<i2c_msg*>(messages.data());
  rdwr.nmsgs = static_cast<__u32>(messages.size());
  const int returned = ::ioctl(fd_, I2C_RDWR, &rdwr);
  return i2c_rdwr_result(returned, returned < 0 ? errno : 0, messages.size());
}

}  // namespace cubed::hw
