// One Linux sysfs PWM channel (Documentation/driver-api/pwm.rst, "Using PWMs with the sysfs
// interface"): <chip>/pwmM/{period,duty_cycle,enable,polarity}, values in ns as decimal text.
// The channel must be exported beforehand (echo M > <chip>/export, e.g. by a udev rule or the
// unit's ExecStartPre) so the service needs no write access to export. The files are opened
// once; each write is one pwrite at offset 0 (no allocation; sysfs takes a whole value per write).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "balancer_config.hpp"

namespace cubed::balancer {

class SysfsPwm {
 public:
  // Opens enable and writes 0 to it before anything else (a PWM left on by a dead process
  // stays off whatever fails next), then opens the others: duty 0, the polarity (sysfs takes
  // it only while disabled), the period (the kernel refuses a period below the current duty).
  // A channel without a polarity attribute is taken as normal; asked for inversed, it is an
  // error. Throws std::runtime_error naming the file and errno; the PWM is then disabled if
  // enable could be written.
  SysfsPwm(const std::string& chip_dir, unsigned channel, int64_t period_ns,
           PwmPolarity polarity = PwmPolarity::normal);
  ~SysfsPwm();
  SysfsPwm(const SysfsPwm&) = delete;
  SysfsPwm& operator=(const SysfsPwm&) = delete;

  bool set_duty_ns(int64_t duty_ns) noexcept;  // clamped to [0, period]
  bool set_enabled(bool on) noexcept;
  [[nodiscard]] int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] const std::string& dir() const noexcept { return dir_; }

 private:
  std::string dir_;
  int64_t period_ns_;
  int period_fd_ = -1, duty_fd_ = -1, enable_fd_ = -1;
};

// Writes a decimal integer with one pwrite at offset 0; false on error or a short write.
bool write_decimal(int fd, int64_t value) noexcept;
// The first line of a sysfs attribute as an integer; nullopt if it cannot be read or parsed.
std::optional<int64_t> read_decimal_attr(const std::string& path);
// <dir>/polarity says `want` (an absent attribute counts as normal).
bool polarity_is(const std::string& dir, PwmPolarity want);
// Sets <dir>/polarity to `want` if it says otherwise (the PWM must be disabled). Returns an
// empty string on success (or an absent attribute with want = normal), else the error.
std::string set_polarity(const std::string& dir, PwmPolarity want);

}  // namespace cubed::balancer
