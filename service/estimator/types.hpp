// What the estimator takes each cycle and what it gives back.
#pragma once

#include <array>
#include <cstdint>

namespace cubed::estimator {

using Vec3 = std::array<double, 3>;

// One LSM9DS0 as the driver read it: datasheet sensitivity applied, still in the chip's axes
// (calibration maps them to the cube frame).
struct SensorInput {
  Vec3 accel_mps2{};   // specific force, m/s², chip axes
  Vec3 gyro_rad_s{};   // angular rate, rad/s, chip axes
  bool accel_fresh = false;  // STATUS_REG_A ZYXDA was set: a new conversion, not a repeat
  bool gyro_fresh = false;   // STATUS_REG_G ZYXDA was set
  bool saturated = false;        // some axis of either die read at its full-scale limit
  bool accel_saturated = false;  // ... an accelerometer axis
  bool gyro_saturated = false;   // ... a gyro axis (the accelerometers are still good then)
  bool ok = false;           // the transfer succeeded and the values are this cycle's
  // When each die converted, relative to the edge (lsm9ds0/config_table.hpp sample_timing):
  // expected age and the width of the uniform range it lies in. 0, 0 = at the edge exactly.
  double accel_age_s = 0, accel_age_spread_s = 0;
  double gyro_age_s = 0, gyro_age_spread_s = 0;
};

struct Input {
  int64_t edge_time_ns = 0;  // data-ready edge, CLOCK_MONOTONIC
  std::array<SensorInput, 2> sensor{};
};

// Status bits of Output::status (the loop maps them onto the shared segment's own bits).
namespace status {
inline constexpr uint32_t valid = 1u << 0;        // phi.. may be used for control
inline constexpr uint32_t sensor1_ok = 1u << 1;   // sensor 1 usable this cycle
inline constexpr uint32_t sensor2_ok = 1u << 2;   // sensor 2 usable this cycle
inline constexpr uint32_t stale = 1u << 3;        // some measurement was not fresh: predicted
inline constexpr uint32_t saturated = 1u << 4;    // a sensor reported saturation
inline constexpr uint32_t implausible = 1u << 5;  // non-finite, |G| check or innovation gate failed
inline constexpr uint32_t warming_up = 1u << 6;   // (re)converging after start or a bad run
}  // namespace status

struct Output {
  double phi = 0;        // rad, tilt about the pivot, 0 upright, ±π/4 on a face
  double phi_dot = 0;    // rad/s
  double phi_ddot = 0;   // rad/s²
  double theta = 0;      // rad, print tilt toward +z
  uint32_t status = 0;   // status:: bits

  // Diagnostics for cubestat: this cycle's raw measurements (NaN when not available).
  double gravity_ratio = 0;  // |G| / (|1 - mu|·g), 1 when consistent (docs/physics.md §3)
  double phi_acc = 0;        // rad, phi from G alone
  double phi_ddot_tan = 0;   // rad/s², (f1_x - f2_x)/(r1 - r2)
  double phi_dot_gyro = 0;   // rad/s, -omega_z (mean of the usable gyros)
  double gyro_bias_rad_s = 0;     // estimated bias of -omega_z (fused mode)
  uint32_t bad_sample_run = 0;    // consecutive bad samples so far
};

}  // namespace cubed::estimator
