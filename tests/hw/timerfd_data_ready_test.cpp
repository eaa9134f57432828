// The fake data-ready: edges on k·period, stamped with the kernel's schedule, skipped edges
// counted after a stall, and a timeout when edges are dropped. Only loose timing bounds: CI is
// a loaded 2-core machine.
#include "hw/timerfd_data_ready.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include <cubed/shm/clock.hpp>

namespace cubed::hw {
namespace {

constexpr int64_t kPeriod = 5'000'000;
constexpr int64_t kLongWait = 2'000'000'000;  // far longer than any edge takes, even loaded

// Fault injection and the level model, as the tests ask for them.
TimerfdDataReadyOptions dropping(double fraction, uint32_t every_nth, uint64_t seed = 1) {
  TimerfdDataReadyOptions o;
  o.drop_fraction = fraction;
  o.drop_every_nth = every_nth;
  o.drop_seed = seed;
  return o;
}
TimerfdDataReadyOptions level(const int64_t& read_ns, uint32_t every_nth = 0) {
  TimerfdDataReadyOptions o = dropping(0.0, every_nth);
  o.data_read_ns = [&read_ns] { return read_ns; };
  return o;
}

TEST(TimerfdDataReady, TheGridIsHalfAMillisecondOffWholePeriods) {
  EXPECT_EQ(TimerfdDataReady::grid_phase_ns(kPeriod), 500'000);
  EXPECT_EQ(TimerfdDataReady::grid_point_at_or_before(10'500'000, kPeriod), 10'500'000);
  EXPECT_EQ(TimerfdDataReady::grid_point_at_or_before(10'499'999, kPeriod), 5'500'000);
  EXPECT_EQ(TimerfdDataReady::grid_point_at_or_before(15'499'999, kPeriod), 10'500'000);
  EXPECT_EQ(TimerfdDataReady::grid_phase_ns(400'000), 100'000) << "a period shorter than the phase";
}

TEST(TimerfdDataReady, EdgesFallOnTheGridFromTheSchedule) {
  TimerfdDataReady dr(kPeriod);
  EXPECT_STREQ(dr.name(), "timerfd 5000 us");
  int64_t previous = 0;
  for (int i = 0; i < 20; ++i) {
    const Edge e = dr.wait(kLongWait);
    ASSERT_EQ(e.kind, Edge::Kind::edge);
    EXPECT_EQ((e.edge_time_ns - TimerfdDataReady::kGridPhaseNs) % kPeriod, 0) << "edge " << i << " at " << e.edge_time_ns;
    EXPECT_LE(e.edge_time_ns, shm::monotonic_ns()) << "stamped with the schedule, not a future time";
    if (previous != 0) {
      // The next edge is exactly (skipped + 1) periods later: no drift, whatever the wake-up.
      EXPECT_EQ(e.edge_time_ns - previous, int64_t{e.skipped + 1} * kPeriod);
    }
    previous = e.edge_time_ns;
  }
}

TEST(TimerfdDataReady, StallCountsSkippedEdgesAndReturnsTheNewest) {
  TimerfdDataReady dr(kPeriod);
  const Edge first = dr.wait(kLongWait);
  ASSERT_EQ(first.kind, Edge::Kind::edge);
  std::this_thread::sleep_for(std::chrono::milliseconds(23));  // ≥ 4 more expirations
  const int64_t woke = shm::monotonic_ns();
  const Edge e = dr.wait(kLongWait);
  ASSERT_EQ(e.kind, Edge::Kind::edge);
  EXPECT_GE(e.skipped, 3u);
  EXPECT_EQ(e.edge_time_ns - first.edge_time_ns, int64_t{e.skipped + 1} * kPeriod);
  EXPECT_LE(e.edge_time_ns, woke) << "the newest expiry had already passed when we woke";
  EXPECT_GT(e.edge_time_ns, woke - kPeriod);
}

TEST(TimerfdDataReady, AllEdgesDroppedTimesOut) {
  TimerfdDataReady dr(kPeriod, dropping(0.0, 1));  // swallow every edge
  const int64_t t0 = shm::monotonic_ns();
  const Edge e = dr.wait(30'000'000);
  EXPECT_EQ(e.kind, Edge::Kind::timeout);
  EXPECT_GE(e.edge_time_ns - t0, 30'000'000);
  EXPECT_GE(e.edge_time_ns, t0);
}

TEST(TimerfdDataReady, EveryOtherEdgeDroppedLeavesTheOddOnes) {
  TimerfdDataReady dr(kPeriod, dropping(0.0, 2));
  for (int i = 0; i < 10; ++i) {
    const Edge e = dr.wait(kLongWait);
    ASSERT_EQ(e.kind, Edge::Kind::edge);
    const int64_t k = (e.edge_time_ns - dr.edge_time_ns(1)) / kPeriod + 1;
    EXPECT_EQ(k % 2, 1) << "edge " << k << " should have been dropped";
  }
}

TEST(TimerfdDataReady, RandomDropsLoseAboutTheGivenFractionDeterministically) {
  // 1 ms period: 400 edges in 0.4 s. The pattern depends on the seed only.
  constexpr int64_t kFast = 1'000'000;
  TimerfdDataReady a(kFast, dropping(0.1, 0, 7));
  uint64_t edges = 0, lost = 0;
  // The gap before the first edge counts too: a first wait that came late reads several
  // expirations, and drops among them precede the edge it returns.
  int64_t previous = a.edge_time_ns(1) - kFast;
  // A wait that came late reads several expirations at once; a drop among them after the one
  // it returns is counted now but is a gap only before the next edge: take edges until every
  // drop counted so far lies behind one (a few at most).
  uint64_t extra = 0;
  while (edges < 400 || (lost < a.dropped() && extra++ < 10)) {
    const Edge e = a.wait(kLongWait);
    ASSERT_EQ(e.kind, Edge::Kind::edge);
    lost += static_cast<uint64_t>((e.edge_time_ns - previous) / kFast - 1 - e.skipped);
    previous = e.edge_time_ns;
    ++edges;
  }
  EXPECT_EQ(lost, a.dropped()) << "every dropped edge is a gap in the edge times";
  const double fraction = static_cast<double>(a.dropped()) / static_cast<double>(edges + a.dropped());
  std::printf("dropped %llu of %llu edges (%.3f, asked 0.1)\n", static_cast<unsigned long long>(a.dropped()),
              static_cast<unsigned long long>(edges + a.dropped()), fraction);
  EXPECT_GT(fraction, 0.05);  // binomial(440, 0.1): sd 0.014, so 3.5 sd either side
  EXPECT_LT(fraction, 0.15);
  EXPECT_THROW(TimerfdDataReady(kFast, dropping(1.5, 0)), std::invalid_argument);
}

TEST(TimerfdDataReady, ASpentTimeoutStillTakesAQueuedEdge) {
  TimerfdDataReady dr(kPeriod);
  ASSERT_EQ(dr.wait(kLongWait).kind, Edge::Kind::edge);
  std::this_thread::sleep_for(std::chrono::milliseconds(7));  // the next expiry has passed
  EXPECT_EQ(dr.wait(0).kind, Edge::Kind::edge);
}

// The level model: the line rises at a conversion only from low, and falls when the host reads.
TEST(TimerfdDataReady, LevelModelALostInterruptMeansNoEdgeUntilTheDataAreRead) {
  int64_t read_ns = 0;
  TimerfdDataReady dr(kPeriod, level(read_ns, 3));
  // Edges 1 and 2 arrive (each read at once, as the loop does); edge 3's interrupt is lost.
  for (uint64_t k = 1; k <= 2; ++k) {
    const Edge e = dr.wait(kLongWait);
    ASSERT_EQ(e.kind, Edge::Kind::edge);
    EXPECT_EQ(e.edge_time_ns, dr.edge_time_ns(k));
    read_ns = shm::monotonic_ns();
  }
  // Unread since edge 3, the level stays high through conversions 4, 5, ...: no edge at all.
  const Edge none = dr.wait(4 * kPeriod);
  ASSERT_EQ(none.kind, Edge::Kind::timeout);
  EXPECT_GE(dr.no_edge_conversions(), 2u);
  EXPECT_EQ(dr.dropped(), 1u);
  // The poll reads the data: the next conversion rises again, one period later at most.
  read_ns = shm::monotonic_ns();
  const Edge next = dr.wait(kLongWait);
  ASSERT_EQ(next.kind, Edge::Kind::edge);
  EXPECT_GT(next.edge_time_ns, read_ns);
  EXPECT_LE(next.edge_time_ns, read_ns + kPeriod);
  EXPECT_EQ(next.skipped, 0u);
}

TEST(TimerfdDataReady, LevelModelALateHostGetsTheOneQueuedEdgeWithItsTime) {
  int64_t read_ns = 0;
  TimerfdDataReady dr(kPeriod, level(read_ns));
  const Edge first = dr.wait(kLongWait);
  ASSERT_EQ(first.kind, Edge::Kind::edge);
  read_ns = shm::monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(23));  // late: 4 or more conversions
  const Edge late = dr.wait(kLongWait);
  ASSERT_EQ(late.kind, Edge::Kind::edge);
  // The conversion after the read raised the line; the later ones found it high.
  EXPECT_EQ(late.edge_time_ns, first.edge_time_ns + kPeriod);
  EXPECT_EQ(late.skipped, 0u);
  EXPECT_GE(dr.no_edge_conversions(), 3u);
}

// A delayed interrupt: the edge reaches the waiter delay_ns after its conversion, stamped
// with the conversion's time; a wait that gives up before then times out without it, and the
// next wait gets it.
TEST(TimerfdDataReady, ADelayedEdgeArrivesLateWithItsConversionsTime) {
  TimerfdDataReadyOptions o;
  o.delay_every_nth = 2;
  o.delay_ns = 3'000'000;
  TimerfdDataReady dr(kPeriod, o);
  Edge e = dr.wait(kLongWait);
  ASSERT_EQ(e.kind, Edge::Kind::edge);
  ASSERT_EQ(e.edge_time_ns, dr.edge_time_ns(1));
  // Edge 2 is delayed: a wait until 1 ms after its conversion sees nothing.
  e = dr.wait(dr.edge_time_ns(2) + 1'000'000 - shm::monotonic_ns());
  if (shm::monotonic_ns() < dr.edge_time_ns(2) + o.delay_ns) {  // not stalled past the delay meanwhile
    EXPECT_EQ(e.kind, Edge::Kind::timeout);
    e = dr.wait(kLongWait);
  }
  ASSERT_EQ(e.kind, Edge::Kind::edge);
  EXPECT_EQ(e.edge_time_ns, dr.edge_time_ns(2)) << "its own conversion's time";
  EXPECT_GE(shm::monotonic_ns(), dr.edge_time_ns(2) + o.delay_ns) << "not before its delay";
  EXPECT_EQ(dr.delayed(), 1u);
  e = dr.wait(kLongWait);
  ASSERT_EQ(e.kind, Edge::Kind::edge);
  EXPECT_EQ(e.edge_time_ns, dr.edge_time_ns(3) + int64_t{e.skipped} * kPeriod);
  o.delay_ns = kPeriod;
  EXPECT_THROW(TimerfdDataReady(kPeriod, o), std::invalid_argument) << "a delay of a whole period";
}

TEST(TimerfdDataReady, SlowPeriodTimesOut) {
  TimerfdDataReady dr(1'000'000'000);
  const Edge e = dr.wait(10'000'000);
  // The first edge is at the next whole second: a 10 ms wait usually times out, but may not
  // if we started within 10 ms of one.
  if (e.kind == Edge::Kind::edge) {
    EXPECT_EQ(e.edge_time_ns % 1'000'000'000, 0);
  } else {
    EXPECT_EQ(e.kind, Edge::Kind::timeout);
  }
  EXPECT_THROW(TimerfdDataReady(0), std::invalid_argument);
}

}  // namespace
}  // namespace cubed::hw
