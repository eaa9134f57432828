// JitterAccounting: metric derivation, lost edges, misses, windows and percentiles, with
// timestamps and intervals past 2^32 ns (the 32-bit bug of cactusdynamics/cactus-rt#148).
#include "rt/jitter.hpp"

#include <gtest/gtest.h>

namespace cubed::rt {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kBase = 5'000'000'000'000;  // ~83 min of uptime: far past 2^32 ns

CycleTimes cycle(int64_t edge, int64_t wakeup, int64_t bus_start, int64_t bus, int64_t total) {
  return CycleTimes{edge, edge + wakeup, edge + bus_start, edge + bus_start + bus, edge + total};
}

// A percentile from the bins is an upper bound at most 1/16 above the true value.
void expect_bin_bound(int64_t reported, int64_t truth) {
  EXPECT_GE(reported, truth);
  EXPECT_LE(reported, truth + truth / 16 + 8);
}

TEST(LostEdges, GapOfKPeriodsIsKMinusOneLost) {
  EXPECT_EQ(lost_edges_in_gap(5 * kMs, 5 * kMs), 0U);
  EXPECT_EQ(lost_edges_in_gap(10 * kMs, 5 * kMs), 1U);
  EXPECT_EQ(lost_edges_in_gap(15 * kMs, 5 * kMs), 2U);
  EXPECT_EQ(lost_edges_in_gap(7'400'000, 5 * kMs), 0U);  // late, not lost
  EXPECT_EQ(lost_edges_in_gap(7'600'000, 5 * kMs), 1U);
  EXPECT_EQ(lost_edges_in_gap(0, 5 * kMs), 0U);
  EXPECT_EQ(lost_edges_in_gap(-5 * kMs, 5 * kMs), 0U);
  EXPECT_EQ(lost_edges_in_gap(3600 * 1000 * kMs, 5 * kMs), 719'999U);  // an hour: > 2^32 ns
}

TEST(JitterAccounting, DerivesEveryMetricInInt64PastTwoToThe32) {
  JitterAccounting j(JitterParams{});
  const CycleVerdict first = j.record(cycle(kBase, 50'000, 60'000, 400'000, 700'000));
  EXPECT_FALSE(first.has_period);
  EXPECT_EQ(first.value_ns[shm::kWakeup], 50'000);
  EXPECT_EQ(first.value_ns[shm::kBus], 400'000);
  EXPECT_EQ(first.value_ns[shm::kProcessing], 650'000);
  EXPECT_EQ(first.value_ns[shm::kTotal], 700'000);
  EXPECT_FALSE(first.deadline_miss);
  EXPECT_EQ(j.since_start(shm::kPeriod).count, 0U);

  // A wake-up 4,285,135,432 ns late: the value cactus-rt printed as negative.
  const int64_t late = 4'285'135'432;
  const CycleVerdict v = j.record(cycle(kBase + 5 * kMs + 20'000, late, late + 10, 400'000, late + 500'000));
  EXPECT_TRUE(v.has_period);
  EXPECT_EQ(v.value_ns[shm::kPeriod], 5 * kMs + 20'000);
  EXPECT_EQ(v.value_ns[shm::kPeriodError], 20'000);
  EXPECT_EQ(v.value_ns[shm::kWakeup], late);
  EXPECT_EQ(v.value_ns[shm::kTotal], late + 500'000);
  EXPECT_TRUE(v.deadline_miss);
  EXPECT_TRUE(v.over_period);
  const shm::LatencySummary wake = j.since_start(shm::kWakeup);
  EXPECT_EQ(wake.max_ns, late);
  EXPECT_EQ(wake.min_ns, 50'000);
  EXPECT_EQ(wake.mean_ns, (late + 50'000) / 2);
  EXPECT_EQ(wake.count, 2U);
  expect_bin_bound(wake.p999_ns, late);
  EXPECT_EQ(j.counters().deadline_misses, 1U);
  EXPECT_EQ(j.counters().over_period, 1U);
}

TEST(JitterAccounting, EarlyEdgeGivesAbsolutePeriodError) {
  JitterAccounting j(JitterParams{});
  j.record(cycle(kBase, 0, 0, 0, 0));
  const CycleVerdict v = j.record(cycle(kBase + 4 * kMs, 0, 0, 0, 0));
  EXPECT_EQ(v.value_ns[shm::kPeriodError], 1 * kMs);
}

TEST(JitterAccounting, CountsLostEdgesAndBackwardsTimestamps) {
  JitterAccounting j(JitterParams{});
  j.record(cycle(kBase, 0, 0, 0, 100'000));
  EXPECT_EQ(j.record(cycle(kBase + 15 * kMs, 0, 0, 0, 100'000)).lost_edges, 2U);
  EXPECT_EQ(j.record(cycle(kBase + 20 * kMs, 0, 0, 0, 100'000)).lost_edges, 0U);
  const CycleVerdict back = j.record(cycle(kBase + 19 * kMs, 0, 0, 0, 100'000));
  EXPECT_TRUE(back.edge_not_after_previous);
  EXPECT_EQ(back.lost_edges, 0U);
  EXPECT_EQ(j.counters().missed_edges, 2U);
  EXPECT_EQ(j.counters().non_monotonic_edges, 1U);
  EXPECT_EQ(j.since_start(shm::kPeriod).min_ns, -1 * kMs);  // kept, visible, not hidden
}

TEST(JitterAccounting, DeadlineIsStrictlyGreaterThan) {
  JitterParams p;
  p.deadline_ns = 1 * kMs;
  JitterAccounting j(p);
  EXPECT_FALSE(j.record(cycle(kBase, 0, 0, 0, 1 * kMs)).deadline_miss);
  EXPECT_TRUE(j.record(cycle(kBase + 5 * kMs, 0, 0, 0, 1 * kMs + 1)).deadline_miss);
  EXPECT_EQ(j.counters().deadline_misses, 1U);
  EXPECT_EQ(j.counters().over_period, 0U);
}

TEST(JitterAccounting, PercentilesSinceStart) {
  JitterAccounting j(JitterParams{});
  // 1000 cycles: 990 with total 100 µs, 10 (1 %) with 900 µs.
  for (int i = 0; i < 1000; ++i) {
    const int64_t total = i % 100 == 99 ? 900'000 : 100'000;
    j.record(cycle(kBase + i * 5 * kMs, 10'000, 20'000, 300'000, total));
  }
  const shm::LatencySummary s = j.since_start(shm::kTotal);
  EXPECT_EQ(s.count, 1000U);
  EXPECT_EQ(s.min_ns, 100'000);
  EXPECT_EQ(s.max_ns, 900'000);
  EXPECT_EQ(s.mean_ns, 108'000);
  expect_bin_bound(s.p50_ns, 100'000);
  expect_bin_bound(s.p99_ns, 100'000);  // rank 990 is still a 100 µs sample
  expect_bin_bound(s.p999_ns, 900'000);
  EXPECT_EQ(j.since_start(shm::kPeriod).count, 999U);
  EXPECT_EQ(j.since_start(shm::kPeriodError).max_ns, 0);
}

// A constant signal: every percentile is that value, never the upper edge of its bin above it.
TEST(JitterAccounting, PercentilesNeverExceedTheMaximumOnAConstantSignal) {
  JitterAccounting j(JitterParams{});
  for (int i = 0; i < 500; ++i) j.record(cycle(kBase + i * 5 * kMs, 10'000, 20'000, 300'000, 5'000'000));
  const shm::LatencySummary s = j.since_start(shm::kTotal);
  ASSERT_EQ(s.max_ns, 5'000'000);
  EXPECT_EQ(s.min_ns, 5'000'000);
  for (int64_t p : {s.p50_ns, s.p99_ns, s.p999_ns}) EXPECT_EQ(p, 5'000'000);
  const shm::LatencySummary period = j.since_start(shm::kPeriod);
  ASSERT_GT(period.count, 0U);
  for (int64_t p : {period.p50_ns, period.p99_ns, period.p999_ns}) {
    EXPECT_LE(p, period.max_ns);
    EXPECT_GE(p, period.min_ns);
  }
}

TEST(JitterAccounting, LastSecondIsTheLastCompleteWindow) {
  JitterAccounting j(JitterParams{});
  int rolls = 0;
  // 2.5 s at 5 ms: total 100 µs during the first second, 300 µs during the second, 500 µs after.
  for (int i = 0; i < 500; ++i) {
    const int64_t total = i < 200 ? 100'000 : i < 400 ? 300'000 : 500'000;
    rolls += j.record(cycle(kBase + i * 5 * kMs, 0, 0, 0, total)).window_rolled ? 1 : 0;
    if (i == 199) {
      EXPECT_EQ(j.last_second(shm::kTotal).count, 0U) << "no window has closed yet";
    }
    if (i == 200) {
      EXPECT_EQ(j.last_second(shm::kTotal).count, 200U);
      EXPECT_EQ(j.last_second(shm::kTotal).max_ns, 100'000);
    }
  }
  EXPECT_EQ(rolls, 2);
  const shm::LatencySummary last = j.last_second(shm::kTotal);
  EXPECT_EQ(last.count, 200U);
  EXPECT_EQ(last.min_ns, 300'000);
  EXPECT_EQ(last.max_ns, 300'000);
  expect_bin_bound(last.p50_ns, 300'000);
  expect_bin_bound(last.p999_ns, 300'000);
  EXPECT_EQ(j.last_window_start_ns(), kBase + 1'000 * kMs);
  EXPECT_EQ(j.since_start(shm::kTotal).count, 500U);
  EXPECT_EQ(j.since_start(shm::kTotal).max_ns, 500'000);
}

TEST(JitterAccounting, AWindowWithoutCyclesLeavesLastSecondEmpty) {
  JitterAccounting j(JitterParams{});
  for (int i = 0; i < 300; ++i) j.record(cycle(kBase + i * 5 * kMs, 0, 0, 0, 100'000));
  ASSERT_EQ(j.last_second(shm::kTotal).count, 200U);
  // Then 3 s without an edge: the last complete second had no cycles at all.
  const CycleVerdict v = j.record(cycle(kBase + 4'500 * kMs, 0, 0, 0, 100'000));
  EXPECT_TRUE(v.window_rolled);
  EXPECT_EQ(v.lost_edges, 600U);  // a 3005 ms gap is 601 periods
  EXPECT_EQ(j.last_second(shm::kTotal).count, 0U);
  EXPECT_EQ(j.last_window_start_ns(), kBase + 3'000 * kMs);
}

TEST(JitterAccounting, FillsTheSegmentsStatsBlock) {
  JitterParams p;
  p.deadline_ns = 800'000;
  JitterAccounting j(p);
  for (int i = 0; i < 250; ++i) j.record(cycle(kBase + i * 10 * kMs, 1'000, 2'000, 3'000, 900'000));
  shm::Stats stats{};
  stats.counters.bus_errors = 7;  // the loop's own counter: left alone
  j.fill_stats(stats);
  EXPECT_EQ(stats.counters.bus_errors, 7U);
  EXPECT_EQ(stats.counters.missed_edges, 249U);  // every gap is 2 periods
  EXPECT_EQ(stats.counters.deadline_misses, 250U);
  EXPECT_EQ(stats.deadline_ns, 800'000);
  EXPECT_EQ(stats.since_start[shm::kBus].count, 250U);
  EXPECT_EQ(stats.since_start[shm::kBus].max_ns, 3'000);
  EXPECT_EQ(stats.last_second[shm::kTotal].count, 100U);
  EXPECT_EQ(stats.window_start_ns, uint64_t(kBase + 1'000 * kMs));
}

}  // namespace
}  // namespace cubed::rt
