// The I²C bus measured from its own transfers. Each I2C_RDWR of the burst is timed around the
// ioctl (hw/i2c_sequencer.hpp); a transfer takes its per-transfer cost (the syscall, the
// controller's set-up, the completion interrupt's wake-up) plus its bits at the SCL rate the
// adapter really runs (hw/i2c_timing.hpp). Transfers of two sizes measured at the same moment
// give both:
//   ns per bit = (t_long − t_short) / (bits_long − bits_short),   cost = t_short − bits_short · ns per bit
// Per transaction (every Pi) a re-verify cycle's burst has both sizes: the dies' reads (the
// quickest of them: a preempted transfer only takes longer) and the re-verify read. Under the
// combined plan a re-verify cycle's one transfer is paired with the cycle before it. Each such
// pair is one estimate; the figures are the medians of the last kPairs, so a change of the clock
// (a Pi's core clock scaling down) shows within kPairs / 2 pairs, and a pair spoiled by an
// interrupt is outvoted. docs/timing.md "The bus measured".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hw/i2c_sequencer.hpp"

namespace cubed::hw {

struct BusEstimate {
  uint32_t scl_hz = 0;          // effective SCL rate; 0 until kMinPairs pairs were seen
  int64_t overhead_ns = -1;     // per-transfer cost beyond the wire time; -1 until known
  uint64_t transfers = 0;       // transfers timed so far
};

class BusMeter {
 public:
  static constexpr std::size_t kPairs = 15;    // estimates the medians are taken over
  static constexpr std::size_t kMinPairs = 3;  // before a first estimate

  // One burst's timed transfers (all of one cycle, in order). Real-time: stores, never allocates.
  void add(std::span<const I2cTransferTime> transfers) noexcept;
  // The medians now (sorts two small arrays in place): call about once a second.
  BusEstimate estimate() noexcept;

 private:
  void add_pair(uint32_t bits_short, int64_t t_short, uint32_t bits_long, int64_t t_long) noexcept;

  std::array<double, kPairs> ns_per_bit_{};
  std::array<double, kPairs> overhead_ns_{};
  uint64_t pairs_ = 0;
  uint64_t transfers_ = 0;
  // The last burst of a single size (the combined plan's burst), for pairing with the next.
  uint32_t single_bits_ = 0;
  int64_t single_ns_ = 0;
  std::array<double, kPairs> scratch_{};
};

}  // namespace cubed::hw
