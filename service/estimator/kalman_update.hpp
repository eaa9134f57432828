// The measurement updates the fused and the model filter share: both carry phi, phi_dot and
// the gyro z bias in their state and see the same measurements (the accelerometer pair, the
// gyros), only their process models differ.
#pragma once

#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/LU>

#include "estimator/fused.hpp"
#include "estimator/sample_timing.hpp"

namespace cubed::estimator {

// Innovations of angles are taken the short way round: into [−π, π].
inline double wrap_pi(double angle) noexcept { return std::remainder(angle, 2.0 * std::numbers::pi); }

// Kalman update of (x, P) with an M-dimensional measurement: innovation y, its matrix H and
// innovation covariance S = H·P·Hᵀ + R, already computed (and gated) by the caller.
template <int N, int M>
void measurement_update(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& P,
                        const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                        const Eigen::Matrix<double, M, M>& S) noexcept {
  const Eigen::Matrix<double, N, M> K = P * H.transpose() * S.inverse();
  x += K * y;
  P = (Eigen::Matrix<double, N, N>::Identity() - K * H) * P;
}

// The accelerometer pair's innovation y = (phi_acc, phi_ddot_tan) − prediction, its matrix H and
// covariance S, and theta_acc's innovation with its variance. Each filter linearises its own
// prediction; the gate and the update are shared.
template <int N>
struct PairInnovation {
  Eigen::Matrix<double, 2, N> H = Eigen::Matrix<double, 2, N>::Zero();
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
  double theta_y = 0, theta_s = 1;

