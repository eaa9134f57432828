// The cube's actuator: torque as the duty cycle of a sysfs PWM channel (the motor driver's
// set value: duty = duty_at_zero + duty_per_nm · T_M, e.g. an ESCON's 10..90 % input), the
// driver's enable and the brake as libgpiod output lines, and the wheel speed from a sysfs
// attribute the driver exposes (an integer times wheel_speed_scale). Everything is opened in
// the constructor; each cycle is a few pwrite/ioctl/pread calls, no allocation. With a
// heartbeat line, each apply() also toggles it (one ioctl): a retriggerable monostable on the
// driver's enable then cuts the motor when the cycles stop, the whole Pi included (README).
// The toggle comes after the cycle's writes and only if they all went through: a cycle whose
// torque or motor-off could not be written gives no edge, and the monostable cuts the motor.
//
// Every motor-off (idle, a fault, a stop, disable()) puts the brake at brake_safe; only an
// output that asks for the brake with the motor off (the jump-up's brake phase) engages it
// whatever brake_safe says. With the motor on, the brake is as asked (released in every mode
// that runs the motor).
//
// The wheel speed is fresh only while it can be believed: a reading that has not changed for
// wheel_speed_stuck_cycles reads in a row, each after a cycle that applied at least
// wheel_speed_stuck_torque_nm, is stale (a driver's attribute frozen, a stuck ADC). Its time
// then goes back to the last read that changed (or came with less torque), so the wheel
// check (safety.hpp, 2 periods) faults the motor off and the motor report ages; it stays so
// until the reading changes. The physics behind the defaults: the torque changes the wheel's
// speed by T/Θ_w per second less its friction; at 0.05 N m against the friction at the
// speed limit (C_w·320 rad/s = 0.016 N m for the simulated cube's 5e-5 N m s/rad, Θ_w =
// 6e-4 kg m²) that is ≥ 57 rad/s², 0.28 rad/s per 5 ms period, 2.8 rad/s over 10 periods: many
// counts of any speed input worth balancing on (1 rpm = 0.105 rad/s), while a reading at rest,
// or steady with less torque than that, stays fresh.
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
  // Engaged if asked; with the motor off (or a non-finite torque) also when brake_safe is.
  [[nodiscard]] bool brake_applied(const MotorOutput& out) const noexcept override;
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
  // The stuck-reading check: the torque set since the last read, the last raw value, how many
  // reads in a row found it unchanged under torque, and when a read last vouched for it.
  double applied_nm_ = 0.0;
  uint32_t stuck_cycles_;
  double stuck_torque_nm_;
  bool have_raw_ = false;
  int64_t last_raw_ = 0;
  uint32_t unchanged_torqued_ = 0;
  int64_t vouched_ns_ = 0;
};

// Opens the enable and brake lines from the config and builds the actuator; the report goes
// to config.motor_channel().
std::unique_ptr<Actuator> open_hardware_actuator(const BalancerConfig& config, int64_t period_ns);

}  // namespace cubed::balancer
