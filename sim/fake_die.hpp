// Register-level model of one LSM9DS0 die (G or XM), as an I²C device: a register file with
// reset values, WHO_AM_I, sub-address auto-increment only when bit 7 (0x80) is set, STATUS
// computed from the SampleSource's sample index, and output registers served from one
// conversion per read (what BDU guarantees for a burst read). See registers.hpp for the sources.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "sim/sample_source.hpp"

namespace cubed::lsm9ds0 {

class FakeDie {
 public:
  FakeDie(unsigned sensor, Die die) noexcept;

  // A write message: byte 0 is the sub-address, the rest are written from there.
  void write(std::span<const uint8_t> bytes) noexcept;
  // A read message following a sub-address write (repeated START).
  void read(std::span<uint8_t> out, SampleSource& source, int64_t now_ns) noexcept;

  // Power-on state of every register (a brown-out).
  void reset() noexcept;
  // One register back to its reset value.
  void revert(uint8_t reg) noexcept { regs_[reg] = reset_value(reg); }
  uint8_t reg(uint8_t r) const noexcept { return regs_[r]; }
  // Fault injection.
  void set_who_am_i(uint8_t value) noexcept { who_am_i_ = value; }
  void freeze_output(bool frozen) noexcept { frozen_ = frozen; }
  // The register ignores writes (a damaged or wrong chip): configuration cannot verify.
  void set_stuck(uint8_t reg, bool stuck) noexcept { stuck_[reg] = stuck; }

  // When the host last read the newest data out (through OUT_Z_H: ZYXDA and the data-ready
  // level fall), 0 = never. The fake data-ready's level model reads it.
  int64_t data_read_ns() const noexcept { return data_read_ns_; }

  // The ODR the die's control register selects now (0 = powered down).
  double odr_hz() const noexcept;
  uint8_t reset_value(uint8_t reg) const noexcept;

 private:
  uint8_t register_value(uint8_t reg, const DieReading& conversion) const noexcept;

  unsigned sensor_;
  Die die_;
  std::array<uint8_t, 256> regs_{};
  std::array<bool, 256> stuck_{};
  uint8_t who_am_i_;
  uint8_t address_pointer_ = 0;
  bool auto_increment_ = false;
  bool frozen_ = false;
  DieReading last_served_{};
  uint64_t last_read_index_ = 0;  // index of the conversion the host last read completely
  int64_t data_read_ns_ = 0;
};

}  // namespace cubed::lsm9ds0
