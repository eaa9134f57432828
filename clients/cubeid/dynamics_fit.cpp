#include "dynamics_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>

#include "offline/least_squares.hpp"

namespace cubed::cubeid {
namespace {

// σ of f(β) by the first-order propagation gradᵀ·Cov·grad.
double propagated(const Eigen::MatrixXd& cov, const Eigen::Vector4d& grad) {
  return std::sqrt(std::max(0.0, grad.dot(cov * grad)));
}

}  // namespace

DynamicsFit fit_dynamics(const std::vector<IdSample>& samples, const FitOptions& options) {
  std::vector<const IdSample*> rows;
  int64_t last_step_ns = INT64_MIN;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const IdSample& s = samples[i];
    if (i > 0 && std::fabs(s.torque_nm - samples[i - 1].torque_nm) > options.step_threshold_nm) last_step_ns = s.t_ns;
    const bool settled = last_step_ns == INT64_MIN || s.t_ns - last_step_ns >= options.settle_ns;
    const bool finite = std::isfinite(s.phi) && std::isfinite(s.phi_dot) && std::isfinite(s.phi_ddot) &&
                        std::isfinite(s.wheel_speed) && std::isfinite(s.torque_nm);
    if (finite && settled && s.usable && !s.brake && std::fabs(s.phi) <= options.max_phi_rad) rows.push_back(&s);
  }
  DynamicsFit fit;
  fit.rows_used = rows.size();
  fit.rows_excluded = samples.size() - rows.size();
  if (rows.size() < 20) {
    throw std::invalid_argument(fmt::format(
        "{} usable rows ({} on the floor, braked, invalid, without a fresh motor report or not finite): record the "
        "cube off the floor",
        rows.size(),
        fit.rows_excluded));
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd X(n, 4);
  Eigen::VectorXd y(n);
  double sum_sq = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const IdSample& s = *rows[static_cast<std::size_t>(i)];
    X(i, 0) = std::sin(s.phi);
    X(i, 1) = -s.phi_dot;
    X(i, 2) = s.wheel_speed;
    X(i, 3) = -s.torque_nm;
    y[i] = s.phi_ddot;
    sum_sq += s.phi_ddot * s.phi_ddot;
  }
  const offline::LeastSquaresFit ls = offline::fit_least_squares(
      X, y,
      "cubeid fit (a free fall identifies sin phi and phi_dot; torque steps identify the torque and the wheel speed)",
      {"sin phi (free fall)", "phi_dot (free fall)", "wheel_speed (torque steps)", "motor_torque_nm (torque steps)"});
  const Eigen::VectorXd& b = ls.coefficients;
  double r0 = 0, r1 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    r0 += ls.residuals[i] * ls.residuals[i];
    if (i > 0) r1 += ls.residuals[i] * ls.residuals[i - 1];
  }
  fit.residual_lag1_correlation = r0 > 0 ? std::clamp(r1 / r0, -0.99, 0.99) : 0.0;
  const double rho = std::max(0.0, fit.residual_lag1_correlation);  // never shrink the errors
  fit.standard_error_inflation = std::sqrt((1 + rho) / (1 - rho));
  const double k = fit.standard_error_inflation;
  const Eigen::MatrixXd cov = ls.covariance * (k * k);
  fit.a_rad_s2 = {b[0], k * ls.standard_errors[0]};
  fit.b_pivot_per_s = {b[1], k * ls.standard_errors[1]};
  fit.b_wheel_per_s = {b[2], k * ls.standard_errors[2]};
  fit.c_per_kg_m2 = {b[3], k * ls.standard_errors[3]};
  if (!(b[3] > 0)) {
    throw std::invalid_argument(fmt::format(
        "cubeid fit: the torque coefficient 1/J came out {:.4g} (expected > 0): the torque column's sign or unit "
        "is wrong, or the torque barely moved phi", b[3]));
  }
  const double c = b[3], g = options.g_mps2;
  fit.inertia_kg_m2 = {1 / c, propagated(cov, {0, 0, 0, -1 / (c * c)})};
  fit.mass_distance_kg_m = {b[0] / (c * g), propagated(cov, {1 / (c * g), 0, 0, -b[0] / (c * c * g)})};
  fit.pivot_friction_nm_s = {b[1] / c, propagated(cov, {0, 1 / c, 0, -b[1] / (c * c)})};
  fit.wheel_friction_nm_s = {b[2] / c, propagated(cov, {0, 0, 1 / c, -b[2] / (c * c)})};
  fit.residual_rms_rad_s2 = ls.residual_rms;
  fit.phi_ddot_rms_rad_s2 = std::sqrt(sum_sq / static_cast<double>(n));
  return fit;
}

}  // namespace cubed::cubeid
