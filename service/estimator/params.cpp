#include "estimator/params.hpp"

#include <cmath>

#include <sstream>

namespace cubed::estimator {

namespace {

// "estimator.<key>: expected <range>, got <value>" when value is outside [lo, hi] or NaN.
std::string range(const char* key, double value, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return {};
  std::ostringstream message;
  message << "estimator." << key << ": expected " << (lo_open ? "(" : "[") << lo << ", " << hi
          << "], got " << value;
  return message.str();
}

}  // namespace

std::string check(const Params& p) {
  const std::string errors[] = {
      range("r1_m", p.r1_m, 0, 1, true),
      range("r2_m", p.r2_m, 0, 1, true),
      range("g_mps2", p.g_mps2, 9.7, 9.9),
      range("nominal_period_s", p.nominal_period_s, 0, 0.1, true),
      range("max_gap_s", p.max_gap_s, 2 * p.nominal_period_s, 1),
      range("accel_noise_mps2", p.accel_noise_mps2, 0, 1, true),
      range("gyro_noise_rad_s", p.gyro_noise_rad_s, 0, 1, true),
      range("snap_psd_rad2_s9", p.snap_psd_rad2_s9, 0, 1e12, true),
      range("gyro_bias_psd_rad2_s3", p.gyro_bias_psd_rad2_s3, 0, 1, true),
      range("theta_psd_rad2_s", p.theta_psd_rad2_s, 0, 1, true),
      range("initial_gyro_bias_sigma_rad_s", p.initial_gyro_bias_sigma_rad_s, 0, 1, true),
      range("gravity_tolerance", p.gravity_tolerance, 0, 1, true),
      range("innovation_gate_sigma", p.innovation_gate_sigma, 3, 100),
      range("gyro_scale_tolerance", p.gyro_scale_tolerance, 0, 0.5),
      range("max_excused_samples", p.max_excused_samples, 0, 20),
      range("max_bad_samples", p.max_bad_samples, 1, 1000),
      range("warmup_samples", p.warmup_samples, 1, 10000),
      range("rewarmup_samples", p.rewarmup_samples, 1, 10000),
      range("max_phi_dot_sigma_rad_s", p.max_phi_dot_sigma_rad_s, 0, 10, true),
  };
  for (const std::string& e : errors) {
    if (!e.empty()) return e;
  }
  // mu = r1/r2 = 1 makes G ≡ 0 (docs/physics.md §3): the geometry then measures nothing.
  if (std::fabs(p.r1_m - p.r2_m) < 1e-3) {
    std::ostringstream message;
    message << "estimator.r1_m, estimator.r2_m: expected radii at least 1 mm apart, got "
            << p.r1_m << " and " << p.r2_m;
    return message.str();
  }
  return {};
}

}  // namespace cubed::estimator
