#include "pipeline/drive_input.hpp"

#include <cmath>

#include <cubed/shm/layout.hpp>

namespace cubed::pipeline {

Drive drive_from_report(const shm::MotorReport& report, int64_t edge_time_ns, int64_t now_ns, int64_t period_ns,
                        const Drive& last) noexcept {
  if (!std::isfinite(report.wheel_speed_rad_s) || !std::isfinite(report.applied_torque_nm)) {
    Drive kept = last;
    kept.fresh = false;
    return kept;
  }
  Drive d;
  d.wheel_speed_rad_s = report.wheel_speed_rad_s;
  d.motor_torque_nm = report.applied_torque_nm;
  d.brake = (report.flags & shm::kReportBrakeOn) != 0;
  d.fresh = report.seq != 0 && report.time_ns >= edge_time_ns - 2 * period_ns && report.time_ns <= now_ns + period_ns;
  return d;
}

estimator::DriveInput drive_input(const Drive& drive) noexcept {
  return {drive.fresh, drive.wheel_speed_rad_s, drive.motor_torque_nm};
}

uint32_t drive_status(const Drive& drive) noexcept {
  return drive.fresh ? shm::kDriveFresh | (drive.brake ? shm::kBrakeHolding : 0U) : 0U;
}

}  // namespace cubed::pipeline
