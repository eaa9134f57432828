#include "safe_off.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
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
  const bool enable_off = set_line(p.enable_chip, p.enable_line, p.enable_active_low, p.enable_bias, false,
                                   "cube-balancer safe-off enable", &name, errors);
  if (enable_off) say(fmt::format("motor enable {} inactive ({})", name, p.enable_active_low ? "high, active-low" : "low"));
  const std::string dir = fmt::format("{}/pwm{}", p.pwm_chip, p.pwm_channel);
  if (enable_off) {
    if (write_attr(dir + "/duty_cycle", 0, errors)) say(fmt::format("PWM {}/duty_cycle 0", dir));
    if (write_attr(dir + "/enable", 0, errors)) say(fmt::format("PWM {}/enable 0", dir));
  } else {
    // The driver may still be enabled: its set value to 0 N m, the PWM on.
    // The channel's own period; one never set (0) cannot be enabled: the configured one then.
    int64_t period = read_decimal_attr(dir + "/period").value_or(0);
    if (period <= 0 && write_attr(dir + "/period", p.pwm_period_ns, errors)) period = p.pwm_period_ns;
    if (period <= 0) period = p.pwm_period_ns;
    const int64_t duty = std::llround(std::clamp(p.duty_at_zero, 0.0, 1.0) * static_cast<double>(period));
    if (!polarity_is(dir, p.pwm_polarity)) {
      (void)write_attr(dir + "/enable", 0, errors);  // sysfs takes the polarity only while disabled
      if (std::string e = set_polarity(dir, p.pwm_polarity); !e.empty()) errors.push_back(std::move(e));
    }
    if (write_attr(dir + "/duty_cycle", duty, errors))
      say(fmt::format("PWM {}/duty_cycle {}: the 0 N m set value (duty_at_zero {:g} of {} ns), as the enable line "
                      "could not be set inactive",
                      dir, duty, p.duty_at_zero, period));
    if (write_attr(dir + "/enable", 1, errors)) say(fmt::format("PWM {}/enable 1 (the set value held)", dir));
  }
  if (set_line(p.brake_chip, p.brake_line, p.brake_active_low, p.brake_bias, p.brake_safe_engaged,
               "cube-balancer safe-off brake", &name, errors))
    say(fmt::format("brake {} {}", name, p.brake_safe_engaged ? "engaged" : "released"));
  return errors;
}

int safe_off_command(const std::string& config_path, const std::function<void(const std::string&)>& say) {
  const SafeOffConfig cfg = read_safe_off_config(config_path);
  for (const std::string& p : cfg.problems) say("safe-off: config: " + p);
  if (!cfg.hardware) {
    // The simulated driver (in cubed) turns its motor off by itself once the newest command is
    // older than 2 periods; the command channel is left as the dead balancer left it.
    say("safe-off: actuator \"simulator\": nothing to drive (cubed's simulated driver turns the motor off "
        "itself when the commands stop)");
    return 0;
  }
  std::vector<std::string> done;
  const std::vector<std::string> errors = safe_off(cfg.params, &done);
  for (const std::string& d : done) say("safe-off: " + d);
  for (const std::string& e : errors) say("safe-off: FAILED: " + e);
  if (errors.empty()) say("safe-off: motor off");
  return errors.empty() ? 0 : 1;
}

}  // namespace cubed::balancer
