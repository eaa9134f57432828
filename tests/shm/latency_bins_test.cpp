// The log-linear latency bins and percentiles, including values past 2^32 ns (a 32-bit
// latency bug printed -4,285,135,432 ns in cactus-rt: cactusdynamics/cactus-rt#148).
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include <cubed/shm/latency_bins.hpp>
#include <cubed/shm/layout.hpp>

namespace cubed::shm {
namespace {

void expect_in_bin(int64_t ns) {
  const int b = bin_of(ns);
  ASSERT_GE(b, 0) << ns;
  ASSERT_LT(b, kBinCount) << ns;
  EXPECT_LE(bin_lower_ns(b), ns);
  EXPECT_LT(ns, bin_upper_ns(b));
  const int64_t width = bin_upper_ns(b) - bin_lower_ns(b);
  if (ns >= kMinLogNs) EXPECT_LE(width * 16, bin_lower_ns(b)) << "bin wider than 6.25 % at " << ns;
  else EXPECT_EQ(width, 8);
}

TEST(LatencyBins, EdgesAreContiguousAndCoverTheRange) {
  EXPECT_EQ(kBinCount, 16 + 26 * 16);
  EXPECT_EQ(bin_lower_ns(0), 0);
  for (int i = 0; i + 1 < kBinCount; ++i) {
    EXPECT_EQ(bin_upper_ns(i), bin_lower_ns(i + 1)) << i;
    EXPECT_EQ(bin_of(bin_lower_ns(i)), i);
    EXPECT_EQ(bin_of(bin_upper_ns(i) - 1), i);
  }
  EXPECT_EQ(bin_upper_ns(kBinCount - 1), kMaxTrackedNs);
  EXPECT_EQ(bin_of(128), 16);
  EXPECT_EQ(bin_lower_ns(16), 128);
}

TEST(LatencyBins, EveryValueLiesInItsBin) {
  std::mt19937_64 rng(42);
  for (int k = 0; k < 200'000; ++k) {
    const int shift = static_cast<int>(rng() % 34);
    const auto ns = static_cast<int64_t>(rng() & ((uint64_t{1} << shift) - 1));
    expect_in_bin(ns);
  }
  for (int64_t ns = 0; ns < 5000; ++ns) expect_in_bin(ns);
}

TEST(LatencyBins, ValuesPastTwoToThe32) {
  const int64_t big = (int64_t{1} << 32) + 5;  // 4,294,967,301 ns: wraps negative in int32
  expect_in_bin(big);
  EXPECT_GE(bin_lower_ns(bin_of(big)), int64_t{1} << 32);
  expect_in_bin(4'285'135'432);
  expect_in_bin(kMaxTrackedNs - 1);
  EXPECT_EQ(bin_of(kMaxTrackedNs), kOverflowBin);
  EXPECT_EQ(bin_of(INT64_MAX), kOverflowBin);
  EXPECT_EQ(bin_of(-1), kUnderflowBin);
  EXPECT_EQ(bin_of(-4'285'135'432), kUnderflowBin);
}

TEST(LatencyBins, PercentilesOfAUniformDistribution) {
  BinCounts h;
  EXPECT_FALSE(percentile(h, 0.5).has_value());
  for (int64_t us = 1; us <= 1000; ++us) h.add(us * 1000);  // 1 µs .. 1 ms
  EXPECT_EQ(h.total(), 1000U);
  const auto check = [&](double q, int64_t truth) {
    const int64_t p = *percentile(h, q);
    EXPECT_GE(p, truth) << q;  // upper edge: never optimistic
    EXPECT_LE(static_cast<double>(p), static_cast<double>(truth) * 1.0625 + 8) << q;
  };
  check(0.5, 500'000);
  check(0.99, 990'000);
  check(0.999, 999'000);
  check(1.0, 1'000'000);
  check(0.0, 1000);
}

TEST(LatencyBins, PercentilesPastTwoToThe32AndOutOfRange) {
  BinCounts h;
  for (int k = 0; k < 990; ++k) h.add(5'000'000'000);  // 5 s, above 2^32 ns
  for (int k = 0; k < 10; ++k) h.add(10'000'000'000);  // 10 s, above 2^33: overflow
  EXPECT_EQ(h.overflow, 10U);
  const int64_t p50 = *percentile(h, 0.5);
  EXPECT_GE(p50, 5'000'000'000);
  EXPECT_LE(p50, 5'312'500'000);
  EXPECT_EQ(*percentile(h, 0.999), kMaxTrackedNs);
  BinCounts neg;
  neg.add(-4'285'135'432);
  neg.add(100);
  EXPECT_EQ(neg.underflow, 1U);
  EXPECT_EQ(*percentile(neg, 0.5), -1);
  EXPECT_EQ(*percentile(neg, 1.0), 104);
}

TEST(LatencyBins, SharedHistogramSnapshotMatchesPlainCounts) {
  LatencyHistogram shared;
  BinCounts plain;
  for (int64_t ns : {int64_t{-3}, int64_t{0}, int64_t{150}, int64_t{5'000'000}, int64_t{1} << 32, int64_t{1} << 40}) {
    shared.add(ns);
    plain.add(ns);
  }
  const BinCounts snap = shared.snapshot();
  EXPECT_EQ(snap.underflow, 1U);
  EXPECT_EQ(snap.overflow, 1U);
  EXPECT_EQ(snap.bins, plain.bins);
  EXPECT_EQ(snap.total(), 6U);
}

}  // namespace
}  // namespace cubed::shm
