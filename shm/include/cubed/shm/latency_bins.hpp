#pragma once
// The latency histogram's bin scheme, shared by the writer (LatencySummary) and cubestat.
//
// HdrHistogram-style log-linear bins: every power of two [2^e, 2^(e+1)) for e = 7..32 is
// split into 16 equal sub-bins, so a bin is at most 1/16 = 6.25 % of its lower edge wide.
// Below 128 ns the same 8 ns width continues linearly down to 0 (16 bins), as in
// HdrHistogram's first bucket. Range [0, 2^33 ns) ≈ [0, 8.6 s); negative values (a clock
// or arithmetic bug) count as underflow, >= 2^33 ns as overflow. All arithmetic is int64_t:
// cactus-rt printed a 32-bit latency of -4,285,135,432 ns (cactusdynamics/cactus-rt#148).
#include <array>
#include <cstdint>
#include <optional>

namespace cubed::shm {

inline constexpr int kSubBinBits = 4;                    // 16 sub-bins per octave
inline constexpr int kSubBins = 1 << kSubBinBits;
inline constexpr int kFirstOctave = 7;                   // 2^7 = 128 ns
inline constexpr int kLastOctave = 32;                   // [2^32, 2^33)
inline constexpr int64_t kMinLogNs = int64_t{1} << kFirstOctave;
inline constexpr int64_t kMaxTrackedNs = int64_t{1} << (kLastOctave + 1);  // 2^33, exclusive
inline constexpr int kBinCount = kSubBins + (kLastOctave - kFirstOctave + 1) * kSubBins;  // 432
inline constexpr int kUnderflowBin = -1;                 // bin_of() of a negative value
inline constexpr int kOverflowBin = kBinCount;           // bin_of() of a value >= 2^33

[[nodiscard]] constexpr int bin_of(int64_t ns) noexcept {
  if (ns < 0) return kUnderflowBin;
  if (ns >= kMaxTrackedNs) return kOverflowBin;
  if (ns < kMinLogNs) return static_cast<int>(ns >> (kFirstOctave - kSubBinBits));  // 8 ns bins
  const int e = 63 - __builtin_clzll(static_cast<unsigned long long>(ns));          // floor(log2)
  const int sub = static_cast<int>((ns >> (e - kSubBinBits)) & (kSubBins - 1));
  return kSubBins + (e - kFirstOctave) * kSubBins + sub;
}

// Inclusive lower edge of bin i (0 <= i < kBinCount).
[[nodiscard]] constexpr int64_t bin_lower_ns(int i) noexcept {
  if (i < kSubBins) return int64_t{i} << (kFirstOctave - kSubBinBits);
  const int e = kFirstOctave + (i - kSubBins) / kSubBins;
  const int sub = (i - kSubBins) % kSubBins;
  return (int64_t{1} << e) + (int64_t{sub} << (e - kSubBinBits));
}

// Exclusive upper edge of bin i.
[[nodiscard]] constexpr int64_t bin_upper_ns(int i) noexcept {
  if (i < kSubBins) return bin_lower_ns(i) + (int64_t{1} << (kFirstOctave - kSubBinBits));
  const int e = kFirstOctave + (i - kSubBins) / kSubBins;
  return bin_lower_ns(i) + (int64_t{1} << (e - kSubBinBits));
}

// A plain (non-atomic) copy of one histogram: what a reader snapshots and what the writer
// keeps for its last-second window.
struct BinCounts {
  uint64_t underflow = 0;
  std::array<uint64_t, kBinCount> bins{};
  uint64_t overflow = 0;

  constexpr void add(int64_t ns) noexcept {
    const int b = bin_of(ns);
    if (b == kUnderflowBin) ++underflow;
    else if (b == kOverflowBin) ++overflow;
    else ++bins[static_cast<std::size_t>(b)];
  }
  [[nodiscard]] constexpr uint64_t total() const noexcept {
    uint64_t n = underflow + overflow;
    for (uint64_t c : bins) n += c;
    return n;
  }
};

// The q-quantile (0 <= q <= 1) as the exclusive upper edge of the bin holding the sample of
// rank ceil(q * n) — an upper bound at most 6.25 % (or 8 ns) above the true value, the
// conservative side for latencies. Ranks in the underflow give -1 ("below range"), ranks in
// the overflow give kMaxTrackedNs ("at least 2^33 ns"). Empty histogram: nullopt.
[[nodiscard]] constexpr std::optional<int64_t> percentile(const BinCounts& h, double q) noexcept {
  const uint64_t n = h.total();
  if (n == 0) return std::nullopt;
  if (!(q > 0.0)) q = 0.0;  // also maps NaN to 0
  if (q > 1.0) q = 1.0;
  auto rank = static_cast<uint64_t>(q * static_cast<double>(n));
  if (static_cast<double>(rank) < q * static_cast<double>(n)) ++rank;  // ceil
  if (rank == 0) rank = 1;
  uint64_t seen = h.underflow;
  if (seen >= rank) return -1;
  for (int i = 0; i < kBinCount; ++i) {
    seen += h.bins[static_cast<std::size_t>(i)];
    if (seen >= rank) return bin_upper_ns(i);
  }
  return kMaxTrackedNs;
}

}  // namespace cubed::shm
