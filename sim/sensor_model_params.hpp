// Parameters of the two simulated LSM9DS0 chips: mounting, per-chip errors, noise and clocks.
// Field names (snake_case, unit suffix) are the TOML keys of the [sim.sensors] table; per-chip
// fields live in [sim.sensors.chip1] / [sim.sensors.chip2] (sim/sim_config.cpp).
#pragma once

#include <array>
#include <cstdint>

#include "config/number_range.hpp"

namespace cubed::sim {

struct ChipModelParams {
  // r_i: pivot to the chip along the radial line (docs/physics.md §1). m, (0, 0.5].
  // Defaults r1_m / r2_m of estimator::Params (0.05, 0.12): one source for the geometry.
  double radius_m = 0.05;
  // Chip axis = sign · cube-frame axis, for both dies. {−1, −1, +1} on the commissioning
  // report's chips (x and y read inverted, docs/physics.md §1: a 180° rotation about z).
  std::array<int, 3> axis_sign = {-1, -1, 1};
  // Constant accelerometer offset per axis (cube frame, added before the sign). mg, |·| ≤ 200.
  std::array<double, 3> accel_offset_mg = {0, 0, 0};
  // Accelerometer gain error per axis: reading = f·(1 + gain_error). fraction, |·| ≤ 0.2.
  // The commissioning report found the datasheet sensitivity wrong by several %
  // (docs/physics.md §7).
  std::array<double, 3> accel_gain_error = {0, 0, 0};
  // Gyro zero-rate offset per axis (cube frame). dps, |·| ≤ 30 (datasheet ZRL ±10 dps at
  // ±245 dps; the commissioning report measured raw 55 ≈ 0.48 °/s on z, docs/physics.md §7).
  std::array<double, 3> gyro_zero_rate_dps = {0, 0, 0};
  // Gyro gain error per axis. fraction, |·| ≤ 0.2.
  std::array<double, 3> gyro_gain_error = {0, 0, 0};
};

struct SensorModelParams {
  std::array<ChipModelParams, 2> chips = default_chips();
  // White noise per axis and conversion, rms at the default bandwidth (≈ ODR/2). mg, [0, 50],
  // default 2.0. The LSM9DS0 datasheet gives no accelerometer noise density; ST's
  // accelerometers of the same generation give ~150 µg/√Hz, and 150 µg·√(100 Hz·π/2) ≈ 1.9 mg
  // over BW ≈ ODR/2 (within the 1–3 mg such MEMS accelerometers show at this bandwidth).
  double accel_noise_mg_rms = 2.0;
  // dps, [0, 10], default 0.2. The LSM9DS0 datasheet's rate noise density is 0.03 dps/√Hz;
  // over the 100 Hz bandwidth the service configures (CTRL_REG1_G BW = 11 at 380 Hz ODR) that
  // is 0.03·√100 ≈ 0.3 dps. The default is the figure for the ~45 Hz of the 190 Hz setting
  // the project started with, kept so that recorded results stay comparable.
  double gyro_noise_dps_rms = 0.2;
  // Turn-on bias drawn once per run per axis on top of the constant offsets (seeded). mg, dps.
  double accel_bias_sigma_mg = 5.0;
  double gyro_bias_sigma_dps = 0.1;
  // Each die's oscillator frequency error is drawn uniformly from ±clock_error_max, and its
  // start phase uniformly in one period; sensor 1's accelerometer is exempt (its DRDY is the
  // loop's edge). fraction, [0, 0.05], default 0.003 ("a few 0.1 %").
  double clock_error_max = 0.003;
  // The start phase of every free-running die, as a fraction of its period; −1 = drawn as above.
  // With clock_error_max = 0 a fixed phase stays put: near 1 every die's newest conversion is
  // almost one period old at the read (the worst case for the estimator's timing). −1 or
  // [0, 0.999] (valid_clock_phase).
  double clock_phase = -1.0;
  // Full-scale sensitivities (LSM9DS0 datasheet, table 3, ±2 g and ±245 dps; docs/physics.md §6).
  double accel_sensitivity_mg_per_lsb = 0.061;
  double gyro_sensitivity_mdps_per_lsb = 8.75;
  // g used to express specific force in mg (the datasheet's g). m/s², default 9.80665.
  double standard_gravity_m_s2 = 9.80665;
  // Seed of every random draw (noise, biases, clock errors and phases).
  uint64_t seed = 1;

  static std::array<ChipModelParams, 2> default_chips();
  // No noise, no offsets/gain errors/biases, no clock errors or phases (all clocks start at
  // t = 0 at their nominal ODR). The axis signs stay: they are the mounting, not an error.
  static SensorModelParams ideal();
};

// Every number key of [sim.sensors.chip1|chip2] and of [sim.sensors], declared once:
// visit(key, field, range, unit), field a double& or a std::array<double, 3>& (each element in
// range). The loader (sim_config.cpp) reads by these lists and validate() checks by them; the
// axis signs (±1), clock_phase (valid_clock_phase), the seed and r1 < r2 are the rest.
template <typename C, typename Visit>
void for_each_chip_param(C& c, Visit&& visit) {
  using R = config::NumberRange;
  visit("radius_m", c.radius_m, R{1e-4, 0.5}, "metres");
  visit("accel_offset_mg", c.accel_offset_mg, R{-200, 200}, "mg");
  visit("accel_gain_error", c.accel_gain_error, R{-0.2, 0.2}, "");
  visit("gyro_zero_rate_dps", c.gyro_zero_rate_dps, R{-30, 30}, "dps");
  visit("gyro_gain_error", c.gyro_gain_error, R{-0.2, 0.2}, "");
}
template <typename P, typename Visit>
void for_each_sensor_param(P& p, Visit&& visit) {
  using R = config::NumberRange;
  visit("accel_noise_mg_rms", p.accel_noise_mg_rms, R{0, 50}, "mg rms");
  visit("gyro_noise_dps_rms", p.gyro_noise_dps_rms, R{0, 10}, "dps rms");
  visit("accel_bias_sigma_mg", p.accel_bias_sigma_mg, R{0, 200}, "mg");
  visit("gyro_bias_sigma_dps", p.gyro_bias_sigma_dps, R{0, 30}, "dps");
  visit("clock_error_max", p.clock_error_max, R{0, 0.05}, "");
  visit("accel_sensitivity_mg_per_lsb", p.accel_sensitivity_mg_per_lsb, R{1e-3, 10}, "mg/LSB");
  visit("gyro_sensitivity_mdps_per_lsb", p.gyro_sensitivity_mdps_per_lsb, R{1e-2, 100}, "mdps/LSB");
  visit("standard_gravity_m_s2", p.standard_gravity_m_s2, R{1, 20}, "m/s^2");
}
inline constexpr config::NumberRange kClockPhaseRange{0, 0.999};
[[nodiscard]] inline bool valid_clock_phase(double phase) noexcept {
  return phase == -1.0 || kClockPhaseRange.contains(phase);
}

// Throws std::invalid_argument naming the key (e.g. "sim.sensors.chip2.radius_m") and the range.
void validate(const SensorModelParams& params);

}  // namespace cubed::sim
