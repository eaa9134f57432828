// System identification of the cube's body equation by linear least squares (docs/physics.md §5).
//
// The commissioning report writes (Θ_K + m_w l²)·φ̈ = (m_K l_K + m_w l)·g·sin φ − C_K·φ̇_w − T_M.
// The plant the simulator integrates (sim/plant.hpp, Lagrange with ψ the wheel angle
// relative to the body; Gajamohan et al., "The Cubli", IROS 2012, eq. 1) is, off the floor and
// brake off,
//   J·φ̈ = m l·g·sin φ − C_b·φ̇ − T_M + C_w·ψ̇,     J = Θ_K + m_w l²,  m l = m_K l_K + m_w l
// The wheel-bearing friction −C_w·ψ̇ acts on the wheel, so its reaction on the body is +C_w·ψ̇:
// the opposite of the report's −C_K·φ̇_w. A friction coefficient must be ≥ 0 (it dissipates), so
// fitting the report's form would return a negative C_K. The pivot's own friction C_b·φ̇ (body
// against floor), which the report leaves out, is the one that does enter with a minus sign.
// Fitted in regression form, one row per sample:
//   φ̈ = a·sin φ − b_pivot·φ̇ + b_wheel·ψ̇ − c·T_M
//   a = m l·g/J,  b_pivot = C_b/J,  b_wheel = C_w/J,  c = 1/J
// and mapped back: J = 1/c, m l = a/(c·g), C_b = b_pivot/c, C_w = b_wheel/c, each with its
// standard error from the residual covariance (first-order propagation through the map).
// Rows on or near the floor (|φ| > max_phi), with the brake engaged, or not usable (an invalid
// estimate or a stale motor report) are left out: the floor spring and the brake are not in the
// model. So are the rows for `settle` after a torque step:
// an estimated φ̈ (the fused filter's white-snap model) takes ~50–100 ms to follow a step, and
// in that window its error is correlated with the torque regressor, which biases 1/J low (the
// cubeid test measures it: J +1.1 % with no settling, +0.1 % with 80 ms).
// Standard errors: an estimator's φ̈ error is not white (the filter smooths it), so the plain
// least-squares errors would be too small. They are inflated by the AR(1) factor
// √((1 + ρ)/(1 − ρ)), ρ the lag-1 autocorrelation of the residuals in time order (an effective
// sample size n·(1 − ρ)/(1 + ρ)); for white residuals (ρ ≈ 0) this changes nothing.
// Offline only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "id_log.hpp"

namespace cubed::cubeid {

struct Estimate {
  double value = 0;
  double standard_error = 0;
};

struct DynamicsFit {
  // Regression coefficients.
  Estimate a_rad_s2;          // m l·g/J, 1/s²
  Estimate b_pivot_per_s;     // C_b/J
  Estimate b_wheel_per_s;     // C_w/J
  Estimate c_per_kg_m2;       // 1/J
  // Physical parameters.
  Estimate inertia_kg_m2;         // J = Θ_K + m_w l²
  Estimate mass_distance_kg_m;    // m l = m_K l_K + m_w l
  Estimate pivot_friction_nm_s;   // C_b
  Estimate wheel_friction_nm_s;   // C_w (the report's C_K is −C_w, docs/physics.md §5)
  double residual_rms_rad_s2 = 0;
  double residual_lag1_correlation = 0;  // ρ
  double standard_error_inflation = 1;   // √((1 + ρ)/(1 − ρ)), applied to every standard error
  double phi_ddot_rms_rad_s2 = 0;  // of the data, to judge the residual against
  std::size_t rows_used = 0, rows_excluded = 0;
};

struct FitOptions {
  double g_mps2 = 9.80665;
  double max_phi_rad = 0.6981317007977318;  // 40°: clear of the floor at 45°
  int64_t settle_ns = 0;                     // rows left out after a torque step
  double step_threshold_nm = 0.02;           // |ΔT_M| between rows that counts as a step
};

// Throws std::invalid_argument when too few rows remain or the data cannot separate the
// coefficients (e.g. no torque was ever applied: say which experiment is missing).
DynamicsFit fit_dynamics(const std::vector<IdSample>& samples, const FitOptions& options);

}  // namespace cubed::cubeid
