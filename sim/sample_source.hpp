// Where the fake LSM9DS0 gets its conversions: the chip model asks "what did this die last
// convert, as of now?" and answers register reads with it. The cube simulator implements it.
#pragma once

#include <cstdint>

#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {

// What a die's output registers hold: its newest conversion in LSB exactly as the chip writes
// OUT_X/Y/Z (after the chip's own full-scale, before any sign flip or calibration), and the
// index of that conversion, counted on the die's own free-running sample clock. The chip model
// derives ZYXDA (index advanced since the last read) and ZYXOR (advanced by more than one).
struct DieReading {
  uint64_t sample_index = 0;
  int16_t xyz[3] = {0, 0, 0};
};

class SampleSource {
 public:
  virtual ~SampleSource() = default;

  // sensor: 0 or 1. now_ns: the bus's clock (CLOCK_MONOTONIC, or a virtual clock offline).
  // odr_hz: the output data rate the die is configured for in its registers (0 = powered down).
  // Must not allocate or throw: it runs inside the real-time loop's bus transfer.
  virtual DieReading latest(unsigned sensor, Die die, int64_t now_ns, double odr_hz) noexcept = 0;
};

}  // namespace cubed::lsm9ds0
