#include "sim/sensor_model.hpp"

#include <cmath>
#include <numbers>

#include "sim/counter_random.hpp"

namespace cubed::sim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Random streams: one per purpose, sensor, die and axis, so no two draws share a counter.
constexpr uint64_t stream(uint64_t purpose, unsigned sensor, lsm9ds0::Die die, unsigned axis) noexcept {
  return (purpose << 16) | (uint64_t{sensor} << 8) | (uint64_t{static_cast<uint8_t>(die)} << 4) | axis;
}
constexpr uint64_t kNoise = 1;
constexpr uint64_t kBias = 2;

}  // namespace

SensorModel::SensorModel(const SensorModelParams& params, double gravity_m_s2, double theta_rad,
                         std::optional<std::array<double, 3>> cube_frame_up)
    : params_(params), gravity_m_s2_(gravity_m_s2), theta_rad_(theta_rad), cube_frame_up_(cube_frame_up) {
  validate(params_);
  for (unsigned s = 0; s < 2; ++s) {
    for (unsigned a = 0; a < 3; ++a) {
      accel_bias_mg_[s][a] = params_.accel_bias_sigma_mg * standard_normal(params_.seed, stream(kBias, s, lsm9ds0::Die::accel, a), 0);
      gyro_bias_dps_[s][a] = params_.gyro_bias_sigma_dps * standard_normal(params_.seed, stream(kBias, s, lsm9ds0::Die::gyro, a), 0);
    }
  }
}

std::array<double, 3> SensorModel::specific_force(unsigned sensor, const Kinematics& k) const noexcept {
  const double g = gravity_m_s2_;
  if (cube_frame_up_) {  // lying still on a face: gravity only
    const auto& up = *cube_frame_up_;
    return {g * up[0], g * up[1], g * up[2]};
  }
  const double r = params_.chips[sensor & 1u].radius_m;
  const double cos_theta = std::cos(theta_rad_);
  return {r * k.phi_ddot - g * std::sin(k.phi) * cos_theta,  //
          g * std::cos(k.phi) * cos_theta - r * k.phi_dot * k.phi_dot,
          g * std::sin(theta_rad_)};
}

std::array<double, 3> SensorModel::angular_rate(const Kinematics& k) const noexcept {
  return {0.0, 0.0, -k.phi_dot};  // right-handed chip: φ̇ = −ω_z (docs/physics.md §4)
}

int16_t SensorModel::quantize(double value_in_lsb) noexcept {
  if (!(value_in_lsb < 32767.0)) {  // also catches NaN: the chip cannot output "no number"
    return std::isnan(value_in_lsb) ? 0 : int16_t{32767};
  }
  if (value_in_lsb <= -32768.0) {
    return int16_t{-32768};
  }
  return static_cast<int16_t>(std::lround(value_in_lsb));
}

std::array<int16_t, 3> SensorModel::convert(unsigned sensor, lsm9ds0::Die die, const Kinematics& k,
                                            uint64_t sample_index) const noexcept {
  sensor &= 1u;
  const ChipModelParams& chip = params_.chips[sensor];
  const bool accel = die == lsm9ds0::Die::accel;
  std::array<double, 3> value{};
  if (accel) {
    const auto f = specific_force(sensor, k);
    for (unsigned a = 0; a < 3; ++a) {
      value[a] = f[a] / params_.standard_gravity_m_s2 * 1000.0;  // mg
    }
  } else {
    const auto w = angular_rate(k);
    for (unsigned a = 0; a < 3; ++a) {
      value[a] = w[a] * kRadToDeg;  // dps
    }
  }
  std::array<int16_t, 3> raw{};
  for (unsigned a = 0; a < 3; ++a) {
    const double gain_error = accel ? chip.accel_gain_error[a] : chip.gyro_gain_error[a];
    const double offset = accel ? chip.accel_offset_mg[a] + accel_bias_mg_[sensor][a]
                                : chip.gyro_zero_rate_dps[a] + gyro_bias_dps_[sensor][a];
    const double sigma = accel ? params_.accel_noise_mg_rms : params_.gyro_noise_dps_rms;
    const double noise = sigma > 0.0 ? sigma * standard_normal(params_.seed, stream(kNoise, sensor, die, a), sample_index) : 0.0;
    const double measured = value[a] * (1.0 + gain_error) + offset + noise;
    // mdps/LSB → dps/LSB for the gyro.
    const double sensitivity = accel ? params_.accel_sensitivity_mg_per_lsb : params_.gyro_sensitivity_mdps_per_lsb / 1000.0;
    raw[a] = quantize(chip.axis_sign[a] * measured / sensitivity);
  }
  return raw;
}

}  // namespace cubed::sim
