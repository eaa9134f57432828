#include "hardware_actuator.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <cubed/shm/clock.hpp>

namespace cubed::balancer {

HardwareActuator::HardwareActuator(const HardwareParams& p, std::unique_ptr<GpioOutput> enable,
                                   std::unique_ptr<GpioOutput> brake, double max_torque_nm, std::string motor_channel,
                                   int64_t period_ns, std::unique_ptr<GpioOutput> heartbeat)
    : pwm_(p.pwm_chip, p.pwm_channel, p.pwm_period_ns, p.pwm_polarity),
      enable_(std::move(enable)),
      brake_(std::move(brake)),
      heartbeat_(std::move(heartbeat)),
      brake_safe_(p.brake_safe_engaged),
      duty_at_zero_(p.duty_at_zero),
      duty_per_nm_(p.duty_per_nm),
      max_nm_(max_torque_nm),
      speed_scale_(p.wheel_speed_scale),
      speed_path_(p.wheel_speed_path),
      report_(shm::ChannelWriter<shm::MotorReport>::create(std::move(motor_channel), period_ns)),
      stuck_cycles_(p.wheel_speed_stuck_cycles),
      stuck_torque_nm_(p.wheel_speed_stuck_torque_nm) {
  speed_fd_ = ::open(speed_path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (speed_fd_ < 0)
    throw std::runtime_error("wheel speed: cannot open " + speed_path_ + " for reading: " + std::strerror(errno));
  // Neutral set value while the driver is still disabled, then the PWM on (the driver reads
  // a missing PWM as a fault on some models).
  if (!pwm_.set_duty_ns(duty_ns_for(0.0)) || !pwm_.set_enabled(true))
    throw std::runtime_error("PWM: cannot write " + pwm_.dir() + ": " + std::strerror(errno));
  publish_report(false, 0.0, false);  // the driver powers up off
}

HardwareActuator::~HardwareActuator() {
  disable(FaultReason::stopped, shm::monotonic_ns());
  if (speed_fd_ >= 0) ::close(speed_fd_);
}

double HardwareActuator::clamped_nm(double torque_nm) const noexcept {
  return std::isfinite(torque_nm) ? std::clamp(torque_nm, -max_nm_, max_nm_) : 0.0;
}

int64_t HardwareActuator::duty_ns_for(double torque_nm) const noexcept {
  const double t = clamped_nm(torque_nm);
  const double duty = std::clamp(duty_at_zero_ + duty_per_nm_ * t, 0.0, 1.0);
  return std::llround(duty * static_cast<double>(pwm_.period_ns()));
}

bool HardwareActuator::brake_applied(const MotorOutput& out) const noexcept {
  const bool off = !out.motor_enabled || !std::isfinite(out.torque_nm);
  return out.brake || (off && brake_safe_);
}

bool HardwareActuator::apply(const MotorOutput& out, Mode, FaultReason, int64_t) noexcept {
  bool written = true;  // every write of this cycle went through
  bool result = true;
  if (!out.motor_enabled || !std::isfinite(out.torque_nm)) {
    // Off first, then the neutral set value, then the brake: engaged if asked (the jump-up's
    // brake phase), else at brake_safe.
    const bool brake = brake_applied(out);
    written = enable_ == nullptr || enable_->set(false);
    written = pwm_.set_duty_ns(duty_ns_for(0.0)) && written;
    const bool brake_ok = brake_ == nullptr || brake_->set(brake);
    written = brake_ok && written;
    applied_nm_ = 0.0;
    // Reported off whatever failed: the enable line went first, and the driver is off without it.
    publish_report(false, 0.0, brake && brake_ok);
    result = written && !(out.motor_enabled && !std::isfinite(out.torque_nm));
  } else {
    // On: release the brake, the set value, then enable.
    written = brake_ == nullptr || brake_->set(out.brake);
    written = written && pwm_.set_duty_ns(duty_ns_for(out.torque_nm));
    written = written && (enable_ == nullptr || enable_->set(true));
    // A failed write leaves the device's state unknown: nothing is reported now, and the
    // caller's disable() (it faults on false) publishes the motor off.
    if (written) {
      applied_nm_ = clamped_nm(out.torque_nm);
      publish_report(true, applied_nm_, out.brake);
    }
    result = written;
  }
  // One edge per cycle for the external monostable, only for a cycle that was written; a failed
  // toggle is not a reason to fault (the monostable then cuts the motor itself, its purpose).
  if (heartbeat_ != nullptr && written) {
    heartbeat_level_ = !heartbeat_level_;
    (void)heartbeat_->set(heartbeat_level_);
  }
  return result;
}

void HardwareActuator::publish_report(bool enabled, double torque_nm, bool brake) noexcept {
  shm::MotorReport r{};
  r.seq = ++report_seq_;
  // The speed's own measurement time: a failed read keeps the last good one, so the report
  // ages (and cubed's freshness check sees it) rather than passing an old speed as new.
  r.time_ns = last_wheel_.time_ns;
  r.wheel_speed_rad_s = last_wheel_.speed_rad_s;
  r.applied_torque_nm = enabled ? torque_nm : 0.0;
  r.command_seq = 0;  // this process is the controller and the driver's interface at once
  r.flags = (enabled ? shm::kReportMotorEnabled : 0U) | (brake ? shm::kReportBrakeOn : 0U);
  r.watchdog = static_cast<uint32_t>(shm::DriverWatchdog::ok);
  report_.publish(r);
}

WheelReading HardwareActuator::wheel_speed(int64_t now_ns) noexcept {
  char buf[32];
  const ssize_t n = ::pread(speed_fd_, buf, sizeof buf - 1, 0);  // sysfs: re-read from offset 0
  if (n <= 0) return {};
  const char* end = buf + n;
  const char* p = buf;
  while (p < end && *p == ' ') ++p;
  int64_t raw = 0;
  const auto [rest, ec] = std::from_chars(p, end, raw);
  if (ec != std::errc{} || (rest != end && *rest != '\n')) return {};
  // Torque since the last read must move the wheel: an unchanged reading after enough such
  // cycles is no longer a measurement. Stale until the reading changes.
  const bool torqued = std::abs(applied_nm_) >= stuck_torque_nm_;
  const bool stuck = unchanged_torqued_ >= stuck_cycles_;
  if (!have_raw_ || raw != last_raw_) {
    unchanged_torqued_ = 0;
    vouched_ns_ = now_ns;
  } else if (torqued) {
    if (unchanged_torqued_ < stuck_cycles_) ++unchanged_torqued_;
  } else if (!stuck) {
    unchanged_torqued_ = 0;  // little torque, no change: a wheel at rest or steady
    vouched_ns_ = now_ns;
  }
  have_raw_ = true;
  last_raw_ = raw;
  const int64_t time_ns = unchanged_torqued_ >= stuck_cycles_ ? vouched_ns_ : now_ns;
  last_wheel_ = {true, static_cast<double>(raw) * speed_scale_, time_ns};
  return last_wheel_;
}

void HardwareActuator::disable(FaultReason reason, int64_t now_ns) noexcept {
  apply(MotorOutput{}, Mode::fault, reason, now_ns);  // the brake at brake_safe, as every motor-off
}

std::unique_ptr<Actuator> open_hardware_actuator(const BalancerConfig& c, int64_t period_ns) {
  const HardwareParams& p = c.hardware;
  auto enable = std::make_unique<GpioOutput>(p.enable_chip, p.enable_line, p.enable_active_low, "cube-balancer enable",
                                             p.enable_bias);
  auto brake = std::make_unique<GpioOutput>(p.brake_chip, p.brake_line, p.brake_active_low, "cube-balancer brake",
                                            p.brake_bias, p.brake_safe_engaged);
  std::unique_ptr<GpioOutput> heartbeat;
  if (p.heartbeat_line >= 0)
    heartbeat = std::make_unique<GpioOutput>(p.heartbeat_chip, static_cast<unsigned>(p.heartbeat_line), false,
                                             "cube-balancer heartbeat");
  return std::make_unique<HardwareActuator>(p, std::move(enable), std::move(brake), c.limits.max_torque_nm,
                                            c.motor_channel(), period_ns, std::move(heartbeat));
}

}  // namespace cubed::balancer
