// The simulated chips' output registers at one data-ready edge as a raw-log row
// (logfmt/raw_log.hpp), as cubed's driver reads them in its burst: each die's latest conversion,
// and whether it is new since the previous edge (the STATUS register's ZYXDA). For the offline
// tools and tests that write raw logs from the simulator (cube-sim, the calibration and
// identification experiments).
#pragma once

#include <array>
#include <cstdint>

#include "logfmt/raw_log.hpp"
#include "sim/cube_sim.hpp"

namespace cubed::sim {

class RawSampler {
 public:
  // The dies' output data rates (CTRL_REG1_XM / CTRL_REG1_G), as the simulated chips run them.
  RawSampler(double accel_odr_hz, double gyro_odr_hz) noexcept : RawSampler({accel_odr_hz, accel_odr_hz}, gyro_odr_hz) {}
  // Per sensor accelerometer rates (the service runs sensor 2's at twice sensor 1's).
  RawSampler(std::array<double, 2> accel_odr_hz, double gyro_odr_hz) noexcept
      : accel_odr_hz_(accel_odr_hz), gyro_odr_hz_(gyro_odr_hz) {}

  // The rates cubed configures (lsm9ds0/config_table.hpp) for a loop of this period: sensor 1's
  // accelerometer at 1/period, sensor 2's at twice that, the gyros at their fixed 380 Hz.
  static RawSampler as_configured(int64_t period_ns) noexcept;

  // Edges in increasing time; the first row counts every die as fresh.
  [[nodiscard]] logfmt::RawRow sample(CubeSimulator& sim, int64_t edge_ns) noexcept;

 private:
  std::array<double, 2> accel_odr_hz_;
  double gyro_odr_hz_;
  std::array<std::array<uint64_t, 2>, 2> last_index_{};  // [sensor][accel, gyro] conversion index
};

}  // namespace cubed::sim
