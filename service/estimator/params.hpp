// Everything about the estimator that a configuration file may set. Field names are the TOML
// keys (sections [geometry], [estimator], [estimator.model]); units are in the names. The valid
// ranges the comments give are declared once, in param_table.hpp. These defaults are the single
// source for the cube's geometry: the simulator uses the same numbers.
#pragma once

#include <cstdint>

namespace cubed::estimator {

enum class Mode : uint8_t {
  fused,     // Kalman filter fusing G, the gyro and the tangential difference (fused.hpp)
  baseline,  // the commissioning report's own formulas with n = 5 moving averages (baseline_mode.hpp)
  model,     // an EKF on the identified body dynamics; needs wheel speed and torque (model_mode.hpp)
};

// [estimator.model]: the body equation cubeid identifies (docs/physics.md §5, sim/plant.hpp),
//   J·φ̈ = m l·g·sin φ − C_b·φ̇ − T_M + C_w·ψ̇
// Defaults: the simulated plant's (sim/plant_params.hpp: J = 0.012 + 0.2·0.106²,
// m l = 1.3·0.106 + 0.2·0.106). Used only by Mode::model.
struct ModelParams {
  double inertia_kg_m2 = 0.0142472;     // J = Θ_K + m_w l², kg m², (0, 1]
  double mass_distance_kg_m = 0.159;    // m l = m_K l_K + m_w l, kg m, (0, 5]
  double pivot_friction_nm_s = 1e-3;    // C_b, N m s/rad, [0, 0.1]
  double wheel_friction_nm_s = 5e-5;    // C_w, N m s/rad, [0, 0.01]
  // Random walk of the unmodelled acceleration d (taps, model error). (rad/s²)²/s, (0, 1e6].
  // Smaller trusts the model more; 100 gave the lowest phi_ddot error on the simulated
  // falls and torque steps with J 20 % off as well (tests/cubeid/model_mode_test.cpp).
  double disturbance_psd_rad2_s5 = 100.0;
  // What the motor can physically do: a drive report beyond it is clamped to it, so a corrupt
  // report (1e200 N m) cannot push the filter's state out of the finite numbers. N m, (0, 50];
  // rad/s, (0, 1e4]. Defaults: several times the simulated motor's 0.4 N m and top speed.
  double max_torque_nm = 2.0;
  double max_wheel_speed_rad_s = 2000.0;
};

struct Params {
  // --- Geometry (docs/physics.md §1, §3): radii of the two IMUs from the pivot, same radial line.
  double r1_m = 0.05;        // m, (0, 1], at least 1 mm from r2_m (mu = r1/r2 != 1)
  double r2_m = 0.12;        // m, (0, 1]
  double g_mps2 = 9.80665;   // m/s², [9.7, 9.9]; local gravity (standard gravity by default)

  Mode mode = Mode::fused;   // "fused" | "baseline" | "model"
  ModelParams model{};       // [estimator.model], Mode::model only

  // --- Sample timing. dt comes from consecutive edge timestamps; a gap longer than
  // max_gap_s restarts the filter (warm-up) instead of extrapolating blindly.
  double nominal_period_s = 0.005;  // s, (0, 0.1]; data-ready period (200 Hz, docs/physics.md §6)
  double max_gap_s = 0.05;          // s, [2·nominal_period_s, 1]

  // --- Sensor noise, standard deviation of one sample after the chip's filters. The LSM9DS0
  // datasheet gives a gyro rate noise density of 0.03 dps/√Hz; it gives none for the
  // accelerometer, so 150 µg/√Hz (ST's accelerometers of the same generation) is assumed.
  // Both over a 100 Hz band (Nyquist at 200 Hz ODR). The simulator uses the same values.
  double accel_noise_mps2 = 150e-6 * 9.80665 * 10.0;                   // m/s², (0, 1]  ≈ 0.0147
  double gyro_noise_rad_s = 0.03 * 3.14159265358979323846 / 180.0 * 10.0;  // rad/s, (0, 1] ≈ 0.0052

  // --- Filter tuning (fused mode). White-snap model: the jerk's derivative is white noise of
  // this PSD. Larger = less delay, more noise on phi_ddot (offline/fused_group_delay.hpp computes both).
  double snap_psd_rad2_s9 = 1.0e4;        // rad²/s⁹ ((rad/s⁴)²·s), (0, 1e12]
  double gyro_bias_psd_rad2_s3 = 1.0e-8;  // rad²/s³, (0, 1]; random walk of the gyro z bias
  double theta_psd_rad2_s = 1.0e-3;       // rad²/s, (0, 1]; random walk of the print tilt theta
  double initial_gyro_bias_sigma_rad_s = 0.02;  // rad/s, (0, 1]; what calibration may have missed

  // --- Plausibility (docs/physics.md §3; the Pi's I²C clock-stretching bug, raspberrypi/linux#254,
  // corrupts single samples).
  double gravity_tolerance = 0.1;    // relative, (0, 1]: | |G|/(|1-mu| g) - 1 | must not exceed it
  double innovation_gate_sigma = 6;  // standard deviations, [3, 100]; prediction and cross-checks
  // The two gyros must agree (a rigid body) within noise, clock skew and this relative
  // sensitivity mismatch of the two chips (uncalibrated gyro scales differ by a few %).
  double gyro_scale_tolerance = 0.05;  // relative, [0, 0.5]
  // A rejected accelerometer pair is excused (the sample stays valid on the gyros) during a tap,
  // which begins when the two gyros report motion the prediction did not foresee, for at most
  // this many samples of one tap: cube-sim's 20 ms pulses need 2–4. samples, [0, 20]; 0 = never.
  uint32_t max_excused_samples = 4;
  uint32_t max_bad_samples = 10;     // samples, [1, 1000]; more bad in a row restarts (warm-up)
  uint32_t warmup_samples = 40;      // samples, [1, 10000]; good samples before output is valid
  uint32_t rewarmup_samples = 5;     // samples, [1, 10000]; the same after a restart, once the
                                     // gyro bias has been learnt (it survives the restart)
  // With both gyros saturated (the jump-up's rise passes ±245 dps), phi_dot rests on the
  // accelerometers alone; the output stays valid while the filter's 1-sigma uncertainty of
  // phi_dot is at most this.
  double max_phi_dot_sigma_rad_s = 0.05;  // rad/s, (0, 10]
};

}  // namespace cubed::estimator

#include <string>

namespace cubed::estimator {

// Empty when every field is in its range (param_table.hpp), otherwise a message naming the
// key and what was expected, e.g. "geometry.r2_m: expected (0, 1], got 1.5".
std::string check(const Params& params);

}  // namespace cubed::estimator
