// The cube's motor hardware driven to its safe state with no controller running: what
// `cube-balancer --safe-off` does, run by the unit's ExecStopPost= after every exit of the
// balancer (kill -9, a crash, the OOM killer, the watchdog's kill of a hung loop). A Raspberry
// Pi keeps a released GPIO output at its last level and the sysfs PWM keeps its duty cycle, so
// without this the wheel keeps its last torque. Needs neither cubed's state segment nor the
// motor channel. The lines the dead process held are free again: the kernel releases a
// request when its file descriptor closes, at any exit (drivers/gpio/gpiolib-cdev.c).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "balancer_config.hpp"

namespace cubed::balancer {

// In this order, each tried even when an earlier one failed: the driver's enable line to its
// inactive level (the motor is off whatever the PWM does); the PWM's duty_cycle to 0 and its
// enable to 0; the brake line to brake_safe. If the enable line could not be set, the driver
// may still be enabled and the PWM is its set value: then the PWM goes to the 0 N m set value
// (duty_at_zero of the channel's period, at pwm_polarity) and stays enabled instead, as a
// duty of 0 is full reverse torque on a driver whose set value spans the whole duty range.
// Returns one message per failure, naming the file or line and the cause; empty: all done.
// done (optional) gets one line per step that worked.
std::vector<std::string> safe_off(const HardwareParams& params, std::vector<std::string>* done = nullptr);

// The whole `cube-balancer --safe-off`: the config read as read_safe_off_config does (only
// [actuator] and the safe-off's keys, each falling back to its default), each key it could not
// read said, then safe_off(). Every line for the operator goes to say. Returns the exit status:
// 0 every step worked (or kind = "simulator": nothing to drive), 1 a step failed.
int safe_off_command(const std::string& config_path, const std::function<void(const std::string&)>& say);

}  // namespace cubed::balancer
