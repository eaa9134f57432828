// cube-balancer's configuration: config/balancer.toml, read with service/config's TableReader
// (typed, range-checked keys; unknown keys rejected; every error names file:line:column, the
// dotted key, what was found and what was expected). Field names are the TOML keys.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gpio_bias.hpp"

namespace cubed::balancer {

inline constexpr const char* kDefaultConfigPath = "/etc/cubed/balancer.toml";

struct ChannelNames {            // [channels]
  std::string state = "/cubed.state";  // the cubed state segment (read-only)
  std::string command;           // "" = state + ".command" (written: the motor command)
  std::string motor;             // "" = state + ".motor" (read: the motor driver's report)
  std::string controller;        // "" = state + ".controller" (written: shm::ControllerStatus)
};

struct Gains {                   // [gains]: u = -(k_phi·phi + k_phi_dot·phi_dot + k_wheel·psi_dot)
  double k_phi = -10.9;          // N m/rad
  double k_phi_dot = -1.09;      // N m s/rad
  double k_wheel = -0.0014;      // N m s/rad
};

struct Limits {                  // [limits]
  double max_torque_nm = 0.4;            // |T_M| commanded, (0, 5]
  double max_wheel_speed_rad_s = 320.0;  // |psi_dot| beyond this: fault, (0, 1000]
  double max_balance_phi_deg = 15.0;     // |phi| beyond this while balancing: fault, (0, 45]
  double max_phi_dot_rad_s = 20.0;       // |phi_dot| beyond this is implausible: fault, (0, 100]
  // Balancing, up to this many samples in a row that are not valid or implausible are ridden
  // through with the last command held; one more faults. Stale always faults. [0, 10]
  uint32_t max_rejected_samples = 2;
  // No new sample within 2 periods, but its writer (cubed) alive: the sample is late, not
  // lost; the last command is held for up to this many periods more, then the motor goes
  // off. A writer found gone (stopped, exited, killed) turns it off at once. [0, 20]
  uint32_t max_late_periods = 3;
};

struct JumpUp {                  // [jump_up]
  double floor_angle_deg = 45.0;         // the faces are at phi = ±floor_angle, (0, 90]
  double face_tolerance_deg = 5.0;       // "lying on a face": ||phi| - floor| within this, (0, 20]
  double wheel_speed_rad_s = 213.0;      // spin-up target before the brake, (0, 1000]
  double spin_gain_nm_s = 0.05;          // proportional speed loop of the spin-up, (0, 1]
  double spin_torque_rate_nm_per_s = 4.0;  // spin-up torque slew limit (no jolt on the floor contact), (0, 1000]
  double settle_s = 0.5;                 // minimum spin-up time (the cube settles on its face), [0, 10]
  double speed_tolerance = 0.005;        // brake when |psi_dot - target| < this · target, (0, 0.1]
  double catch_deg = 8.0;                // brake released, balancing starts, below this |phi|, (0, 30]
  double brake_timeout_s = 1.0;          // no catch within this after braking: fault, (0, 10]
};

// [identify]: the identification experiment (excitation.hpp; docs/calibration.md §2, "The
// experiment that makes the parameters identifiable"). Off unless cube-balancer --identify.
struct Identify {
  double step_nm = 0.04;           // torque step added to the LQR command, (0, 1], < limits.max_torque_nm
  double step_interval_s = 0.25;   // a new step sign this often, [0.01, 10]
  double steps_s = 2.5;            // length of one burst of steps, [step_interval_s, 60]
  double settle_s = 1.0;           // plain balancing before each burst and each fall, [0, 60]
  double fall_deg = 4.0;           // a fall ends (the LQR catches) at this |phi|, (0, 45), < limits.max_balance_phi_deg
  double fall_max_s = 1.0;         // ... or after this long, (0, 10]
  double fall_start_phi_deg = 0.5;        // a fall starts only below this |phi|, (0, 5], < fall_deg
  double fall_start_phi_dot_rad_s = 0.1;  // ... and below this |phi_dot|, (0, 5]
  double duration_s = 60.0;        // the experiment's length, [0, 86400], 0 = until stopped
};

// The sysfs PWM's polarity attribute (Documentation/driver-api/pwm.rst): "inversed" swaps the
// active and inactive levels, so the duty the driver sees is 1 - duty_cycle/period.
enum class PwmPolarity : uint8_t { normal, inversed };

struct HardwareParams {          // [actuator.hardware]
  std::string pwm_chip = "/sys/class/pwm/pwmchip0";  // sysfs PWM chip directory
  uint32_t pwm_channel = 0;                          // pwmM under it (must be exported)
  int64_t pwm_period_ns = 50'000;                    // 20 kHz, [1000, 1e9]
  // Set at open, while the PWM is disabled: the duty keys mean what they say whatever an
  // overlay or an earlier user left. "normal" also passes a channel without the attribute.
  PwmPolarity pwm_polarity = PwmPolarity::normal;
  double duty_at_zero = 0.5;     // duty fraction for 0 N m (ESCON-style 10..90 % set value), [0, 1]
  double duty_per_nm = 1.0;      // duty fraction per N m (0.4 N m -> +0.4), (0, 10], sign = wiring
  std::string enable_chip = "gpiochip0";  // motor driver enable line: chip (path, name, number, label)
  uint32_t enable_line = 0;
  bool enable_active_low = false;
  GpioBias enable_bias = GpioBias::pull_down;  // a released line must read off (loader checks)
  std::string brake_chip = "gpiochip0";   // brake line
  uint32_t brake_line = 1;
  bool brake_active_low = false;
  GpioBias brake_bias = GpioBias::as_is;  // if a pull: towards brake_safe (loader checks)
  // The brake when nothing controls the motor (safe-off, disable()): released by default, as
  // engaging the brake of a spinning wheel hands its momentum to the body.
  bool brake_safe_engaged = false;
  // Heartbeat for an external retriggerable monostable on the driver's enable: toggled every
  // cycle. heartbeat_line < 0: none.
  std::string heartbeat_chip = "gpiochip0";
  int32_t heartbeat_line = -1;
  std::string wheel_speed_path;  // sysfs attribute with the driver's speed (an integer); required
  double wheel_speed_scale = 1.0;  // rad/s per unit of that attribute, non-zero
  // A speed reading that has not changed for this many cycles in a row, each with at least
  // wheel_speed_stuck_torque_nm applied, is stale (hardware_actuator.hpp). [2, 1000]
  uint32_t wheel_speed_stuck_cycles = 10;
  double wheel_speed_stuck_torque_nm = 0.05;  // (0, 5], below limits.max_torque_nm
};

struct BalancerConfig {
  ChannelNames channels;
  Gains gains;
  Limits limits;
  JumpUp jump_up;
  Identify identify;
  enum class ActuatorKind : uint8_t { simulator, hardware };
  ActuatorKind actuator = ActuatorKind::simulator;  // [actuator] kind = "simulator" | "hardware"
  HardwareParams hardware;
  std::string path;

