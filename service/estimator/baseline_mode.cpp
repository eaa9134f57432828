#include "estimator/baseline_mode.hpp"

#include <algorithm>
#include <cmath>

#include "estimator/two_accel_geometry.hpp"

namespace cubed::estimator {

BaselineMode::BaselineMode(const Params& params) noexcept
    : r2_m_(params.r2_m), g_mps2_(params.g_mps2), mu_(geometry::mu(params.r1_m, params.r2_m)) {}

BaselineMode::Result BaselineMode::peek(const Vec3& f1, const Vec3& f2, double phi_dot_gyro) const noexcept {
  const Vec3 G = geometry::gravity_difference(f1, f2, mu_);
  const double phi = -std::atan(G[0] / G[1]);                                         // eq. 6
  const double theta = std::asin(std::clamp(G[2] / ((1.0 - mu_) * g_mps2_), -1.0, 1.0));
  const double phi_ddot = (f2[0] + g_mps2_ * std::sin(phi) * std::cos(theta)) / r2_m_;  // eq. 8
  return {phi, phi_dot_gyro, phi_ddot, theta};
}

BaselineMode::Result BaselineMode::update(const Vec3& f1, const Vec3& f2, double phi_dot_gyro) noexcept {
  return push(peek(f1, f2, phi_dot_gyro));
}

BaselineMode::Result BaselineMode::push(const Result& r) noexcept {
  return {phi_.push(r.phi), phi_dot_.push(r.phi_dot), phi_ddot_.push(r.phi_ddot), theta_.push(r.theta)};
}

void BaselineMode::reset() noexcept {
  phi_.reset();
  phi_dot_.reset();
  phi_ddot_.reset();
  theta_.reset();
}

}  // namespace cubed::estimator
