// A burst whose transfers did not all happen: no die's data (and no re-verified register) from
// last cycle's buffer may pass for this cycle's. Two ways it happens: the controller ends a transfer part-way
// and i2c-dev reports the count of messages it did (a bus error, counted as one), and a bus
// that leaves a read unwritten without saying so (the buffer's STATUS then reads "no new data").
#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>
#include <span>

#include "driver_fixture.hpp"

namespace cubed::lsm9ds0::test {
namespace {

// One burst per die under the Pi's plan: transfer d of a cycle is die d (s1 accel, s1 gyro,
// s2 accel, s2 gyro), each a write of the sub-address and a 7-byte read.
TEST_F(DriverTest, ATransferTheControllerEndedPartWayIsABusErrorNotLastCyclesSample) {
  ASSERT_EQ(start_error(driver), "");
  const BurstResult good = cycle();
  ASSERT_EQ(good.error, 0);
  ASSERT_TRUE(good.sensor[0].ok && good.sensor[0].accel_fresh) << "the cycle before is a good one";
  for (std::size_t run = 0; run < 2; ++run) {
    SCOPED_TRACE(testing::Message() << "the controller did " << run << " of the 2 messages");
    Lsm9ds0Pair d(bus, params);
    ASSERT_EQ(start_error(d), "");
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    ASSERT_EQ(d.read_burst().error, 0);
    const uint64_t errors_before = d.counters().bus_errors;
    bus.short_next_transfers(1, run);  // sensor 1's accelerometer: its read never happens
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    const BurstResult r = d.read_burst();
    EXPECT_EQ(r.error, -EIO);
    EXPECT_EQ(d.counters().bus_errors, errors_before + 1);
    for (unsigned s = 0; s < 2; ++s) {
      EXPECT_FALSE(r.sensor[s].ok) << "sensor " << s + 1;
      EXPECT_FALSE(r.sensor[s].accel_fresh || r.sensor[s].gyro_fresh) << "sensor " << s + 1;
    }
  }
}

class CombinedPlanDriverTest : public DriverTest {
 protected:
  CombinedPlanDriverTest() : DriverTest(hw::I2cAdapterModel::generic) {}
};

// The whole burst in one transfer (10 messages with the re-verified register): the controller
// stops after sensor 2's accelerometer; sensor 2's gyro and the register are never read.
TEST_F(CombinedPlanDriverTest, AShortCombinedBurstIsABusError) {
  ASSERT_EQ(start_error(driver), "");
  ASSERT_EQ(driver.transfer_plan(), hw::I2cTransferPlan::combined);
  ASSERT_EQ(cycle().error, 0);
  bus.short_next_transfers(1, 6);
  const BurstResult r = cycle();
  EXPECT_EQ(r.error, -EIO);
  EXPECT_EQ(driver.counters().bus_errors, 1u);
  EXPECT_FALSE(r.sensor[0].ok || r.sensor[1].ok);
  EXPECT_FALSE(r.sensor[1].gyro_fresh);
}

// A bus that, for one transfer, runs only the write (the sub-address) and still says 0.
class ReadLosingBus final : public hw::I2cBus {
 public:
  explicit ReadLosingBus(hw::I2cBus& inner) : inner_(inner) {}
  // The transfer `index` calls from now loses its read.
  void lose_read_of_transfer(int index) noexcept { countdown_ = index; }
  int transfer(std::span<hw::I2cMessage> m) noexcept override {
    if (countdown_ < 0 || countdown_-- > 0) return inner_.transfer(m);
    return inner_.transfer(m.first(1));
  }
  const char* name() const noexcept override { return inner_.name(); }
  const char* adapter_name() const noexcept override { return inner_.adapter_name(); }

 private:
  hw::I2cBus& inner_;
  int countdown_ = -1;
};

TEST_F(DriverTest, ADieWhoseReadNeverHappenedIsNotFreshFromLastCyclesStatus) {
  ReadLosingBus losing(bus);
  params.reverify_every_cycles = 1000;  // four transfers a cycle, one per die
  Lsm9ds0Pair d(losing, params);
  ASSERT_EQ(start_error(d), "");
  const auto run_cycle = [&] {
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    return d.read_burst();
  };
  for (int die = 0; die < 4; ++die) {
    SCOPED_TRACE(testing::Message() << "die " << die << " of the burst");
    const BurstResult before = run_cycle();
    ASSERT_TRUE(before.sensor[0].accel_fresh && before.sensor[0].gyro_fresh && before.sensor[1].accel_fresh &&
                before.sensor[1].gyro_fresh)
        << "every die fresh in the cycle before";
    losing.lose_read_of_transfer(die);
    const BurstResult r = run_cycle();
    ASSERT_EQ(r.transfers, 4u);
    const bool fresh[4] = {r.sensor[0].accel_fresh, r.sensor[0].gyro_fresh, r.sensor[1].accel_fresh,
                           r.sensor[1].gyro_fresh};
    for (int other = 0; other < 4; ++other)
      EXPECT_EQ(fresh[other], other != die) << "die " << other << (other == die ? " was never read" : " was read");
  }
}

// The re-verified register's read lost the same way, every cycle of a whole rotation (the
// fixture re-verifies every cycle, the register last): never taken as verified, whatever the
// register read before it held.
TEST_F(DriverTest, AReverifiedRegisterWhoseReadNeverHappenedIsNeverVerified) {
  ReadLosingBus losing(bus);
  Lsm9ds0Pair d(losing, params);
  ASSERT_EQ(start_error(d), "");
  ASSERT_EQ(params.reverify_every_cycles, 1u);
  for (std::size_t slot = 0; slot < 2 * kConfigEntriesPerSensor; ++slot) {
    losing.lose_read_of_transfer(4);
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    const BurstResult r = d.read_burst();
    EXPECT_TRUE(r.register_mismatch) << "slot " << slot << ": "
                                     << config_table(static_cast<unsigned>(slot / kConfigEntriesPerSensor))
                                            [slot % kConfigEntriesPerSensor].name;
  }
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