  [[nodiscard]] std::string command_channel() const {
    return channels.command.empty() ? channels.state + ".command" : channels.command;
  }
  [[nodiscard]] std::string motor_channel() const {
    return channels.motor.empty() ? channels.state + ".motor" : channels.motor;
  }
  [[nodiscard]] std::string controller_channel() const {
    return channels.controller.empty() ? channels.state + ".controller" : channels.controller;
  }
};

// What `cube-balancer --safe-off` reads (safe_off.hpp), from the file and its drop-ins merged
// as the balancer reads them (read_safe_off_config; parse_safe_off_config: one file's text):
// [actuator] kind and the keys of [actuator.hardware] its steps use, each on its own: a key
// that is missing keeps its default, one that cannot be read (wrong type, out of range) gets
// its default and a problem line. Lines of a file that are not TOML are dropped one by one
// (each named) and the rest is read; a file that cannot be read at all adds nothing. kind is
// "hardware" unless the files, read whole, say "simulator" or leave it out: a safe-off that drives absent pins fails
// harmlessly, one that skips the cube's motor does not. A bias that would pull its line away
// from its safe level (or cannot be read) becomes the pull towards it. Never throws a
// ConfigError; nothing else of the file (gains, limits, the other hardware keys) is looked at.
struct SafeOffConfig {
  bool hardware = true;     // [actuator] kind
  HardwareParams params;    // only the safe-off's keys read, the others at their defaults
  std::vector<std::string> problems;  // "file:line:column: key = found: expected ...; using ..."
};
SafeOffConfig read_safe_off_config(const std::string& path);
SafeOffConfig parse_safe_off_config(std::string_view text, const std::string& name);

// Throws config::ConfigError (file, line, key, found, expected).
BalancerConfig load_balancer_config(const std::string& path);
BalancerConfig parse_balancer_config(std::string_view text, const std::string& name);
// The state segment's name and every channel name derived from it (state + ".command", ...)
// against shm::valid_name; the loaders run it, main again after --shm. Throws ConfigError.
void check_channel_names(const BalancerConfig& config);

}  // namespace cubed::balancer
