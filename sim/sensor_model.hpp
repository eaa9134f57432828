// What one LSM9DS0 die writes into OUT_X/Y/Z for a given motion of the cube (the team's
// conventions, docs/physics.md §1–2; the commissioning report's signs are not physically
// consistent).
// Cube frame: x tangential (the way φ grows), y radial outward, z = x × y. At radius r:
//   f_x = r·φ̈ − g·sin φ·cos Θ,  f_y = g·cos φ·cos Θ − r·φ̇² − r·Θ̇²,  f_z = g·sin Θ + r·Θ̈
// (specific force f = a − g⃗; Θ is constant here, so Θ̇ = Θ̈ = 0) and the right-handed gyro
// reads ω = (0, 0, −φ̇). A cube lying on a large face (the face:z-up/z-down scenarios) reads
// f = g·up instead, up the scenario's cube-frame up direction, and no motion. In chip axes:
//   raw = int16(round(sign·(v·(1 + gain_error) + offset + bias + noise) / sensitivity))
// saturating at −32768 / 32767 like the chip's output registers.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "sim/sample_source.hpp"
#include "sim/sensor_model_params.hpp"

namespace cubed::sim {

// The plant's motion at one instant, as far as the sensors are concerned.
struct Kinematics {
  double phi = 0.0;       // rad
  double phi_dot = 0.0;   // rad/s
  double phi_ddot = 0.0;  // rad/s²
};

class SensorModel {
 public:
  // gravity_m_s2 and theta_rad are the plant's (PlantParams). cube_frame_up: the scenario's
  // (Scenario::cube_frame_up), empty for the in-plane model. Validates, throws
  // std::invalid_argument. Draws the per-run biases from params.seed.
  SensorModel(const SensorModelParams& params, double gravity_m_s2, double theta_rad,
              std::optional<std::array<double, 3>> cube_frame_up = std::nullopt);

  // Cube-frame specific force at sensor `sensor`'s radius, m/s² (no errors).
  std::array<double, 3> specific_force(unsigned sensor, const Kinematics& k) const noexcept;
  // Cube-frame angular rate, rad/s (no errors).
  std::array<double, 3> angular_rate(const Kinematics& k) const noexcept;

  // The raw register triple of conversion `sample_index` of this die. Noise is a pure function
  // of (seed, sensor, die, sample_index): repeatable whatever the call pattern.
  std::array<int16_t, 3> convert(unsigned sensor, lsm9ds0::Die die, const Kinematics& k, uint64_t sample_index) const noexcept;

  // Physical value → LSB with sign, rounding and int16 saturation (exposed for tests).
  static int16_t quantize(double value_in_lsb) noexcept;

  const SensorModelParams& params() const noexcept { return params_; }

 private:
  SensorModelParams params_;
  double gravity_m_s2_;
  double theta_rad_;
  std::optional<std::array<double, 3>> cube_frame_up_;
  // Per-run turn-on biases [sensor][axis]: mg and dps.
  std::array<std::array<double, 3>, 2> accel_bias_mg_{};
  std::array<std::array<double, 3>, 2> gyro_bias_dps_{};
};

}  // namespace cubed::sim
