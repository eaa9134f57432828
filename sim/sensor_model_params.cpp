#include "sim/sensor_model_params.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "estimator/params.hpp"
#include "sim/param_check.hpp"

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

void validate(const SensorModelParams& p) {
  for (unsigned c = 0; c < 2; ++c) {
    const ChipModelParams& chip = p.chips[c];
    const std::string prefix = "sensors.chip" + std::to_string(c + 1) + ".";
    for_each_chip_param(chip, [&](const char* key, const auto& field, const config::NumberRange& range, const char* unit) {
      if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
        check_param(prefix + key, field, range, unit);
      } else {
        for (unsigned a = 0; a < 3; ++a) check_param(prefix + key + "[" + std::to_string(a) + "]", field[a], range, unit);
      }
    });
    for (unsigned a = 0; a < 3; ++a) {
      if (chip.axis_sign[a] != 1 && chip.axis_sign[a] != -1)
        refuse_param(prefix + "axis_sign[" + std::to_string(a) + "]", std::to_string(chip.axis_sign[a]), "+1 or -1");
    }
  }
  if (!(p.chips[0].radius_m < p.chips[1].radius_m))
    refuse_param("sensors.chip2.radius_m", std::to_string(p.chips[1].radius_m),
           "more than sensors.chip1.radius_m = " + std::to_string(p.chips[0].radius_m) + " (r1 < r2)");
  for_each_sensor_param(p, [](const char* key, double value, const config::NumberRange& range, const char* unit) {
    check_param(std::string("sensors.") + key, value, range, unit);
  });
  if (!valid_clock_phase(p.clock_phase))
    refuse_param("sensors.clock_phase", std::to_string(p.clock_phase), "-1 (drawn) or in " + kClockPhaseRange.text());
}

}  // namespace cubed::sim
