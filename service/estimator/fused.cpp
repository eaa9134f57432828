#include "estimator/fused.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "estimator/kalman_update.hpp"
#include "estimator/two_accel_geometry.hpp"

namespace cubed::estimator {

namespace fused {

Covariance transition(double dt) noexcept {
  // Taylor series of the integrator chain: F_ij = dt^(j−i)/(j−i)! for i ≤ j ≤ phi_dddot.
  Covariance F = Covariance::Identity();
  for (int i = phi; i <= phi_dddot; ++i) {
    double term = 1.0;
    for (int j = i + 1; j <= phi_dddot; ++j) {
      term *= dt / (j - i);
      F(i, j) = term;
    }
  }
  return F;
}

Covariance process_noise(const Params& p, double dt) noexcept {
  constexpr double factorial[] = {1, 1, 2, 6};
  Covariance Q = Covariance::Zero();
  for (int i = phi; i <= phi_dddot; ++i) {
    for (int j = phi; j <= phi_dddot; ++j) {
      const int a = phi_dddot - i, b = phi_dddot - j;
      Q(i, j) = p.snap_psd_rad2_s9 * std::pow(dt, a + b + 1) /
                (factorial[a] * factorial[b] * (a + b + 1));
    }
  }
  Q(gyro_bias, gyro_bias) = p.gyro_bias_psd_rad2_s3 * dt;
  return Q;
}

Eigen::Matrix2d accel_noise(const Params& p, double phi_rad, double theta_rad) noexcept {
  const double mu = geometry::mu(p.r1_m, p.r2_m);
  const double var = p.accel_noise_mps2 * p.accel_noise_mps2;
  const double g_xy = std::fabs(1.0 - mu) * p.g_mps2 * std::cos(theta_rad);
  const double dr = p.r1_m - p.r2_m;
  Eigen::Matrix2d R;
  R(0, 0) = var * (1.0 + mu * mu) / (g_xy * g_xy);
  R(1, 1) = 2.0 * var / (dr * dr);
  R(0, 1) = R(1, 0) = -geometry::side(mu) * std::cos(phi_rad) * var * (1.0 + mu) / (g_xy * dr);
  return R;
}

double theta_noise(const Params& p) noexcept {
  const double mu = geometry::mu(p.r1_m, p.r2_m);
  const double g = std::fabs(1.0 - mu) * p.g_mps2;
  return p.accel_noise_mps2 * p.accel_noise_mps2 * (1.0 + mu * mu) / (g * g);
}

}  // namespace fused

using namespace fused;

FusedFilter::FusedFilter(const Params& params) noexcept
    : FilterCore(fused::theta_noise(params)),
      params_(params),
      gate2_(params.innovation_gate_sigma * params.innovation_gate_sigma),
      nominal_dt_s_(params.nominal_period_s),
      F_nominal_(transition(params.nominal_period_s)),
      Q_nominal_(process_noise(params, params.nominal_period_s)),
      geometry_{params.r1_m, params.r2_m, params.g_mps2} {}

void FusedFilter::initialise(const FusedMeasurement& m) noexcept {
  const double bias = x_(gyro_bias);
  const double bias_var = restart_bias_var(gyro_bias, params_.initial_gyro_bias_sigma_rad_s);
  const Eigen::Matrix2d Ra = accel_noise(params_, m.phi_acc, m.theta_acc);
  x_ << m.phi_acc, 0.0, m.phi_ddot_tan, 0.0, bias;
  P_.setZero();
  P_(phi, phi) = Ra(0, 0);
  P_(phi_ddot, phi_ddot) = Ra(1, 1);
  P_(phi, phi_ddot) = P_(phi_ddot, phi) = Ra(0, 1);
  P_(gyro_bias, gyro_bias) = bias_var;
  P_(phi_dddot, phi_dddot) = 1e4;  // (rad/s³)²: unknown, a few samples pin it down
  start_rate(phi_dot, gyro_bias, m.gyro_count, m.phi_dot_gyro, params_.gyro_noise_rad_s, bias_var);
  start_theta(m.theta_acc);
}

void FusedFilter::predict(double dt_s) noexcept {
  // The edge period is almost always nominal: reuse the precomputed matrices then.
  const bool nominal = std::fabs(dt_s - nominal_dt_s_) < 1e-3 * nominal_dt_s_;
  const Covariance F = nominal ? F_nominal_ : transition(dt_s);
  const Covariance Q = nominal ? Q_nominal_ : process_noise(params_, dt_s);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  theta_var_ += params_.theta_psd_rad2_s * dt_s;
}

CorrectResult FusedFilter::correct(const FusedMeasurement& m, Excuse excuse) noexcept {
  // Only quantities the model predicts well are gated: phi_acc (G cancels all motion but what the
  // dies' sample instants leave, which the timing model carries) and theta_acc. phi_ddot_tan is
  // not gated: a torque step really does move it by far more than its noise in one sample, and
  // any corruption of f1_x or f2_x that moves it also moves G_x, so the phi_acc gate sees it.
  CorrectResult result;
  PairInnovation<state_size> pair;
  bool apply_accel = false;
  // The pair's innovation and its covariance from the current prior.
  auto linearise_accel = [&] {
    const timing::Kinematics k{x_(phi), x_(phi_dot), x_(phi_ddot), x_(phi_dddot), theta_};
    const timing::AccelShift shift = timing::accel_shift(geometry_, m.ages, k);
    pair.H(0, phi) = 1.0;
    pair.H(0, phi_dot) = shift.dphi_acc[0];
    pair.H(0, phi_ddot) = shift.dphi_acc[1];
    pair.H(0, phi_dddot) = shift.dphi_acc[2];
    pair.H(1, phi_dot) = shift.dphi_ddot_tan[0];
    pair.H(1, phi_ddot) = 1.0 + shift.dphi_ddot_tan[1];
    pair.H(1, phi_dddot) = shift.dphi_ddot_tan[2];
    pair.y << wrap_pi(m.phi_acc - x_(phi) - shift.phi_acc), m.phi_ddot_tan - x_(phi_ddot) - shift.phi_ddot_tan;
    pair.S = pair.H * P_ * pair.H.transpose() + pair_noise(params_, x_(phi), theta_, shift);
  };
  if (m.has_accel) {
    linearise_accel();
    pair.theta_y = m.theta_acc - theta_;
    pair.theta_s = theta_var_ + theta_meas_var_;
    apply_accel = pair.passes(gate2_);
    result.accel_rejected = !apply_accel;
    if (apply_accel && pair.y(1) * pair.y(1) > gate2_ * pair.S(1, 1)) {
      // A change of acceleration the white-snap prior calls impossible: a torque pulse begins or
      // ends (a tap). Left to the prior, phi_ddot follows with a gain of ~0.4 and the jerk it
      // learns on the pulse's rise is extrapolated past its end: on cube-sim's taps phi_ddot
      // overshot by 100 rad/s², and the pair's correlated noise turned that error into a phi
      // 1.2° off, published as valid. Widening the prior of phi_ddot by the innovation and of the
      // jerk by the innovation per period lets phi_ddot follow phi_ddot_tan within the sample and
      // the jerk be learnt afresh. (Widening phi_dot and phi with them, as for a gyro step, cost
      // phi accuracy after impacts.) A corrupt x axis that passes the phi_acc gate can do this
      // for one sample, but it does not start a tap (KalmanRun::judge needs the gyros for that).
      const double step = pair.y(1);
      P_(phi_ddot, phi_ddot) += step * step;
      P_(phi_dddot, phi_dddot) += step * step / (nominal_dt_s_ * nominal_dt_s_);
      linearise_accel();
      result.accel_surprise = true;
    }
  }
  if (m.accel_failed_checks) result.accel_rejected = true;
  GyroInnovation<state_size> gyro;
  if (m.gyro_count > 0) {
    // The gyro reads phi_dot at t − a_g: phi_dot − a_g·phi_ddot + ½·a_g²·phi_dddot (+ bias).
    gyro.H(phi_dot) = 1.0;
    gyro.H(phi_ddot) = -m.ages.gyro_s;
    gyro.H(phi_dddot) = 0.5 * m.ages.gyro_s * m.ages.gyro_s;
    gyro.H(gyro_bias) = 1.0;
    gyro.z = m.phi_dot_gyro;
    gyro.count = m.gyro_count;
    const timing::Kinematics k{x_(phi), x_(phi_dot), x_(phi_ddot), x_(phi_dddot), theta_};
    gyro.var = params_.gyro_noise_rad_s * params_.gyro_noise_rad_s / m.gyro_count + timing::gyro_shift_var(m.ages, k);
  }
  if (!gate_gyros(gyro, x_, P_, apply_accel ? pair.y(1) * nominal_dt_s_ : 0.0, gate2_, result)) return result;
  apply_corrections(x_, P_, theta_, theta_var_, pair, apply_accel, gyro, phi_dot, gate2_, nominal_dt_s_, excuse, result);
  return result;
}

}  // namespace cubed::estimator
