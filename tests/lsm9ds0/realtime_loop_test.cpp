// The sensor path as the service runs it in CI: timerfd data-ready edges on k·5 ms, the fake
// chips behind the Pi 4's adapter rules on CLOCK_MONOTONIC spending real 400 kHz bus time and
// each transfer's overhead, the production driver. Sensor 1's
// accelerometer converts on the same instants as the edges, so every burst after an edge must
// find fresh data there. Loose bounds only: CI is a loaded 2-core machine.
#include <gtest/gtest.h>

#include <cubed/shm/clock.hpp>
#include "hw/timerfd_data_ready.hpp"
#include "lsm9ds0/clock.hpp"
#include "lsm9ds0/driver.hpp"
#include "sim/fake_bus.hpp"
#include "test_source.hpp"

namespace cubed::lsm9ds0::test {
namespace {

TEST(RealtimeLoop, EveryEdgeGivesOneBurstWithFreshDataFromSensorOnesAccelerometer) {
  constexpr int64_t kPeriod = 5'000'000;
  TestSource source;  // sensor 1's accelerometer converts on the data-ready's grid
  source.state(0, Die::accel).phase_ns = hw::TimerfdDataReady::grid_phase_ns(kPeriod);
  source.state(1, Die::accel).phase_ns = 1'111'111;
  MonotonicClock clock;
  Params params;
  FakeLsm9ds0Bus bus(source, clock, params);
  Lsm9ds0Pair driver(bus, params);
  driver.start();
  hw::TimerfdDataReady data_ready(kPeriod);

  int cycles = 0, clock_die_fresh = 0, all_fresh = 0;
  int64_t max_burst_ns = 0;
  for (int i = 0; i < 200; ++i) {
    const hw::Edge e = data_ready.wait(2 * kPeriod);
    if (e.kind != hw::Edge::Kind::edge) continue;  // a loaded machine may miss some
    const uint64_t before = bus.transfers();
    const int64_t t0 = shm::monotonic_ns();
    const BurstResult r = driver.read_burst();
    max_burst_ns = std::max(max_burst_ns, shm::monotonic_ns() - t0);
    ++cycles;
    ASSERT_EQ(bus.transfers() - before, 5u) << "the Pi 4's adapter: 4 dies and the re-verified register";
    ASSERT_EQ(r.error, 0);
    EXPECT_TRUE(r.sensor[0].ok && r.sensor[1].ok) << "cycle " << i;  // stale ≠ not ok
    clock_die_fresh += r.sensor[0].accel_fresh;
    all_fresh += r.sensor[0].accel_fresh && r.sensor[0].gyro_fresh && r.sensor[1].accel_fresh &&
                 r.sensor[1].gyro_fresh;
    // An edge is never before the data it announces: the index at the edge time is that edge's.
    EXPECT_EQ((e.edge_time_ns - hw::TimerfdDataReady::grid_phase_ns(kPeriod)) % kPeriod, 0);
  }
  EXPECT_GT(cycles, 150);
  EXPECT_EQ(clock_die_fresh, cycles) << "the edge announces sensor 1's accelerometer conversion";
  // The other dies convert at least once per 5 ms, but a late wake-up shortens the gap to the
  // next burst below a gyro period (2.6 ms), so on a loaded machine only most cycles see them.
  EXPECT_GT(all_fresh, cycles / 2);
  // 4 × 232.5 µs + 97.5 µs on the wire at 400 kHz, and 5 × the transfer overhead.
  EXPECT_GE(max_burst_ns, 1'027'500 + 5 * bus.options().transfer_overhead_ns) << "the burst spends its bus time";
  EXPECT_EQ(driver.counters().bus_errors, 0u);
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
