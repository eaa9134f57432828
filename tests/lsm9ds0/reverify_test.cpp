// Faults in operation: a reverted register is caught by the rotating re-verification within
// one rotation (or, if it powered the die down, by the frozen-die check even sooner), counted, flagged, rewritten and recovered from; bus errors are counted and the
// driver recovers by itself, without a retry storm.
#include <gtest/gtest.h>

#include "driver_fixture.hpp"

namespace cubed::lsm9ds0::test {
namespace {

constexpr int kRotation = 2 * static_cast<int>(kConfigEntriesPerSensor);

TEST_F(DriverTest, RevertedRegisterIsCaughtWithinOneRotationRewrittenAndRecovered) {
  ASSERT_EQ(start_error(driver), "");
  for (int c = 0; c < 5; ++c) ASSERT_TRUE(cycle().sensor[1].ok);
  bus.die(1, Die::accel).revert(0x20);  // brown-out of CTRL_REG1_XM: accelerometer powered down
  ASSERT_EQ(bus.die(1, Die::accel).odr_hz(), 0.0);

  int caught_at = -1;
  BurstResult r;
  for (int c = 0; c < kRotation; ++c) {
    r = cycle();
    if (r.register_mismatch) {
      caught_at = c;
      break;
    }
  }
  ASSERT_GE(caught_at, 0) << "not caught within one rotation of " << kRotation << " cycles";
  EXPECT_FALSE(r.sensor[1].ok);
  EXPECT_TRUE(r.sensor[0].ok) << "the other sensor is unaffected";
  EXPECT_TRUE(r.reconfigured);
  EXPECT_GT(r.transfers, 1u) << "the rewrite costs extra transfers on this cycle only";
  EXPECT_EQ(driver.counters().register_mismatches, 1u);
  EXPECT_EQ(driver.counters().reconfigurations, 1u);
  EXPECT_EQ(bus.die(1, Die::accel).reg(0x20), 0x8F) << "rewritten";
  EXPECT_EQ(driver.last_fault().kind, DriverFault::Kind::mismatch);
  EXPECT_EQ(describe(driver.last_fault(), bus.name()),
            "fake 0x1e (sensor 2 accel/mag): CTRL_REG1_XM (0x20) read 0x07, expected 0x8f (checked bits 0xff)");

  r = cycle();
  EXPECT_EQ(r.transfers, 5u) << "the cycle's 4 + 1 again";
  EXPECT_TRUE(r.sensor[1].accel_fresh);
  EXPECT_TRUE(r.sensor[1].ok) << "ok again after a conversion made with the verified configuration";
}

TEST_F(DriverTest, AfterARewriteOnlyANewConversionMakesTheSensorOkAgain) {
  ASSERT_EQ(start_error(driver), "");
  bus.die(1, Die::accel).revert(0x21);  // CTRL_REG2_XM: anti-alias 773 Hz, data keeps flowing
  BurstResult r;
  for (int c = 0; c < kRotation && !r.register_mismatch; ++c) r = cycle();
  ASSERT_TRUE(r.register_mismatch);
  bus.die(1, Die::accel).freeze_output(true);  // no conversion after the rewrite yet
  r = cycle();
  EXPECT_FALSE(r.sensor[1].accel_fresh);
  EXPECT_FALSE(r.sensor[1].ok) << "the outputs still hold a conversion from before the rewrite";
  bus.die(1, Die::accel).freeze_output(false);
  r = cycle();
  EXPECT_TRUE(r.sensor[1].ok);
}

TEST_F(DriverTest, NeverOkWhileAStuckRegisterCannotBeRewritten) {
  ASSERT_EQ(start_error(driver), "");
  bus.die(0, Die::gyro).set_stuck(0x23, true);
  bus.die(0, Die::gyro).revert(0x23);  // CTRL_REG4_G: BDU lost and cannot be restored
  for (int c = 0; c < kRotation; ++c) cycle();
  for (int c = 0; c < 200; ++c) ASSERT_FALSE(cycle().sensor[0].ok) << c;
  const uint64_t tries = driver.counters().reconfigurations;
  EXPECT_GE(tries, 2u);
  EXPECT_LE(tries, 2u + 200u / params.recovery_interval_cycles) << "retries are rate-limited";
  bus.die(0, Die::gyro).set_stuck(0x23, false);
  bool back = false;
  for (int c = 0; c < 3 * static_cast<int>(params.recovery_interval_cycles) && !back; ++c) back = cycle().sensor[0].ok;
  EXPECT_TRUE(back);
}

TEST_F(DriverTest, BusErrorsAreCountedAndRecoveredWithoutARetryStorm) {
  ASSERT_EQ(start_error(driver), "");
  cycle();
  bus.fail_next_transfers(3, EIO);
  BurstResult r = cycle();
  EXPECT_EQ(r.error, -EIO);
  EXPECT_FALSE(r.sensor[0].ok);
  EXPECT_FALSE(r.sensor[1].ok);
  EXPECT_EQ(driver.counters().bus_errors, 1u);

  r = cycle();  // first recovery attempt on the next cycle: fails (2nd injected error)
  EXPECT_FALSE(r.sensor[0].ok);
  const uint64_t t0 = bus.transfers();
  for (uint32_t c = 0; c + 1 < params.recovery_interval_cycles; ++c) {
    r = cycle();
    EXPECT_EQ(r.error, -EIO);
    EXPECT_FALSE(r.sensor[0].ok || r.sensor[1].ok);
  }
  EXPECT_EQ(bus.transfers(), t0) << "no bus traffic between rate-limited attempts";
  r = cycle();  // second attempt: fails (3rd injected error)
  EXPECT_FALSE(r.sensor[0].ok);
  for (uint32_t c = 0; c + 1 < params.recovery_interval_cycles; ++c) cycle();
  r = cycle();  // third attempt: the bus works again
  EXPECT_EQ(r.error, 0);
  EXPECT_TRUE(r.sensor[0].ok);
  EXPECT_TRUE(r.sensor[1].ok);
  EXPECT_EQ(driver.counters().bus_errors, 3u);
  EXPECT_EQ(driver.counters().reconfigurations, 0u) << "registers survived: verified, not rewritten";
  EXPECT_EQ(cycle().transfers, 5u);
}

// The chips convert on while the bus is down, unread, so after the recovery their outputs hold
// "new" conversions from before it. A die the recovery had to rewrite made those under the
// wrong configuration: its sensor is ok only from the next burst, whose data it converted after.
TEST_F(DriverTest, ADieRewrittenByTheBusRecoveryIsNotOkOnTheConversionItHeldFromBefore) {
  ASSERT_EQ(start_error(driver), "");
  ASSERT_TRUE(cycle().sensor[1].ok);
  bus.fail_next_transfers(1, EIO);
  ASSERT_EQ(cycle().error, -EIO);
  bus.die(1, Die::gyro).revert(0x23);  // CTRL_REG4_G back to 0x00 (BDU off) while the bus was down
  const BurstResult r = cycle();      // the recovery, then the burst
  EXPECT_EQ(r.error, 0);
  EXPECT_TRUE(r.reconfigured);
  EXPECT_EQ(driver.counters().reconfigurations, 1u);
  EXPECT_TRUE(r.sensor[1].gyro_fresh) << "the conversion it held, from before the rewrite";
  EXPECT_FALSE(r.sensor[1].ok);
  EXPECT_TRUE(r.sensor[0].ok) << "verified as it was: its data are its configuration's";
  EXPECT_EQ(bus.die(1, Die::gyro).reg(0x23), 0x80);
  // Back once a burst has a new conversion from both dies (the long recovery cycle may leave
  // the next burst too soon for one of the accelerometer's).
  bool back = false;
  for (int c = 0; c < 3 && !back; ++c) back = cycle().sensor[1].ok;
  EXPECT_TRUE(back);
}

TEST_F(DriverTest, UnpluggedChipIsNackedThenReconfiguredAfterPowerReturns) {
  ASSERT_EQ(start_error(driver), "");
  cycle();
  bus.set_nack(0x6A, true);
  bus.set_nack(0x1E, true);
  BurstResult r = cycle();
  EXPECT_EQ(r.error, -EREMOTEIO) << "i2c-bcm2835's errno for a NACK";
  EXPECT_GE(driver.counters().nacks, 1u);
  for (int c = 0; c < 50; ++c) EXPECT_FALSE(cycle().sensor[1].ok);
  // Plugged back in: power-on register values.
  bus.die(1, Die::gyro).reset();
  bus.die(1, Die::accel).reset();
  bus.set_nack(0x6A, false);
  bus.set_nack(0x1E, false);
  bool back = false;
  for (int c = 0; c < 2 * static_cast<int>(params.recovery_interval_cycles) && !back; ++c) back = cycle().sensor[1].ok;
  EXPECT_TRUE(back);
  EXPECT_EQ(driver.counters().reconfigurations, 2u) << "both dies of sensor 2 rewritten";
  EXPECT_EQ(bus.die(1, Die::accel).reg(0x20), 0x8F);
  EXPECT_EQ(bus.die(1, Die::gyro).reg(0x20), 0xBF);
  EXPECT_LT(driver.counters().nacks, 10u) << "attempts are rate-limited";
}

// A brown-out resets a whole chip without a bus error: both dies come back powered down. With
// the rotation slowed to once a second (as config/cubed.toml ships it), the frozen-die check
// still finds and rewrites the lost configuration within stale_limit_cycles.
TEST(DriverBrownOut, ResetChipIsFoundByItsFrozenDiesWellBeforeTheRotation) {
  TestSource source;
  VirtualClock clock{0};
  Params params;
  params.reverify_every_cycles = 200;
  FakeLsm9ds0Bus bus{source, clock, params, virtual_time_options(hw::I2cAdapterModel::bcm2835)};
  Lsm9ds0Pair driver{bus, params};
  int64_t k = 0;
  auto cycle = [&] {
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    return driver.read_burst();
  };
  driver.start();
  for (int c = 0; c < 5; ++c) ASSERT_TRUE(cycle().sensor[1].ok);

  bus.die(1, Die::gyro).reset();
  bus.die(1, Die::accel).reset();
  int rewritten_at = -1;
  for (int c = 0; c < 20 && rewritten_at < 0; ++c) {
    const BurstResult r = cycle();
    EXPECT_FALSE(r.sensor[1].ok && r.sensor[1].accel_fresh)
        << "cycle " << c << ": a reset chip never delivers a fresh, ok sample";
    if (r.reconfigured) rewritten_at = c;
  }
  ASSERT_GE(rewritten_at, 0) << "reset chip not reconfigured within 20 cycles";
  EXPECT_LE(rewritten_at, static_cast<int>(params.stale_limit_cycles));
  EXPECT_GE(driver.counters().register_mismatches, 1u);
  EXPECT_EQ(bus.die(1, Die::accel).reg(0x20), 0x8F);
  EXPECT_EQ(bus.die(1, Die::gyro).reg(0x20), 0xBF);
  bool back = false;
  for (int c = 0; c < 10 && !back; ++c) back = cycle().sensor[1].ok;
  EXPECT_TRUE(back) << "ok again once both dies convert with the restored configuration";

  // A die that is configured right but frozen is verified once, not on every cycle.
  const uint64_t transfers_before = bus.transfers();
  bus.die(0, Die::gyro).freeze_output(true);
  for (int c = 0; c < 30; ++c) cycle();
  // 30 cycles of 4 transfers, 1 in 200 with the re-verified register, and one verify.
  EXPECT_LE(bus.transfers() - transfers_before, 30u * 4 + 1 + 1) << "one extra verify per frozen episode";
  EXPECT_EQ(driver.counters().reconfigurations, 2u) << "nothing rewritten for a merely frozen die";
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
