#include "sysfs_pwm.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace cubed::balancer {
namespace {

int open_attr(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error("PWM: cannot open " + path + " for writing: " + std::strerror(errno) +
                             " (is the channel exported and the user allowed to write it?)");
  return fd;
}

// The attribute's first line, without the newline; nullopt if it cannot be opened or read.
std::optional<std::string> read_line(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  char buf[64];
  const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
  const int err = errno;
  ::close(fd);
  errno = err;
  if (n < 0) return std::nullopt;
  std::string s(buf, static_cast<size_t>(n));
  return s.substr(0, s.find('\n'));
}

const char* polarity_word(PwmPolarity p) { return p == PwmPolarity::inversed ? "inversed" : "normal"; }

}  // namespace

bool write_decimal(int fd, int64_t value) noexcept {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf - 1, value);
  if (ec != std::errc{}) return false;
  *end = '\n';
  const auto n = static_cast<ssize_t>(end + 1 - buf);
  return ::pwrite(fd, buf, static_cast<size_t>(n), 0) == n;
}

std::optional<int64_t> read_decimal_attr(const std::string& path) {
  const std::optional<std::string> line = read_line(path);
  if (!line) return std::nullopt;
  int64_t value = 0;
  const auto [rest, ec] = std::from_chars(line->data(), line->data() + line->size(), value);
  if (ec != std::errc{} || rest != line->data() + line->size()) return std::nullopt;
  return value;
}

bool polarity_is(const std::string& dir, PwmPolarity want) {
  const std::optional<std::string> now = read_line(dir + "/polarity");
  return now ? *now == polarity_word(want) : (errno == ENOENT && want == PwmPolarity::normal);
}

std::string set_polarity(const std::string& dir, PwmPolarity want) {
  const std::string path = dir + "/polarity";
  const std::optional<std::string> now = read_line(path);
  if (!now) {
    if (errno == ENOENT && want == PwmPolarity::normal) return {};  // no polarity support: normal
    return "PWM: cannot read " + path + ": " + std::strerror(errno) +
           (errno == ENOENT ? " (the channel cannot invert: [actuator.hardware] pwm_polarity = \"inversed\" needs it)"
                            : "");
  }
  if (*now == polarity_word(want)) return {};
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  const std::string text = std::string(polarity_word(want)) + "\n";
  const bool ok = fd >= 0 && ::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size());
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok)
    return "PWM: cannot write \"" + std::string(polarity_word(want)) + "\" to " + path + " (it says \"" + *now +
           "\"): " + std::strerror(err);
  return {};
}

SysfsPwm::SysfsPwm(const std::string& chip_dir, unsigned channel, int64_t period_ns, PwmPolarity polarity)
    : dir_(chip_dir + "/pwm" + std::to_string(channel)), period_ns_(period_ns) {
  try {
    enable_fd_ = open_attr(dir_ + "/enable");
    if (!set_enabled(false))
      throw std::runtime_error("PWM: cannot write 0 to " + dir_ + "/enable: " + std::strerror(errno));
    duty_fd_ = open_attr(dir_ + "/duty_cycle");
    period_fd_ = open_attr(dir_ + "/period");
    if (!set_duty_ns(0) || !write_decimal(period_fd_, period_ns))
      throw std::runtime_error("PWM: cannot set up " + dir_ + " with period " + std::to_string(period_ns) +
                               " ns: " + std::strerror(errno));
    if (const std::string error = set_polarity(dir_, polarity); !error.empty()) throw std::runtime_error(error);
  } catch (...) {
    for (int fd : {enable_fd_, duty_fd_, period_fd_})
      if (fd >= 0) ::close(fd);
    throw;
  }
}

SysfsPwm::~SysfsPwm() {
  set_enabled(false);
  for (int fd : {enable_fd_, duty_fd_, period_fd_})
    if (fd >= 0) ::close(fd);
}

bool SysfsPwm::set_duty_ns(int64_t duty_ns) noexcept {
  return write_decimal(duty_fd_, std::clamp<int64_t>(duty_ns, 0, period_ns_));
}

bool SysfsPwm::set_enabled(bool on) noexcept { return write_decimal(enable_fd_, on ? 1 : 0); }

}  // namespace cubed::balancer
