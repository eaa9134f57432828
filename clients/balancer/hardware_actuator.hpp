// The cube's actuator: torque as the duty cycle of a sysfs PWM channel (the motor driver's
// set value: duty = duty_at_zero + duty_per_nm · T_M, e.g. an ESCON's 10..90 % input), the
// driver's enable and the brake as libgpiod output lines, and the wheel speed from a sysfs
// attribute the driver exposes (an integer times wheel_speed_scale). Everything is opened in
// the constructor; each cycle is a few pwrite/ioctl/pread calls, no allocation. With a
// heartbeat line, each apply() also toggles it (one ioctl): a retriggerable monostable on the
// driver's enable then cuts the motor when the cycles stop, the whole Pi included (README).
//
// On the cube this actuator *is* the motor driver's interface, so it also plays the driver's
// part towards cubed: it creates the motor channel (shm::MotorReport, [channels] motor, "" =
// state + ".motor", as the simulated driver does) and publishes every cycle what it measured
// and set: the wheel speed with its measurement time, the clamped torque actually set (0 when
// disabled), the enable and brake lines. cubed reads it as its drive input (wheel speed and
// applied torque, for the model-based estimator and for recording). A seqlock store: no
// syscall, no allocation.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "actuator.hpp"
#include "balancer_config.hpp"
#include "gpio_output.hpp"
#include "sysfs_pwm.hpp"

namespace cubed::balancer {

class HardwareActuator final : public Actuator {
 public:
  // enable/brake: null only in tests on a machine without /dev/gpiochip* (the PWM and the
  // speed input are still exercised); production passes both (open_hardware_actuator).
  // heartbeat: null when [actuator.hardware] heartbeat_line = -1.
  // motor_channel: the MotorReport channel this process creates and alone writes (period_ns:
  // cubed's, for its header). Throws std::runtime_error naming the file or line and the cause,
  // shm::SegmentError if another live process (e.g. a simulated driver) holds the channel.
  HardwareActuator(const HardwareParams& params, std::unique_ptr<GpioOutput> enable, std::unique_ptr<GpioOutput> brake,
                   double max_torque_nm, std::string motor_channel, int64_t period_ns,
                   std::unique_ptr<GpioOutput> heartbeat = nullptr);
  ~HardwareActuator() override;

  bool apply(const MotorOutput& out, Mode mode, FaultReason reason, int64_t now_ns) noexcept override;
  WheelReading wheel_speed(int64_t now_ns) noexcept override;
  // Motor off, neutral set value, brake at brake_safe.
  void disable(FaultReason reason, int64_t now_ns) noexcept override;
  const char* name() const noexcept override { return "hardware"; }

  [[nodiscard]] int64_t duty_ns_for(double torque_nm) const noexcept;
  // The clamped torque a duty would set (what the report calls applied).
  [[nodiscard]] double clamped_nm(double torque_nm) const noexcept;

 private:
  void publish_report(bool enabled, double torque_nm, bool brake) noexcept;

  SysfsPwm pwm_;
  std::unique_ptr<GpioOutput> enable_, brake_, heartbeat_;
  bool heartbeat_level_ = false;
  bool brake_safe_;
  double duty_at_zero_, duty_per_nm_, max_nm_, speed_scale_;
  int speed_fd_ = -1;
  std::string speed_path_;
  shm::ChannelWriter<shm::MotorReport> report_;
  uint64_t report_seq_ = 0;
  WheelReading last_wheel_{};  // the last good reading: a failed read never looks fresh
};

// Opens the enable and brake lines from the config and builds the actuator; the report goes
// to config.motor_channel().
std::unique_ptr<Actuator> open_hardware_actuator(const BalancerConfig& config, int64_t period_ns);

}  // namespace cubed::balancer
