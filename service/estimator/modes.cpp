#include "estimator/modes.hpp"

#include <algorithm>
#include <cmath>

namespace cubed::estimator {

void FusedRun::run(const Measurement& m, const Cycle& cycle, Output& out) noexcept {
  const bool bad = run_.advance(filter_, fused::phi_dot, m, cycle.restart,
                                [&](bool bad_sample) {
                                  filter_.predict(cycle.dt_s);
                                  return bad_sample ? CorrectResult{} : filter_.correct(m.fused, run_.excuse());
                                },
                                out);
  const fused::State& x = filter_.state();
  out.phi = x(fused::phi);
  out.phi_dot = x(fused::phi_dot);
  out.phi_ddot = x(fused::phi_ddot);
  out.theta = filter_.theta();
  out.gyro_bias_rad_s = x(fused::gyro_bias);
  run_.mark_warmup_and_validity(!bad, out);
}

double FusedRun::jerk_rad_s3() const noexcept { return filter_.state()(fused::phi_dddot); }

void ModelRun::run(const Measurement& m, const Cycle& cycle, Output& out) noexcept {
  DriveInput drive = cycle.drive;
  if (!std::isfinite(drive.motor_torque_nm) || !std::isfinite(drive.wheel_speed_rad_s)) drive = DriveInput{};
  drive.motor_torque_nm = std::clamp(drive.motor_torque_nm, -limits_.max_torque_nm, limits_.max_torque_nm);
  drive.wheel_speed_rad_s =
      std::clamp(drive.wheel_speed_rad_s, -limits_.max_wheel_speed_rad_s, limits_.max_wheel_speed_rad_s);
  const bool bad = run_.advance(filter_, model::phi_dot, m, cycle.restart,
                                [&](bool bad_sample) {
                                  filter_.predict(cycle.dt_s, drive);
                                  return bad_sample ? CorrectResult{} : filter_.correct(m.fused, drive, run_.excuse());
                                },
                                out);
  if (!drive.valid) out.status |= status::stale;
  const model::State& x = filter_.state();
  out.phi = x(model::phi);
  out.phi_dot = x(model::phi_dot);
  out.phi_ddot = filter_.phi_ddot(x, drive);
  out.theta = filter_.theta();
  out.gyro_bias_rad_s = x(model::gyro_bias);
  run_.mark_warmup_and_validity(!bad && drive.valid, out);
}

void BaselineRun::run(const Measurement& m, const Cycle& cycle, Output& out) noexcept {
  bool bad = m.bad || m.accel_suspect || (m.gyro_saturated && m.fused.gyro_count == 0);
  if (cycle.restart || !started_) {
    baseline_.reset();
    started_ = true;
  }
  if (m.fused.gyro_count > 0 && !bad) last_phi_dot_gyro_ = m.fused.phi_dot_gyro;
  if (!bad && m.fused.has_accel) {
    // The measurement step refused a G without x-y component, so the report's eq. 6
    // (docs/physics.md §8) is finite here; a result that is not (a calibration gone wrong) must
    // not enter the moving averages, where it would stay for good.
    const BaselineMode::Result r = baseline_.peek(m.f1, m.f2, last_phi_dot_gyro_);
    if (std::isfinite(r.phi) && std::isfinite(r.phi_dot) && std::isfinite(r.phi_ddot) && std::isfinite(r.theta)) {
      last_ = baseline_.push(r);
    } else {
      bad = true;
      out.status |= status::implausible;
    }
  }
  if (bad) {
    ++bad_run_;
    if (bad_run_ > max_bad_samples_) baseline_.reset();
  } else {
    bad_run_ = 0;
  }
  out.phi = last_.phi;
  out.phi_dot = last_.phi_dot;
  out.phi_ddot = last_.phi_ddot;
  out.theta = last_.theta;
  out.bad_sample_run = bad_run_;
  if (!baseline_.full()) out.status |= status::warming_up;
  if (!bad && baseline_.full()) out.status |= status::valid;
}

}  // namespace cubed::estimator
