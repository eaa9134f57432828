// The two-accelerometer equations in one place (docs/physics.md §2, §3), in the team's
// physically consistent convention (docs/physics.md §1, §2; the report's signs are not): cube
// frame x tangential the way phi grows, y radially outward, z = x × y. Specific force at radius r:
//   f_x = r·phi_ddot − g·sin(phi)·cos(theta)
//   f_y = g·cos(phi)·cos(theta) − r·phi_dot² − r·theta_dot²
//   f_z = g·sin(theta) + r·theta_ddot
// With mu = r1/r2, G = f1 − mu·f2 = (1 − mu)·g·(−sin phi cos theta, cos phi cos theta, sin theta):
// every dynamic term cancels (docs/physics.md §3).
#pragma once

#include <cmath>

#include "estimator/types.hpp"

namespace cubed::estimator::geometry {

constexpr double mu(double r1_m, double r2_m) noexcept { return r1_m / r2_m; }

// G = f1 − mu·f2 (docs/physics.md §3).
inline Vec3 gravity_difference(const Vec3& f1, const Vec3& f2, double mu) noexcept {
  return {f1[0] - mu * f2[0], f1[1] - mu * f2[1], f1[2] - mu * f2[2]};
}

// s = sign(1 − mu) undoes the factor (1 − mu) without dividing by it, so the forms below hold
// for a sensor 1 farther out than sensor 2 as well.
inline double side(double mu) noexcept { return mu < 1.0 ? 1.0 : -1.0; }

// phi = atan2(−s·G_x, s·G_y): the report's eq. 6 (−atan(G_x/G_y), docs/physics.md §3) over the
// full circle, finite where G_y → 0 (phi → ±90°) and free of the division.
inline double phi_from_g(const Vec3& G, double mu) noexcept {
  const double s = side(mu);
  return std::atan2(-s * G[0], s * G[1]);
}

// theta = atan2(s·G_z, |G_xy|): uses all three axes, unlike the report's z-only estimate
// (docs/physics.md §8).
inline double theta_from_g(const Vec3& G, double mu) noexcept {
  return std::atan2(side(mu) * G[2], std::hypot(G[0], G[1]));
}

// |G| / (|1 − mu|·g): 1 for any motion (docs/physics.md §3).
inline double gravity_ratio(const Vec3& G, double mu, double g_mps2) noexcept {
  return std::sqrt(G[0] * G[0] + G[1] * G[1] + G[2] * G[2]) / (std::fabs(1.0 - mu) * g_mps2);
}

// False for NaN as well.
inline bool gravity_plausible(double ratio, double tolerance) noexcept {
  return std::fabs(ratio - 1.0) <= tolerance;
}

// f1_x − f2_x = (r1 − r2)·phi_ddot exactly: gravity cancels (docs/physics.md §3).
inline double phi_ddot_tangential(double f1_x, double f2_x, double r1_m, double r2_m) noexcept {
  return (f1_x - f2_x) / (r1_m - r2_m);
}

// f1_y − f2_y = (r2 − r1)·phi_dot² (theta_dot ≈ 0): gravity cancels, the centripetal term is
// what remains. With phi_dot from the gyro this checks the radial axes, which G barely sees
// near upright (a corrupt f_y moves |G| by only mu·Δ for sensor 2).
inline double radial_difference(double phi_dot, double r1_m, double r2_m) noexcept {
  return (r2_m - r1_m) * phi_dot * phi_dot;
}

}  // namespace cubed::estimator::geometry
