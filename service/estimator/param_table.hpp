// Every estimator parameter a configuration file may set, declared once: its TOML section and
// key, its field in Params, its valid range and its unit as messages name it. The config loader
// (config/read_estimator.cpp) reads by this list and check() (params.cpp) verifies by it, so
// the two cannot disagree. What spans keys is here too, as one function each.
#pragma once

#include <cmath>
#include <cstdint>

#include "estimator/params.hpp"

namespace cubed::estimator {

struct Range {
  double lo;
  double hi;
  bool lo_open = false;  // (lo, ... instead of [lo, ...
};

// Calls visit(section, key, field, range, unit) for each parameter in the shipped file's order;
// field is a double& or a uint32_t& (const for a const Params). max_gap_s's lower bound is two
// of p.nominal_period_s (which is not a key: service.period_ms sets it), so set that first.
template <typename P, typename Visit>
void for_each_param(P& p, Visit&& visit) {
  visit("geometry", "r1_m", p.r1_m, Range{0, 1, true}, "metres");
  visit("geometry", "r2_m", p.r2_m, Range{0, 1, true}, "metres");
  visit("geometry", "g_mps2", p.g_mps2, Range{9.7, 9.9}, "m/s^2");
  visit("estimator", "max_gap_s", p.max_gap_s, Range{2 * p.nominal_period_s, 1}, "seconds (at least 2 periods)");
  visit("estimator", "accel_noise_mps2", p.accel_noise_mps2, Range{0, 1, true}, "m/s^2");
  visit("estimator", "gyro_noise_rad_s", p.gyro_noise_rad_s, Range{0, 1, true}, "rad/s");
  visit("estimator", "snap_psd_rad2_s9", p.snap_psd_rad2_s9, Range{0, 1e12, true}, "rad^2/s^9");
  visit("estimator", "gyro_bias_psd_rad2_s3", p.gyro_bias_psd_rad2_s3, Range{0, 1, true}, "rad^2/s^3");
  visit("estimator", "theta_psd_rad2_s", p.theta_psd_rad2_s, Range{0, 1, true}, "rad^2/s");
  visit("estimator", "initial_gyro_bias_sigma_rad_s", p.initial_gyro_bias_sigma_rad_s, Range{0, 1, true}, "rad/s");
  visit("estimator", "gravity_tolerance", p.gravity_tolerance, Range{0, 1, true}, "");
  visit("estimator", "innovation_gate_sigma", p.innovation_gate_sigma, Range{3, 100}, "standard deviations");
  visit("estimator", "gyro_scale_tolerance", p.gyro_scale_tolerance, Range{0, 0.5}, "");
  visit("estimator", "max_excused_samples", p.max_excused_samples, Range{0, 20}, "number of samples");
  visit("estimator", "max_bad_samples", p.max_bad_samples, Range{1, 1000}, "number of samples");
  visit("estimator", "warmup_samples", p.warmup_samples, Range{1, 10'000}, "number of samples");
  visit("estimator", "rewarmup_samples", p.rewarmup_samples, Range{1, 10'000}, "number of samples");
  visit("estimator", "max_phi_dot_sigma_rad_s", p.max_phi_dot_sigma_rad_s, Range{0, 10, true}, "rad/s");
  // [estimator.model]: the identified dynamics (cubeid writes this table; docs/calibration.md).
  visit("estimator.model", "inertia_kg_m2", p.model.inertia_kg_m2, Range{0, 1, true}, "kg m^2");
  visit("estimator.model", "mass_distance_kg_m", p.model.mass_distance_kg_m, Range{0, 5, true}, "kg m");
  visit("estimator.model", "pivot_friction_nm_s", p.model.pivot_friction_nm_s, Range{0, 0.1}, "N m s/rad");
  visit("estimator.model", "wheel_friction_nm_s", p.model.wheel_friction_nm_s, Range{0, 0.01}, "N m s/rad");
  visit("estimator.model", "disturbance_psd_rad2_s5", p.model.disturbance_psd_rad2_s5, Range{0, 1e6, true},
        "(rad/s^2)^2/s");
  visit("estimator.model", "max_torque_nm", p.model.max_torque_nm, Range{0, 50, true}, "N m");
  visit("estimator.model", "max_wheel_speed_rad_s", p.model.max_wheel_speed_rad_s, Range{0, 1e4, true}, "rad/s");
}

// The data-ready period the filters are built for (service.period_ms): (0, 0.1] s.
inline constexpr Range kNominalPeriodRange{0, 0.1, true};

// mu = r1/r2 = 1 makes G ≡ 0 (docs/physics.md §3): the geometry then measures nothing. Either
// sensor may be the inner one (two_accel_geometry.hpp's side(mu) takes the sign of 1 − mu).
inline constexpr double kMinRadiusDifferenceM = 1e-3;
[[nodiscard]] inline bool radii_apart(double r1_m, double r2_m) noexcept {
  return std::fabs(r1_m - r2_m) >= kMinRadiusDifferenceM;
}

}  // namespace cubed::estimator
