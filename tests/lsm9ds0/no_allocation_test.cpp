// read_burst() is on the real-time path: it must not allocate, in normal cycles or while it
// handles faults (re-verification, rewrite, bus errors, recovery). Counts every allocation of
// this thread while the loop runs (tests/support/alloc_counter).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"
#include "driver_fixture.hpp"

namespace cubed::lsm9ds0::test {
namespace {

TEST_F(DriverTest, ReadBurstNeverAllocatesEvenWhileHandlingFaults) {
  ASSERT_EQ(start_error(driver), "");
  uint64_t ok_cycles = 0;
  cubed::test::reset_allocation_counts();
  cubed::test::count_allocations_on_this_thread(true);
  for (int c = 0; c < 3000; ++c) {
    if (c == 500) bus.die(1, Die::accel).revert(0x21);
    if (c == 1000) bus.fail_next_transfers(2, EIO);
    if (c == 1500) bus.set_nack(0x6B, true);
    if (c == 1600) bus.set_nack(0x6B, false);
    if (c == 2000) bus.die(0, Die::gyro).freeze_output(true);
    if (c == 2010) bus.die(0, Die::gyro).freeze_output(false);
    const BurstResult r = cycle();
    ok_cycles += r.sensor[0].ok && r.sensor[1].ok;
  }
  cubed::test::count_allocations_on_this_thread(false);
  EXPECT_EQ(cubed::test::allocation_counts().total_allocations(), 0u);
  // The faults happened and were recovered from (otherwise this test proves nothing).
  EXPECT_GE(driver.counters().register_mismatches, 1u);
  EXPECT_GE(driver.counters().bus_errors, 3u);
  EXPECT_GE(driver.counters().stale_samples, 4u);
  EXPECT_GT(ok_cycles, 2500u);
  EXPECT_TRUE(cycle().sensor[0].ok);
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
