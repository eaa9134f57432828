// Test-side models of the cube's motion and of what the two IMUs read, written from the
// physics independently of the estimator's formulas where a test needs that (rigid_body_*).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator::test {

struct Motion {
  double phi = 0, phi_dot = 0, phi_ddot = 0, theta = 0;
};

// Team convention (estimator/two_accel_geometry.hpp), theta constant.
inline Vec3 specific_force(const Motion& m, double r_m, double g) {
  return {r_m * m.phi_ddot - g * std::sin(m.phi) * std::cos(m.theta),
          g * std::cos(m.phi) * std::cos(m.theta) - r_m * m.phi_dot * m.phi_dot,
          g * std::sin(m.theta)};
}

// Gyro in the cube frame: right-handed, omega_z = −phi_dot (docs/physics.md §4).
inline Vec3 angular_rate(const Motion& m) { return {0.0, 0.0, -m.phi_dot}; }

struct Noise {
  double accel_mps2 = 0, gyro_rad_s = 0;
};

// Both sensors as the driver hands them over, fresh and ok. chip_sign maps cube → chip axes
// (the report's chips: {-1, -1, 1}, docs/physics.md §1); noise is white Gaussian per axis.
class SyntheticImus {
 public:
  SyntheticImus(const Params& p, Noise noise, Vec3 chip_sign = {1, 1, 1}, uint64_t seed = 1)
      : p_(p), noise_(noise), chip_sign_(chip_sign), rng_(seed) {}

  Input read(const Motion& m, int64_t edge_time_ns) {
    Input in;
    in.edge_time_ns = edge_time_ns;
    const double r[2] = {p_.r1_m, p_.r2_m};
    for (std::size_t s = 0; s < 2; ++s) {
      const Vec3 f = specific_force(m, r[s], p_.g_mps2);
      const Vec3 w = angular_rate(m);
      SensorInput& si = in.sensor[s];
      for (std::size_t i = 0; i < 3; ++i) {
        si.accel_mps2[i] = chip_sign_[i] * (f[i] + noise_.accel_mps2 * normal_(rng_));
        si.gyro_rad_s[i] = chip_sign_[i] * (w[i] + noise_.gyro_rad_s * normal_(rng_));
      }
      si.accel_fresh = si.gyro_fresh = si.ok = true;
      si.saturated = false;
    }
    return in;
  }

 private:
  Params p_;
  Noise noise_;
  Vec3 chip_sign_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// A balancing-like motion: a few sines between 0.7 and 5 Hz, about 1° in all, phi_ddot up to a
// few rad/s² (what a controller holding the cube on its edge produces).
class BalancingMotion {
 public:
  explicit BalancingMotion(double theta = 0.01) : theta_(theta) {}
  Motion at(double t) const {
    Motion m;
    m.theta = theta_;
    for (const auto& [amplitude, hz, phase] : components_) {
      const double w = 2.0 * std::numbers::pi * hz;
      m.phi += amplitude * std::sin(w * t + phase);
      m.phi_dot += amplitude * w * std::cos(w * t + phase);
      m.phi_ddot -= amplitude * w * w * std::sin(w * t + phase);
    }
    return m;
  }

 private:
  double theta_;
  static constexpr double deg = std::numbers::pi / 180.0;
  static constexpr std::array<std::array<double, 3>, 3> components_{{
      {1.0 * deg, 0.7, 0.0}, {0.3 * deg, 2.3, 1.0}, {0.05 * deg, 5.0, 2.0}}};
};

inline constexpr int64_t period_ns = 5'000'000;
inline constexpr double deg = std::numbers::pi / 180.0;

}  // namespace cubed::estimator::test
