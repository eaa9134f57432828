// The safety judgement of one cycle's inputs: is the estimator's state fit to act on, and the
// wheel within limits? Pure functions (no state, no syscalls), so every rule is unit-tested.
// Any verdict other than FaultReason::none turns the motor off (mode_machine.hpp).
#pragma once

#include <cstdint>

#include <cubed/shm/layout.hpp>

#include "balancer_config.hpp"

namespace cubed::balancer {

// Why the motor is off. Written into MotorCommand::reason for monitors; keep the values.
enum class FaultReason : uint32_t {
  none = 0,
  stale_state = 1,         // no new sample within 2 + limits.max_late_periods periods, cubed alive (hung)
  invalid_state = 2,       // the sample's kValid bit is clear
  implausible_state = 3,   // kImplausible set, a non-finite value, |phi| > 90° or |phi_dot| too large
  tilt_limit = 4,          // |phi| beyond the mode's limit (fell while balancing, left the face)
  wheel_speed_limit = 5,   // |psi_dot| beyond limits.max_wheel_speed_rad_s
  wheel_report_stale = 6,  // the motor driver's speed report is absent or older than 2 periods
  actuator_error = 7,      // the actuator refused a write
  start_refused = 8,       // a start command came in a pose that is neither a face nor upright
  jump_failed = 9,         // braked, but no catch within jump_up.brake_timeout_s
  stopped = 10,            // SIGUSR2 / shutdown
  writer_lost = 11,        // no new sample within 2 periods and cubed gone (stopped, exited, killed)
};
const char* to_string(FaultReason r) noexcept;

// The state sample itself: staleness against now (age of publish_time_ns > 2 periods),
// validity, plausibility. The tilt limit depends on the mode and is checked there.
[[nodiscard]] FaultReason check_state(const shm::State& s, int64_t now_ns, int64_t period_ns,
                                      const Limits& limits) noexcept;

struct WheelReading {
  bool ok = false;         // a report was read (not absent, not busy)
  double speed_rad_s = 0;  // psi_dot
  int64_t time_ns = 0;     // when the driver measured it
};
// max_age_periods: how old the report may be (2; more while a late sample is waited for, on
// the simulated cube whose motor driver runs in the late writer itself).
[[nodiscard]] FaultReason check_wheel(const WheelReading& w, int64_t now_ns, int64_t period_ns,
                                      const Limits& limits, int64_t max_age_periods = 2) noexcept;

}  // namespace cubed::balancer
