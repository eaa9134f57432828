// What one cycle's I²C burst produced: per sensor the raw and datasheet-scaled readings in
// chip axes, their freshness, and whether the sensor may be trusted this cycle.
#pragma once

#include <array>
#include <cstdint>

#include "hw/i2c_sequencer.hpp"

namespace cubed::lsm9ds0 {

struct SensorSample {
  // Raw order in logs: ax ay az gx gy gz.
  int16_t raw_accel[3] = {0, 0, 0};
  int16_t raw_gyro[3] = {0, 0, 0};
  double accel_mps2[3] = {0, 0, 0};  // datasheet scale (±2 g), chip axes
  double gyro_rad_s[3] = {0, 0, 0};  // datasheet scale (±245 dps), chip axes
  bool accel_fresh = false;          // STATUS_REG_A ZYXDA: a new conversion since the last read
  bool gyro_fresh = false;           // STATUS_REG_G ZYXDA
  bool accel_overrun = false;        // ZYXOR: conversions were overwritten unread (expected on
  bool gyro_overrun = false;         //   dies faster than the loop, see config_table.hpp)
  bool saturated = false;            // an axis of either die at |raw| ≥ kSaturationRaw
  bool accel_saturated = false;      // ... of the accelerometer (the jump-up's brake jolt)
  bool gyro_saturated = false;       // ... of the gyro (the jump-up's rise passes ±245 dps)
  // The values come from a verified configuration over a working bus. false: do not use them
  // (bus error, register mismatch, reconfiguration not yet verified, or a frozen die).
  bool ok = false;
};

struct BurstResult {
  SensorSample sensor[2];
  int error = 0;                   // 0, or the bus's −errno for this cycle
  bool register_mismatch = false;  // the re-verified register read back wrong this cycle
  bool reconfigured = false;       // this cycle spent extra transfers rewriting a configuration
  uint32_t transfers = 0;          // I2C_RDWR transfers this cycle: the plan's 1 or 4 (+1 on a
                                   //   re-verify cycle), more only when a fault was handled
  // The burst's own transfers, timed (the fault handling's are not): empty when it failed.
  static constexpr std::size_t kMaxTimed = 5;
  std::array<hw::I2cTransferTime, kMaxTimed> transfer_times{};
  std::size_t timed_transfers = 0;
};

}  // namespace cubed::lsm9ds0
