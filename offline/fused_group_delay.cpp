#include "offline/fused_group_delay.hpp"

#include <array>
#include <cmath>
#include <complex>
#include <numbers>

#include <Eigen/Dense>

#include "estimator/fused.hpp"

namespace cubed::estimator {

namespace {

using Complex = std::complex<double>;
using Matrix34 = Eigen::Matrix<double, 3, fused::state_size>;
using Matrix43 = Eigen::Matrix<double, fused::state_size, 3>;
using VectorC = Eigen::Matrix<std::complex<double>, fused::state_size, 1>;
using MatrixC = Eigen::Matrix<std::complex<double>, fused::state_size, fused::state_size>;

struct SteadyState {
  fused::Covariance A;  // (I − KH)F
  Matrix43 K;
  Matrix34 H;
  double theta_gain;
};

SteadyState steady_state(const Params& p) {
  const double dt = p.nominal_period_s;
  const fused::Covariance F = fused::transition(dt);
  const fused::Covariance Q = fused::process_noise(p, dt);
  Matrix34 H = Matrix34::Zero();
  H(0, fused::phi) = 1;
  H(1, fused::phi_ddot) = 1;
  H(2, fused::phi_dot) = 1;
  H(2, fused::gyro_bias) = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.topLeftCorner<2, 2>() = fused::accel_noise(p, 0.0, 0.0);
  R(2, 2) = p.gyro_noise_rad_s * p.gyro_noise_rad_s / 2.0;

  fused::Covariance P = fused::Covariance::Identity();
  Matrix43 K = Matrix43::Zero();
  // The bias random walk is slow to settle: iterate until the gain stops moving.
  for (int i = 0; i < 2'000'000; ++i) {
    const fused::Covariance prior = F * P * F.transpose() + Q;
    const Matrix43 next = prior * H.transpose() * (H * prior * H.transpose() + R).inverse();
    P = (fused::Covariance::Identity() - next * H) * prior;
    const double change = (next - K).cwiseAbs().maxCoeff();
    K = next;
    if (i > 1000 && change < 1e-13) break;
  }

  // theta: scalar random walk, steady state of v⁻ = v + q, k = v⁻/(v⁻ + r), v = (1 − k)v⁻.
  const double q = p.theta_psd_rad2_s * dt, r = fused::theta_noise(p);
  const double prior = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
  return {(fused::Covariance::Identity() - K * H) * F, K, H, prior / (prior + r)};
}

// H_i(ω) for phi, phi_dot, phi_ddot (true motion phi = e^{jωt}) and theta.
std::array<Complex, 4> transfer(const SteadyState& ss, double omega, double dt) {
  const Complex z = std::exp(Complex(0, omega * dt));
  VectorC truth;
  truth << 1.0, Complex(0, omega), -omega * omega, Complex(0, -omega * omega * omega), 0.0;
  const MatrixC M = z * MatrixC::Identity() - ss.A.cast<Complex>();
  const VectorC X = M.inverse() * (z * (ss.K * ss.H).cast<Complex>() * truth);
  const double k = ss.theta_gain;
  return {X(0) / truth(0), X(1) / truth(1), X(2) / truth(2), k * z / (z - (1.0 - k))};
}

}  // namespace

FusedResponse fused_response(const Params& params, double frequency_hz) {
  const SteadyState ss = steady_state(params);
  const double dt = params.nominal_period_s;
  const double omega = 2.0 * std::numbers::pi * frequency_hz;
  const double delta = 1e-3 * omega;
  const auto h = transfer(ss, omega, dt);
  const auto lo = transfer(ss, omega - delta, dt);
  const auto hi = transfer(ss, omega + delta, dt);
  Response r[4];
  for (int i = 0; i < 4; ++i) {
    r[i].gain = std::abs(h[i]);
    r[i].phase_delay_s = -std::arg(h[i]) / omega;
    r[i].group_delay_s = -std::arg(hi[i] / lo[i]) / (2.0 * delta);
  }
  return {r[0], r[1], r[2], r[3]};
}

}  // namespace cubed::estimator