  // Only phi_acc and theta_acc are gated (FusedFilter::correct says why not phi_ddot_tan). NaN
  // fails too.
  bool passes(double gate2) const noexcept {
    return y(0) * y(0) <= gate2 * S(0, 0) && theta_y * theta_y <= gate2 * theta_s;
  }
};

// The mean of `count` gyros, z, measures H·x with variance var (gyro_update); count 0: none fresh.
template <int N>
struct GyroInnovation {
  Eigen::Matrix<double, 1, N> H = Eigen::Matrix<double, 1, N>::Zero();
  double z = 0, var = 0;
  int count = 0;
};

// The gyros' update. Their mean measures H·x: phi_dot + bias (= −omega_z), H also carrying the
// sample age's terms (sample_timing.hpp). A tap or an impact steps phi_dot within one sample,
// which neither filter's process model follows: its prior on phi_dot is far too confident and
// the gain too small (the fused filter took ~10 samples to catch up). When two gyros —
// cross-checked against each other by the Estimator, so this is motion, not a fault — agree on a
// rate outside the gate, the prior is widened by the innovation itself along a step of phi_dot
// at an unknown instant of the last period (phi moves by half the step times the period): the
// gain goes to ~1 and phi_dot follows the gyros at once, phi with it (on cube-sim's taps this
// halved the phi error that otherwise lingered for ~200 ms). The instant is unknown, uniform over
// the period, so phi also gets the variance (step·period)²/12 that no gyro resolves: the
// accelerometers then pull phi in within a few samples (without it, a filter sure of phi kept
// the 0.2° an impact left for seconds). Widening the acceleration here as well made phi_ddot
// overshoot by hundreds of rad/s² on taps and impacts; the fused filter widens it from the
// tangential acceleration instead (fused.cpp). A lone gyro is gated by the caller.
template <int N>
void gyro_update(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& P, const GyroInnovation<N>& gyro,
                 int phi_dot, double gate2, double dt_s) noexcept {
  const Eigen::Matrix<double, 1, N>& H = gyro.H;
  Eigen::Matrix<double, 1, 1> y{gyro.z - (H * x)(0, 0)};
  Eigen::Matrix<double, 1, 1> s{(H * P * H.transpose())(0, 0) + gyro.var};
  if (gyro.count >= 2 && y(0) * y(0) > gate2 * s(0)) {
    // A step of phi_dot at an unknown instant of the last period (on average its middle) also
    // moved phi by half of it times the period.
    Eigen::Matrix<double, N, 1> u = Eigen::Matrix<double, N, 1>::Zero();
    u(phi_dot) = 1.0;
    u(0) = 0.5 * dt_s;
    P += y(0) * y(0) * u * u.transpose();
    P(0, 0) += y(0) * y(0) * dt_s * dt_s / 12.0;
    s(0) = (H * P * H.transpose())(0, 0) + gyro.var;
  }
  measurement_update(x, P, H, y, s);
}

// The accelerometer pair's noise (fused::accel_noise) plus what the dies' sample ages add to it
// (sample_timing.hpp accel_shift).
inline Eigen::Matrix2d pair_noise(const Params& p, double phi, double theta, const timing::AccelShift& shift) noexcept {
  Eigen::Matrix2d R = fused::accel_noise(p, phi, theta);
  R(0, 0) += shift.var[0];
  R(1, 1) += shift.var[1];
  R(0, 1) += shift.var[2];
  R(1, 0) += shift.var[2];
  return R;
}

// The gyros' gate, on their innovation against the prior (x, P). Two gyros are cross-checked by
// the Estimator, so outside the gate they report motion the prediction did not foresee (a
// surprise, not a fault). A lone one (the other not fresh) is gated here, allowing the change of
// rate the accelerometers report beyond the prediction over one period (`unmodelled`; 0 without
// an applied pair). False: the lone gyro is rejected and nothing is applied. NaN fails. No gyro
// fresh: true, nothing to gate.
template <int N>
bool gate_gyros(const GyroInnovation<N>& gyro, const Eigen::Matrix<double, N, 1>& x,
                const Eigen::Matrix<double, N, N>& P, double unmodelled, double gate2, CorrectResult& result) noexcept {
  if (gyro.count == 0) return true;
  const double y = gyro.z - (gyro.H * x)(0, 0);
  const double s = (gyro.H * P * gyro.H.transpose())(0, 0) + gyro.var;
  if (gyro.count == 1) {
    result.gyro_rejected = !(y * y <= gate2 * s + unmodelled * unmodelled);
    return !result.gyro_rejected;
  }
  result.gyro_surprise = !(y * y <= gate2 * s);
  return true;
}

// A rejected accelerometer pair: the two gyros are still applied when they agree (a filter left
// to predict alone runs off within a few samples of an impact), and they excuse the pair as
// `excuse` allows. False when fewer than two gyros are left: nothing to apply.
inline bool excuse_rejected_pair(int gyro_count, Excuse excuse, CorrectResult& result) noexcept {
  result.excused = gyro_count >= 2 && (excuse == Excuse::continuing || (excuse == Excuse::on_surprise && result.gyro_surprise));
  return gyro_count >= 2;
}

// Theta's scalar update (a random walk that theta_acc measures): innovation y, its variance s.
inline void theta_update(double& theta, double& theta_var, double y, double s) noexcept {
  const double k = theta_var / s;
  theta += k * y;
  theta_var *= 1.0 - k;
}

// How both filters end correct(), once the gyros have passed their gate: a rejected pair is
// excused or ends the update with nothing applied; otherwise the pair (when apply_pair) and then
// the gyros are applied. The pair and the gyros have independent noise, so sequential updates
// equal the joint one; the gyros come last, from the state the pair left (gyro_update: taps).
// State index 0 is phi in both filters.
template <int N>
void apply_corrections(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& P, double& theta,
                       double& theta_var, const PairInnovation<N>& pair, bool apply_pair,
                       const GyroInnovation<N>& gyro, int phi_dot, double gate2, double dt_s, Excuse excuse,
                       CorrectResult& result) noexcept {
  if (result.accel_rejected) {
    apply_pair = false;
    if (!excuse_rejected_pair(gyro.count, excuse, result)) return;
  }
  if (apply_pair) {
    measurement_update(x, P, pair.H, pair.y, pair.S);
    theta_update(theta, theta_var, pair.theta_y, pair.theta_s);
  }
  if (gyro.count > 0) gyro_update(x, P, gyro, phi_dot, gate2, dt_s);
  P = 0.5 * (P + P.transpose());  // keep it symmetric against rounding
  x(0) = wrap_pi(x(0));
}

}  // namespace cubed::estimator
