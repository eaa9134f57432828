// The motor driver's columns of a log row (logfmt/drive_columns.hpp) as the loop's
// pipeline::Drive, so the estimator's input (pipeline::drive_input: valid when fresh, also under
// the brake) and the status bits (pipeline::drive_status) come out as the service made them.
//  - no columns (an older log): no inputs; the model mode then predicts with T_M = 0 and
//    reports stale, never valid (by design).
//  - drive_fresh = 0: the values are the driver's last known ones, not this interval's.
//  - brake = 1: the brake's torque between wheel and body (up to sim.plant.brake_max_torque_nm)
//    is in no column; the model takes it as its unmodelled acceleration, like a tap.
#pragma once

#include <optional>

#include "logfmt/drive_columns.hpp"
#include "pipeline/drive_input.hpp"

namespace cubed::replay {

[[nodiscard]] inline pipeline::Drive drive_from_row(const std::optional<logfmt::DriveRow>& row) noexcept {
  if (!row) return {};
  return {row->fresh, row->brake, row->wheel_speed_rad_s, row->motor_torque_nm};
}

}  // namespace cubed::replay
