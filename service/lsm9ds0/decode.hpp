// Pure decoding of LSM9DS0 output bytes: no bus, no state, so the offline replay tool and
// the estimator's tests can call it on raw logs. Datasheet scale and chip axes only: axis signs
// and per-chip gains are the estimator's calibration step (docs/physics.md §7).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {

// Standard gravity: the datasheet's "mg" is in units of g_n = 9.80665 m/s² (not a rounded 9.81).
inline constexpr double kStandardGravity_mps2 = 9.80665;

// |raw| at or above this counts as saturated: full scale is ±32767/−32768, and a reading this
// close to it may be clipped (an axis pinned at full scale reads slightly below it with noise).
inline constexpr int kSaturationRaw = 32000;

inline constexpr double kAccelMps2PerLsb = kAccelSensitivity2g_mg_per_lsb * 1e-3 * kStandardGravity_mps2;
inline constexpr double kGyroRadSPerLsb =
    kGyroSensitivity245dps_mdps_per_lsb * 1e-3 * std::numbers::pi / 180.0;

// OUT_*_L / OUT_*_H: 16-bit two's complement, little endian (BLE = 0, CTRL_REG4_G).
constexpr int16_t decode_le16(uint8_t low, uint8_t high) noexcept {
  return static_cast<int16_t>(static_cast<uint16_t>(low | (high << 8)));
}

constexpr double accel_mps2_from_raw(int16_t raw) noexcept { return raw * kAccelMps2PerLsb; }
constexpr double gyro_rad_s_from_raw(int16_t raw) noexcept { return raw * kGyroRadSPerLsb; }

constexpr bool is_saturated(const std::array<int16_t, 3>& raw) noexcept {
  for (int16_t v : raw) {
    if (v >= kSaturationRaw || v <= -kSaturationRaw) return true;
  }
  return false;
}

// The six bytes OUT_X_L..OUT_Z_H → x, y, z.
constexpr std::array<int16_t, 3> decode_xyz(const uint8_t* out_bytes) noexcept {
  return {decode_le16(out_bytes[0], out_bytes[1]), decode_le16(out_bytes[2], out_bytes[3]),
          decode_le16(out_bytes[4], out_bytes[5])};
}

// What one STATUS_REG_G / STATUS_REG_A byte says about the output registers read with it.
struct DieStatus {
  bool fresh = false;    // ZYXDA: a conversion the host has not read yet
  bool overrun = false;  // ZYXOR: at least one conversion was overwritten unread
};

constexpr DieStatus decode_status(uint8_t status_byte) noexcept {
  return {(status_byte & status::ZYXDA) != 0, (status_byte & status::ZYXOR) != 0};
}

}  // namespace cubed::lsm9ds0
