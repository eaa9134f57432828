#include "safe_off.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>

#include <fmt/format.h>

#include "gpio_output.hpp"
#include "sysfs_pwm.hpp"

namespace cubed::balancer {
namespace {

// One sysfs attribute written once (Documentation/driver-api/pwm.rst: duty_cycle, enable).
bool write_attr(const std::string& path, int64_t value, std::vector<std::string>& errors) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    errors.push_back(fmt::format("PWM: cannot open {} for writing: {}", path, std::strerror(errno)));
    return false;
  }
  const bool ok = write_decimal(fd, value);
  const int err = errno;
  ::close(fd);
  if (!ok) errors.push_back(fmt::format("PWM: cannot write {} to {}: {}", value, path, std::strerror(err)));
  return ok;
}

// Requested at the wanted level (no glitch through the other one), then released: the pin
// keeps driving it.
bool set_line(const std::string& chip, unsigned line, bool active_low, GpioBias bias, bool active,
              const char* consumer, std::string* name, std::vector<std::string>& errors) {
  try {
    const GpioOutput out(chip, line, active_low, consumer, bias, active);
    *name = out.name();
    return true;
  } catch (const std::exception& e) {
    errors.emplace_back(e.what());
    return false;
  }
}

}  // namespace

std::vector<std::string> safe_off(const HardwareParams& p, std::vector<std::string>* done) {
  std::vector<std::string> errors;
  auto say = [done](std::string line) {
    if (done != nullptr) done->push_back(std::move(line));
  };
  std::string name;
  if (set_line(p.enable_chip, p.enable_line, p.enable_active_low, p.enable_bias, false, "cube-balancer safe-off enable",
               &name, errors))
    say(fmt::format("motor enable {} inactive ({})", name, p.enable_active_low ? "high, active-low" : "low"));
  const std::string dir = fmt::format("{}/pwm{}", p.pwm_chip, p.pwm_channel);
  if (write_attr(dir + "/duty_cycle", 0, errors)) say(fmt::format("PWM {}/duty_cycle 0", dir));
  if (write_attr(dir + "/enable", 0, errors)) say(fmt::format("PWM {}/enable 0", dir));
  if (set_line(p.brake_chip, p.brake_line, p.brake_active_low, p.brake_bias, p.brake_safe_engaged,
               "cube-balancer safe-off brake", &name, errors))
    say(fmt::format("brake {} {}", name, p.brake_safe_engaged ? "engaged" : "released"));
  return errors;
}

}  // namespace cubed::balancer
