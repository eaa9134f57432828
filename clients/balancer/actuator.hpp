// The balancer's one way to the motor and the brake: a narrow interface with two
// implementations, the simulated motor driver behind the command channel (sim_actuator.hpp)
// and the cube's PWM + GPIO lines (hardware_actuator.hpp). Called from the control loop every
// cycle: noexcept, no allocation; a false return is a device error (the caller faults).
#pragma once

#include <cstdint>

#include <cubed/shm/clock.hpp>

#include "mode_machine.hpp"
#include "safety.hpp"

namespace cubed::balancer {

class Actuator {
 public:
  virtual ~Actuator() = default;

  // One cycle's output: motor enable, torque on the wheel (N m, + speeds the wheel up
  // relative to the body), brake. mode/reason ride along for monitors where the device can
  // carry them. Order on the device: torque before enable, disable before anything else.
  virtual bool apply(const MotorOutput& out, Mode mode, FaultReason reason, int64_t now_ns) noexcept = 0;
  // The brake apply() sets for this output, which monitors are shown: as asked, unless the
  // device puts every motor-off at a safe brake state of its own (hardware_actuator.hpp).
  [[nodiscard]] virtual bool brake_applied(const MotorOutput& out) const noexcept { return out.brake; }
  // The motor driver's wheel speed psi_dot (rad/s), with its measurement time.
  virtual WheelReading wheel_speed(int64_t now_ns) noexcept = 0;
  // The safe state: motor disabled, zero torque, brake at its safe state (released unless the
  // hardware actuator is configured otherwise). Best effort, never fails loudly: it is the
  // RAII guard's and every error path's call.
  virtual void disable(FaultReason reason, int64_t now_ns) noexcept = 0;
  // Re-acquires a lost input (e.g. the simulated driver's report after cubed restarted).
  // May make syscalls and allocate: called only while the motor is off, rate-limited.
  virtual void recover() noexcept {}
  virtual const char* name() const noexcept = 0;
};

// RAII: whatever ends the scope (return, exception, SIGTERM's orderly exit), the motor is off.
class MotorOffGuard {
 public:
  explicit MotorOffGuard(Actuator& a) noexcept : a_(a) {}
  ~MotorOffGuard() { a_.disable(FaultReason::stopped, shm::monotonic_ns()); }
  MotorOffGuard(const MotorOffGuard&) = delete;
  MotorOffGuard& operator=(const MotorOffGuard&) = delete;

 private:
  Actuator& a_;
};

}  // namespace cubed::balancer
