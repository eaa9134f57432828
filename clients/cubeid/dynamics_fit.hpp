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
// In regression form
//   φ̈ = a·sin φ − b_pivot·φ̇ + b_wheel·ψ̇ − c·T_M
//   a = m l·g/J,  b_pivot = C_b/J,  b_wheel = C_w/J,  c = 1/J
// and mapped back: J = 1/c, m l = a/(c·g), C_b = b_pivot/c, C_w = b_wheel/c.
// It is fitted integrated over short windows, one row per window, not sample by sample:
//   φ̇(t₁) − φ̇(t₀) = a·∫sin φ dt − b_pivot·(φ(t₁) − φ(t₀)) + b_wheel·∫ψ̇ dt − c·∫T_M dt
// φ̇ comes from the gyros with little lag; an estimated φ̈ lags every change of the torque by
// ~50–100 ms (the fused filter's white-snap model), and in closed loop the balancer's torque
// changes all the time, in answer to the estimate's own errors: fitted sample by sample on φ̈,
// J came out 6.5–11 % high on the simulated cube (docs/calibration.md §2, "What to expect").
// ∫T_M is exact (the torque is held over each interval), sin φ and ψ̇ are integrated by the
// trapezoid rule. Windows of `window_ns` tile each run of consecutive usable samples.
// Samples on or near the floor (|φ| > max_phi), with the brake engaged, or not usable (an
// invalid estimate or a stale motor report) end a run: the floor spring and the brake are not
// in the model.
// Standard errors: by a block jackknife over 10 consecutive blocks of windows (Efron & Tibshirani,
// "An Introduction to the Bootstrap", §11.5), so that errors correlated across windows or
// slowly varying over the recording count; the least-squares ones alone came out about half as
// large, and left the simulator's truth up to 4 of them away (docs/calibration.md §2).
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
  double residual_rms_rad_s = 0;         // of the windows' φ̇ change
  double delta_phi_dot_rms_rad_s = 0;     // the windows' φ̇ change, to judge the residual against
  double residual_lag1_correlation = 0;   // between consecutive windows
  std::size_t windows = 0, samples_used = 0, samples_excluded = 0;
};

struct FitOptions {
  double g_mps2 = 9.80665;
  double max_phi_rad = 0.6981317007977318;  // 40°: clear of the floor at 45°
  int64_t window_ns = 100'000'000;           // length of one integration window
};

// Throws std::invalid_argument when fewer than kMinWindows windows remain or the data cannot
// separate the coefficients (e.g. no torque was ever applied: say which experiment is missing).
inline constexpr std::size_t kMinWindows = 40;
DynamicsFit fit_dynamics(const std::vector<IdSample>& samples, const FitOptions& options);

}  // namespace cubed::cubeid
