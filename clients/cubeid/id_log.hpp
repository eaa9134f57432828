// The logs cubeid fits, either of:
//  - a recording of the running service, `cubestat --record FILE` (the raw-log format with the
//    estimate phi,phi_dot,phi_ddot,theta,status,seq and the drive columns): rows whose estimate
//    was not valid (status without shm::kValid) or whose motor report was not fresh are marked
//    unusable;
//  - an estimate/truth log (logfmt/state_log.hpp: t_ns,phi,phi_dot,phi_ddot,theta, e.g. cube-sim's
//    --truth) with the drive columns.
// The drive columns are logfmt/drive_columns.hpp's: wheel_speed (rad/s, the wheel relative to the
// body), motor_torque_nm (the torque applied over the interval that ended at the row), and the
// optional brake (rows the model does not cover) and drive_fresh. Offline only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "logfmt/motion.hpp"

namespace cubed::cubeid {

// The motion (wheel_speed: ψ̇, the report's φ̇_w, docs/physics.md §5) and the drive.
struct IdSample : logfmt::WheelMotion {
  double torque_nm = 0;    // T_M, N m
  bool brake = false;
  bool usable = true;      // the estimate was valid and the drive fresh (a recording's flags)
};

// Throws std::runtime_error if the file cannot be opened, holds no row or has no drive columns
// (naming the file and the columns it needs), logfmt::FormatError (file, line and column) on a
// malformed row.
std::vector<IdSample> read_id_log(const std::string& path);

}  // namespace cubed::cubeid
