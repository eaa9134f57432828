// The motor driver's columns of a log row (logfmt/drive_columns.hpp) as the estimator's
// DriveInput (estimator/model_mode.hpp), which only Mode::model uses.
//
// valid = the row has drive columns && drive_fresh && !brake:
//  - absent: a log without them (cube-sim before the drive columns, the service's ring) has no
//    inputs; the model mode then predicts with T_M = 0 and reports stale, never valid (by design).
//  - drive_fresh = 0: the values are the driver's last known ones, not the torque applied over
//    this interval, so the prediction would use a wrong input: treated as absent.
//  - brake = 1: the brake's torque between wheel and body (up to sim.plant.brake_max_torque_nm,
//    20 times the motor's) is in the body equation but in no column, so J·φ̈ = m l·g·sin φ −
//    C_b·φ̇ − T_M + C_w·ψ̇ does not hold. Passing the row as valid would publish as valid a state
//    predicted without that torque; invalid, the filter keeps running on the accelerometers and
//    gyros (its disturbance state absorbs the brake) and its output is marked stale for the
//    brake's cycles, which is what the model can honestly say.
#pragma once

#include <optional>

#include "estimator/model_mode.hpp"
#include "logfmt/drive_columns.hpp"

namespace cubed::replay {

[[nodiscard]] inline estimator::DriveInput drive_input(const std::optional<logfmt::DriveRow>& row) noexcept {
  estimator::DriveInput d;
  if (!row) return d;
  d.valid = row->fresh && !row->brake;
  d.wheel_speed_rad_s = row->wheel_speed_rad_s;
  d.motor_torque_nm = row->motor_torque_nm;
  return d;
}

}  // namespace cubed::replay
