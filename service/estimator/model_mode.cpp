#include "estimator/model_mode.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "estimator/kalman_update.hpp"

namespace cubed::estimator {

using namespace model;

ModelFilter::ModelFilter(const Params& params) noexcept
    : FilterCore(fused::theta_noise(params)),
      params_(params),
      a_(params.model.mass_distance_kg_m * params.g_mps2 / params.model.inertia_kg_m2),
      b_pivot_(params.model.pivot_friction_nm_s / params.model.inertia_kg_m2),
      b_wheel_(params.model.wheel_friction_nm_s / params.model.inertia_kg_m2),
      c_(1.0 / params.model.inertia_kg_m2),
      gate2_(params.innovation_gate_sigma * params.innovation_gate_sigma),
      geometry_{params.r1_m, params.r2_m, params.g_mps2} {}

double ModelFilter::phi_ddot(const State& x, const DriveInput& drive) const noexcept {
  const double wheel = drive.valid ? drive.wheel_speed_rad_s : 0.0;
  const double torque = drive.valid ? drive.motor_torque_nm : 0.0;
  return a_ * std::sin(x(phi)) - b_pivot_ * x(phi_dot) + b_wheel_ * wheel - c_ * torque + x(disturbance);
}

void ModelFilter::initialise(const FusedMeasurement& m) noexcept {
  const double bias = x_(gyro_bias);
  const double bias_var = restart_bias_var(gyro_bias, params_.initial_gyro_bias_sigma_rad_s);
  x_ << m.phi_acc, 0.0, 0.0, bias;
  P_.setZero();
  P_(phi, phi) = fused::accel_noise(params_, m.phi_acc, m.theta_acc)(0, 0);
  P_(disturbance, disturbance) = 100.0;  // (rad/s²)²: unknown, the tangential difference pins it
  P_(gyro_bias, gyro_bias) = bias_var;
  start_rate(phi_dot, gyro_bias, m.gyro_count, m.phi_dot_gyro, params_.gyro_noise_rad_s, bias_var);
  start_theta(m.theta_acc);
}

void ModelFilter::predict(double dt, const DriveInput& drive) noexcept {
  // Second order in dt with φ̈ held over the step; the Jacobian of that map for the covariance.
  const double acc = phi_ddot(x_, drive);
  const double dacc_dphi = a_ * std::cos(x_(phi));
  x_(phi) += x_(phi_dot) * dt + 0.5 * acc * dt * dt;
  x_(phi_dot) += acc * dt;
  Covariance F = Covariance::Identity();
  F(phi, phi) += 0.5 * dacc_dphi * dt * dt;
  F(phi, phi_dot) = dt - 0.5 * b_pivot_ * dt * dt;
  F(phi, disturbance) = 0.5 * dt * dt;
  F(phi_dot, phi) = dacc_dphi * dt;
  F(phi_dot, phi_dot) = 1.0 - b_pivot_ * dt;
  F(phi_dot, disturbance) = dt;
  // d is a random walk of PSD q: its effect on phi_dot and phi integrated exactly (the white-jerk
  // chain's Q), plus the gyro bias walk.
  const double q = params_.model.disturbance_psd_rad2_s5;
  Covariance Q = Covariance::Zero();
  Q(phi, phi) = q * std::pow(dt, 5) / 20;
  Q(phi, phi_dot) = Q(phi_dot, phi) = q * std::pow(dt, 4) / 8;
  Q(phi, disturbance) = Q(disturbance, phi) = q * std::pow(dt, 3) / 6;
  Q(phi_dot, phi_dot) = q * std::pow(dt, 3) / 3;
  Q(phi_dot, disturbance) = Q(disturbance, phi_dot) = q * dt * dt / 2;
  Q(disturbance, disturbance) = q * dt;
  Q(gyro_bias, gyro_bias) = params_.gyro_bias_psd_rad2_s3 * dt;
  P_ = F * P_ * F.transpose() + Q;
  theta_var_ += params_.theta_psd_rad2_s * dt;
}

CorrectResult ModelFilter::correct(const FusedMeasurement& m, const DriveInput& drive, Excuse excuse) noexcept {
  // As the fused mode (fused.cpp): gate phi_acc and theta_acc, never phi_ddot_tan (a real torque
  // step moves it far beyond its noise; here the model even predicts that step). The dies'
  // sample ages enter as offsets computed from the model's own phi_ddot (sample_timing.hpp; the
  // model carries no jerk).
  CorrectResult result;
  const double acc = phi_ddot(x_, drive);
  const timing::Kinematics k{x_(phi), x_(phi_dot), acc, 0.0, theta_};
  PairInnovation<state_size> pair;
  pair.H(0, phi) = 1.0;
  pair.H(1, phi) = a_ * std::cos(x_(phi));
  pair.H(1, phi_dot) = -b_pivot_;
  pair.H(1, disturbance) = 1.0;
  bool apply_accel = false;
  if (m.has_accel) {
    const timing::AccelShift shift = timing::accel_shift(geometry_, m.ages, k);
    pair.H(0, phi_dot) = shift.dphi_acc[0];
    pair.y << wrap_pi(m.phi_acc - x_(phi) - shift.phi_acc), m.phi_ddot_tan - acc - shift.phi_ddot_tan;
    pair.S = pair.H * P_ * pair.H.transpose() + pair_noise(params_, x_(phi), theta_, shift);
    pair.theta_y = m.theta_acc - theta_;
    pair.theta_s = theta_var_ + theta_meas_var_;
    apply_accel = pair.passes(gate2_);
    result.accel_rejected = !apply_accel;
  }
  if (m.accel_failed_checks) result.accel_rejected = true;
  GyroInnovation<state_size> gyro;
  gyro.H(phi_dot) = 1.0;
  gyro.H(gyro_bias) = 1.0;
  if (m.gyro_count > 0) {
    gyro.z = m.phi_dot_gyro - timing::gyro_shift(m.ages, k);  // the reading moved to the edge
    gyro.count = m.gyro_count;
    gyro.var = params_.gyro_noise_rad_s * params_.gyro_noise_rad_s / m.gyro_count + timing::gyro_shift_var(m.ages, k);
  }
  if (!gate_gyros(gyro, x_, P_, apply_accel ? pair.y(1) * params_.nominal_period_s : 0.0, gate2_, result))
    return result;
  apply_corrections(x_, P_, theta_, theta_var_, pair, apply_accel, gyro, phi_dot, gate2_, params_.nominal_period_s,
                    excuse, result);
  return result;
}

}  // namespace cubed::estimator
