// The measurement updates the fused and the model filter share: both carry phi, phi_dot and
// the gyro z bias in their state and see the same measurements (the accelerometer pair, the
// gyros), only their process models differ.
#pragma once

#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/LU>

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

// The mean of gyro_count gyros measures H·x: phi_dot + bias (= −omega_z), H also carrying the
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
void gyro_update(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& P, const Eigen::Matrix<double, 1, N>& H,
                 int phi_dot, double phi_dot_gyro, int gyro_count, double gyro_var, double gate2, double dt_s) noexcept {
  Eigen::Matrix<double, 1, 1> y{phi_dot_gyro - (H * x)(0, 0)};
  Eigen::Matrix<double, 1, 1> s{(H * P * H.transpose())(0, 0) + gyro_var};
  if (gyro_count >= 2 && y(0) * y(0) > gate2 * s(0)) {
    // A step of phi_dot at an unknown instant of the last period (on average its middle) also
    // moved phi by half of it times the period.
    Eigen::Matrix<double, N, 1> u = Eigen::Matrix<double, N, 1>::Zero();
    u(phi_dot) = 1.0;
    u(0) = 0.5 * dt_s;
    P += y(0) * y(0) * u * u.transpose();
    P(0, 0) += y(0) * y(0) * dt_s * dt_s / 12.0;
    s(0) = (H * P * H.transpose())(0, 0) + gyro_var;
  }
  measurement_update(x, P, H, y, s);
}

}  // namespace cubed::estimator
