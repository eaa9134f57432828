#include "hw/bus_meter.hpp"

#include <algorithm>
#include <cmath>

namespace cubed::hw {

void BusMeter::add_pair(uint32_t bits_short, int64_t t_short, uint32_t bits_long, int64_t t_long) noexcept {
  if (bits_long <= bits_short || t_long <= t_short) return;  // noise larger than the difference
  const double ns_per_bit = static_cast<double>(t_long - t_short) / static_cast<double>(bits_long - bits_short);
  const std::size_t slot = pairs_ % kPairs;
  ns_per_bit_[slot] = ns_per_bit;
  overhead_ns_[slot] = static_cast<double>(t_short) - ns_per_bit * static_cast<double>(bits_short);
  ++pairs_;
}

void BusMeter::add(std::span<const I2cTransferTime> transfers) noexcept {
  uint32_t short_bits = 0, long_bits = 0;
  for (const I2cTransferTime& t : transfers) {
    if (t.bits == 0 || t.ns <= 0) continue;
    ++transfers_;
    if (short_bits == 0 || t.bits < short_bits) short_bits = t.bits;
    if (t.bits > long_bits) long_bits = t.bits;
  }
  // The quickest transfer of each size: an interrupted one only takes longer.
  int64_t short_ns = 0, long_ns = 0;
  for (const I2cTransferTime& t : transfers) {
    if (t.bits == 0 || t.ns <= 0) continue;
    if (t.bits == short_bits && (short_ns == 0 || t.ns < short_ns)) short_ns = t.ns;
    if (t.bits == long_bits && (long_ns == 0 || t.ns < long_ns)) long_ns = t.ns;
  }
  if (short_bits == 0) return;
  if (long_bits != short_bits) {
    add_pair(short_bits, short_ns, long_bits, long_ns);
    single_bits_ = 0;
    return;
  }
  // One size in this burst (the combined plan): a pair with the burst before, if it differed.
  if (single_bits_ != 0 && single_bits_ != short_bits) {
    if (single_bits_ < short_bits) add_pair(single_bits_, single_ns_, short_bits, short_ns);
    else add_pair(short_bits, short_ns, single_bits_, single_ns_);
  }
  single_bits_ = short_bits;
  single_ns_ = short_ns;
}

BusEstimate BusMeter::estimate() noexcept {
  BusEstimate e;
  e.transfers = transfers_;
  const std::size_t n = static_cast<std::size_t>(std::min<uint64_t>(pairs_, kPairs));
  if (n < kMinPairs) return e;
  const auto median = [&](const std::array<double, kPairs>& values) {
    std::copy_n(values.begin(), n, scratch_.begin());
    const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<std::ptrdiff_t>(n));
    return *mid;
  };
  const double ns_per_bit = median(ns_per_bit_);
  if (ns_per_bit <= 0) return e;
  e.scl_hz = static_cast<uint32_t>(std::lround(1e9 / ns_per_bit));
  e.overhead_ns = std::max<int64_t>(0, std::llround(median(overhead_ns_)));
  return e;
}

}  // namespace cubed::hw
