// Everything configurable about the two LSM9DS0 chips. Field names are the TOML keys: the
// config reader maps [bus] device → i2c_device, [bus.sensor1] / [bus.sensor2] → sensors[0/1],
// and [lsm9ds0] → the rest (service/config/read_lsm9ds0.cpp).
// Defaults are the cube's hardware (two Adafruit LSM9DS0 breakouts on the Pi's I²C bus 1).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hw/i2c_sequencer.hpp"
#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {

struct SensorParams {
  uint16_t gyro_address = kGyroAddressSdoHigh;    // 7-bit I²C address of the G die: 0x6B or 0x6A
  uint16_t accel_address = kAccelAddressSdoHigh;  // 7-bit I²C address of the XM die: 0x1D or 0x1E
};

struct Params {
  // I²C character device of the bus both chips are on. Default /dev/i2c-1 (the Pi's i2c_arm).
  std::string i2c_device = "/dev/i2c-1";
  // Sensor 1 (smaller radius r1, its INT1_XM is the data-ready line) and sensor 2.
  std::array<SensorParams, 2> sensors = {
      SensorParams{kGyroAddressSdoHigh, kAccelAddressSdoHigh},
      SensorParams{kGyroAddressSdoLow, kAccelAddressSdoLow},
  };
  // How the cycle's transactions become I2C_RDWR transfers ([bus] transfer_plan): decided at
  // start-up by trying the combined form (auto, the default), or forced (hw/i2c_sequencer.hpp).
  hw::I2cPlanRequest transfer_plan = hw::I2cPlanRequest::automatic;
  // Bus clock, Hz: 100000..1000000, default 400000 (config.txt i2c_arm_baudrate). Used for the
  // bus-time budget and by the fake bus's timing; the Linux driver's clock is set by the kernel.
  uint32_t bus_clock_hz = 400'000;
  // Re-read one configuration register inside the burst every N cycles: 1..1000, default 1
  // (two extra messages, ~0.1 ms of bus time; a full rotation of 18 registers takes 90 ms).
  uint32_t reverify_every_cycles = 1;
  // After a bus error, cycles between recovery attempts (WHO_AM_I + verify/rewrite): 1..10000,
  // default 20 (100 ms at 5 ms). The first attempt is on the next cycle.
  uint32_t recovery_interval_cycles = 20;
  // Consecutive cycles without a new conversion after which a die counts as frozen and its
  // sensor not ok: 1..1000, default 4 (20 ms; every die converts at least once per cycle).
  uint32_t stale_limit_cycles = 4;
};

// The [lsm9ds0] keys with their ranges, declared once: the config loader reads by this list and
// the driver's constructor checks by it. visit(key, field, lo, hi, unit) for each.
template <typename P, typename Visit>
void for_each_param(P& p, Visit&& visit) {
  visit("bus_clock_hz", p.bus_clock_hz, 100'000, 1'000'000, "Hz");
  visit("reverify_every_cycles", p.reverify_every_cycles, 1, 1000, "number of cycles");
  visit("recovery_interval_cycles", p.recovery_interval_cycles, 1, 10'000, "number of cycles");
  visit("stale_limit_cycles", p.stale_limit_cycles, 1, 1000, "number of cycles");
}

}  // namespace cubed::lsm9ds0
