#include "sim/sensor_model_params.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "estimator/params.hpp"

namespace cubed::sim {

std::array<ChipModelParams, 2> SensorModelParams::default_chips() {
  // Two chips that differ, as the commissioning report found (docs/physics.md §7: calibrate
  // each separately).
  // The geometry has one source, the estimator's defaults.
  const estimator::Params geometry{};
  ChipModelParams chip1;
  chip1.radius_m = geometry.r1_m;
  chip1.accel_offset_mg = {25.0, -18.0, 30.0};
  chip1.accel_gain_error = {0.03, -0.02, 0.01};
  chip1.gyro_zero_rate_dps = {-0.3, 0.2, 0.48};  // z: raw 55 · 8.75 mdps (docs/physics.md §7)
  chip1.gyro_gain_error = {0.01, -0.01, 0.02};
  ChipModelParams chip2;
  chip2.radius_m = geometry.r2_m;
  chip2.accel_offset_mg = {-12.0, 22.0, -15.0};
  chip2.accel_gain_error = {-0.025, 0.035, -0.01};
  chip2.gyro_zero_rate_dps = {0.15, -0.25, -0.35};
  chip2.gyro_gain_error = {-0.015, 0.01, -0.02};
  return {chip1, chip2};
}

SensorModelParams SensorModelParams::ideal() {
  SensorModelParams p;
  for (ChipModelParams& chip : p.chips) {
    chip.accel_offset_mg = {0, 0, 0};
    chip.accel_gain_error = {0, 0, 0};
    chip.gyro_zero_rate_dps = {0, 0, 0};
    chip.gyro_gain_error = {0, 0, 0};
  }
  p.accel_noise_mg_rms = 0;
  p.gyro_noise_dps_rms = 0;
  p.accel_bias_sigma_mg = 0;
  p.gyro_bias_sigma_dps = 0;
  p.clock_error_max = 0;
  return p;
}

namespace {

void check(const std::string& key, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    throw std::invalid_argument("sensor parameter " + key + " = " + std::to_string(value) + ": expected a value in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

}  // namespace

void validate(const SensorModelParams& p) {
  for (unsigned c = 0; c < 2; ++c) {
    const ChipModelParams& chip = p.chips[c];
    const std::string prefix = "sensors.chip" + std::to_string(c + 1) + ".";
    check(prefix + "radius_m", chip.radius_m, 1e-4, 0.5);
    for (unsigned a = 0; a < 3; ++a) {
      const std::string axis = "[" + std::to_string(a) + "]";
      if (chip.axis_sign[a] != 1 && chip.axis_sign[a] != -1) {
        throw std::invalid_argument("sensor parameter " + prefix + "axis_sign" + axis + " = " +
                                    std::to_string(chip.axis_sign[a]) + ": expected +1 or -1");
      }
      check(prefix + "accel_offset_mg" + axis, chip.accel_offset_mg[a], -200, 200);
      check(prefix + "accel_gain_error" + axis, chip.accel_gain_error[a], -0.2, 0.2);
      check(prefix + "gyro_zero_rate_dps" + axis, chip.gyro_zero_rate_dps[a], -30, 30);
      check(prefix + "gyro_gain_error" + axis, chip.gyro_gain_error[a], -0.2, 0.2);
    }
  }
  if (!(p.chips[0].radius_m < p.chips[1].radius_m)) {
    throw std::invalid_argument("sensor parameters: expected sensors.chip1.radius_m < sensors.chip2.radius_m (r1 < r2)");
  }
  check("sensors.accel_noise_mg_rms", p.accel_noise_mg_rms, 0, 50);
  check("sensors.gyro_noise_dps_rms", p.gyro_noise_dps_rms, 0, 10);
  check("sensors.accel_bias_sigma_mg", p.accel_bias_sigma_mg, 0, 200);
  check("sensors.gyro_bias_sigma_dps", p.gyro_bias_sigma_dps, 0, 30);
  check("sensors.clock_error_max", p.clock_error_max, 0, 0.05);
  if (p.clock_phase != -1.0) check("sensors.clock_phase", p.clock_phase, 0, 0.999);
  check("sensors.accel_sensitivity_mg_per_lsb", p.accel_sensitivity_mg_per_lsb, 1e-3, 10);
  check("sensors.gyro_sensitivity_mdps_per_lsb", p.gyro_sensitivity_mdps_per_lsb, 1e-2, 100);
  check("sensors.standard_gravity_m_s2", p.standard_gravity_m_s2, 1, 20);
}

}  // namespace cubed::sim
