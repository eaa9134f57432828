// The fake chip's own register semantics: the driver's tests are only as good as this model.
#include <gtest/gtest.h>

#include <cerrno>
#include <vector>

#include "hw/i2c_timing.hpp"
#include "sim/fake_bus.hpp"
#include "test_source.hpp"

namespace cubed::lsm9ds0::test {
namespace {

class FakeBusTest : public ::testing::Test {
 protected:
  // write [sub, data...] then optionally read n bytes, as one transaction.
  int xfer(uint16_t addr, std::vector<uint8_t> w, std::size_t read_n = 0) {
    wbuf = std::move(w);
    rbuf.assign(read_n, 0xEE);
    hw::I2cMessage m[2] = {{addr, 0, static_cast<uint16_t>(wbuf.size()), wbuf.data()},
                           {addr, hw::I2cMessage::kRead, static_cast<uint16_t>(read_n), rbuf.data()}};
    return bus.transfer({m, read_n ? 2u : 1u});
  }
  uint8_t read1(uint16_t addr, uint8_t reg) {
    EXPECT_EQ(xfer(addr, {reg}, 1), 0);
    return rbuf[0];
  }

  TestSource source;
  VirtualClock clock{0};
  FakeLsm9ds0Bus bus{source, clock, Params{}, FakeBusOptions{false}};
  std::vector<uint8_t> wbuf, rbuf;
};

TEST_F(FakeBusTest, WhoAmIAndResetValues) {
  EXPECT_EQ(read1(0x6B, 0x0F), 0xD4);
  EXPECT_EQ(read1(0x6A, 0x0F), 0xD4);
  EXPECT_EQ(read1(0x1D, 0x0F), 0x49);
  EXPECT_EQ(read1(0x1E, 0x0F), 0x49);
  EXPECT_EQ(read1(0x6B, 0x20), 0x07);  // CTRL_REG1_G: powered down
  EXPECT_EQ(read1(0x1D, 0x20), 0x07);  // CTRL_REG1_XM: powered down
  EXPECT_EQ(read1(0x1D, 0x12), 0x08);  // INT_CTRL_REG_M
  EXPECT_EQ(bus.die(0, Die::gyro).odr_hz(), 0.0);
}

TEST_F(FakeBusTest, UnknownAddressIsNackedWithTheAdaptersErrno) {
  // The fixture's bus stands behind i2c-bcm2835, which reports a NACK as -EREMOTEIO.
  EXPECT_EQ(xfer(0x50, {0x0F}, 1), -EREMOTEIO);
  bus.set_nack(0x6B, true);
  EXPECT_EQ(xfer(0x6B, {0x0F}, 1), -EREMOTEIO);
  bus.set_nack(0x6B, false);
  EXPECT_EQ(xfer(0x6B, {0x0F}, 1), 0);
  FakeBusOptions gpio;
  gpio.adapter = hw::I2cAdapterModel::generic;  // i2c-algo-bit: -ENXIO
  FakeLsm9ds0Bus bitbang{source, clock, Params{}, gpio};
  uint8_t sub = 0x0F, v = 0;
  hw::I2cMessage m[2] = {{0x50, 0, 1, &sub}, {0x50, hw::I2cMessage::kRead, 1, &v}};
  EXPECT_EQ(bitbang.transfer(m), -ENXIO);
}

// Two dies read in one transfer, as the old single-ioctl burst did: what each kernel driver
// makes of it, and what reaches the chips.
TEST_F(FakeBusTest, EachAdapterTakesOrRefusesTwoReadsInOneTransferAsItsKernelDriverDoes) {
  ASSERT_EQ(xfer(0x6B, {0x20, 0xBF}), 0);  // both gyros at 380 Hz
  ASSERT_EQ(xfer(0x6A, {0x20, 0xBF}), 0);
  for (const auto adapter : {hw::I2cAdapterModel::generic, hw::I2cAdapterModel::bcm2835,
                             hw::I2cAdapterModel::designware}) {
    FakeBusOptions o;
    o.spend_bus_time = false;
    o.adapter = adapter;
    FakeLsm9ds0Bus b{source, clock, Params{}, o};
    ASSERT_EQ(b.transfer(std::span<hw::I2cMessage>()), -EINVAL) << "i2c-dev: no messages";
    ASSERT_EQ(b.totals().refused, 1u);
    uint8_t w[2] = {0x0F, 0x0F}, r[2] = {0, 0};
    hw::I2cMessage two_dies[4] = {{0x6B, 0, 1, &w[0]}, {0x6B, hw::I2cMessage::kRead, 1, &r[0]},
                                  {0x1D, 0, 1, &w[1]}, {0x1D, hw::I2cMessage::kRead, 1, &r[1]}};
    const int result = b.transfer(two_dies);
    switch (adapter) {
      case hw::I2cAdapterModel::generic:
        EXPECT_EQ(result, 0);
        EXPECT_EQ(r[0], 0xD4);
        EXPECT_EQ(r[1], 0x49);
        EXPECT_EQ(b.totals().refused, 1u) << "the empty list only";
        break;
      case hw::I2cAdapterModel::bcm2835:
        EXPECT_EQ(result, -EOPNOTSUPP) << "only one read message supported, has to be last";
        EXPECT_EQ(r[0], 0) << "refused before anything reaches the bus";
        EXPECT_EQ(b.totals().refused, 2u);
        break;
      case hw::I2cAdapterModel::designware:
        EXPECT_EQ(result, -EINVAL) << "invalid target address";
        EXPECT_EQ(r[0], 0xD4) << "the messages queued before the address changed ran";
        EXPECT_EQ(r[1], 0) << "the other address never";
        EXPECT_EQ(b.totals().refused, 2u);
        break;
    }
    // Two reads from one address: only i2c-bcm2835 refuses that.
    hw::I2cMessage one_die[4] = {{0x6B, 0, 1, &w[0]}, {0x6B, hw::I2cMessage::kRead, 1, &r[0]},
                                 {0x6B, 0, 1, &w[1]}, {0x6B, hw::I2cMessage::kRead, 1, &r[1]}};
    EXPECT_EQ(b.transfer(one_die), adapter == hw::I2cAdapterModel::bcm2835 ? -EOPNOTSUPP : 0)
        << hw::to_string(adapter);
    // Writes to two addresses, then one read: only i2c-designware refuses that.
    hw::I2cMessage writes_then_read[3] = {{0x6B, 0, 1, &w[0]}, {0x6A, 0, 1, &w[1]},
                                          {0x6A, hw::I2cMessage::kRead, 1, &r[1]}};
    EXPECT_EQ(b.transfer(writes_then_read), adapter == hw::I2cAdapterModel::designware ? -EINVAL : 0)
        << hw::to_string(adapter);
    // One die's write+read: every adapter.
    EXPECT_EQ(b.transfer({one_die, 2}), 0) << hw::to_string(adapter);
  }
}

TEST_F(FakeBusTest, AHungControllerCostsTheAdaptersTimeoutThenTimesOut) {
  FakeBusOptions o;
  o.timeout_ns = 10'000'000;
  FakeLsm9ds0Bus b{source, clock, Params{}, o};
  clock.set_ns(1'000'000);
  b.hang_next_transfers(1);
  uint8_t sub = 0x0F, v = 0;
  hw::I2cMessage m[2] = {{0x6B, 0, 1, &sub}, {0x6B, hw::I2cMessage::kRead, 1, &v}};
  EXPECT_EQ(b.transfer(m), -ETIMEDOUT);
  EXPECT_EQ(clock.now_ns(), 11'000'000) << "the caller waited out I2C_TIMEOUT";
  EXPECT_EQ(b.transfer(m), 0);
  EXPECT_EQ(v, 0xD4);
}

TEST_F(FakeBusTest, WritesReadBackAndReadOnlyRegistersIgnoreWrites) {
  EXPECT_EQ(xfer(0x1E, {0x21, 0x48}), 0);
  EXPECT_EQ(read1(0x1E, 0x21), 0x48);
  EXPECT_EQ(read1(0x1D, 0x21), 0x00) << "the other chip is a different device";
  EXPECT_EQ(xfer(0x1E, {0x0F, 0x00}), 0);
  EXPECT_EQ(read1(0x1E, 0x0F), 0x49);
}

TEST_F(FakeBusTest, AutoIncrementOnlyWithBit7) {
  // With 0x80: consecutive registers.
  EXPECT_EQ(xfer(0x6B, {0x20 | 0x80, 0x11, 0x22, 0x33}), 0);
  EXPECT_EQ(read1(0x6B, 0x20), 0x11);
  EXPECT_EQ(read1(0x6B, 0x21), 0x22);
  EXPECT_EQ(read1(0x6B, 0x22), 0x33);
  // Without: every byte goes to the same register.
  EXPECT_EQ(xfer(0x6A, {0x20, 0x11, 0x22, 0x33}), 0);
  EXPECT_EQ(read1(0x6A, 0x20), 0x33);
  EXPECT_EQ(read1(0x6A, 0x21), 0x00);
  // Reads likewise.
  ASSERT_EQ(xfer(0x6B, {0x20 | 0x80}, 3), 0);
  EXPECT_EQ(rbuf, (std::vector<uint8_t>{0x11, 0x22, 0x33}));
  ASSERT_EQ(xfer(0x6B, {0x20}, 3), 0);
  EXPECT_EQ(rbuf, (std::vector<uint8_t>{0x11, 0x11, 0x11}));
  // 0xC0 (the SPI form) is not a different sub-address on I2C: bit 6 is part of the address.
  ASSERT_EQ(xfer(0x6B, {0x0F | 0x80}, 1), 0);
  EXPECT_EQ(rbuf[0], 0xD4);
}

TEST_F(FakeBusTest, StatusFollowsTheSampleIndexAndOutputsAreLittleEndian) {
  source.state(0, Die::accel).xyz = {0x1234, -2, 300};
  ASSERT_EQ(xfer(0x1D, {0x20, 0x7F}), 0);  // 200 Hz
  EXPECT_EQ(source.state(0, Die::accel).last_odr_hz, -1) << "not asked yet";
  clock.set_ns(5'000'000);  // index 1
  ASSERT_EQ(xfer(0x1D, {0x27 | 0x80}, 7), 0);
  EXPECT_EQ(source.state(0, Die::accel).last_odr_hz, 200.0);
  EXPECT_EQ(rbuf[0] & 0x88, 0x08) << "one new conversion: ZYXDA, no ZYXOR";
  EXPECT_EQ(rbuf[1], 0x34);
  EXPECT_EQ(rbuf[2], 0x12);
  EXPECT_EQ(rbuf[3], 0xFE);
  EXPECT_EQ(rbuf[4], 0xFF);
  EXPECT_EQ(rbuf[5], 300 & 0xFF);
  EXPECT_EQ(rbuf[6], 300 >> 8);
  ASSERT_EQ(xfer(0x1D, {0x27}, 1), 0);
  EXPECT_EQ(rbuf[0] & 0x88, 0x00) << "read out through OUT_Z_H: nothing new";
  clock.set_ns(15'000'000);  // index 3: two conversions since the read
  ASSERT_EQ(xfer(0x1D, {0x27}, 1), 0);
  EXPECT_EQ(rbuf[0] & 0x88, 0x88) << "overrun";
  // Reading STATUS alone does not clear it: only reading the outputs does.
  ASSERT_EQ(xfer(0x1D, {0x27}, 1), 0);
  EXPECT_EQ(rbuf[0] & 0x88, 0x88);
}

TEST_F(FakeBusTest, FrozenOutputStopsAdvancing) {
  ASSERT_EQ(xfer(0x6B, {0x20, 0xBF}), 0);  // 380 Hz
  clock.set_ns(10'000'000);
  ASSERT_EQ(xfer(0x6B, {0xA7}, 7), 0);
  EXPECT_TRUE(rbuf[0] & 0x08);
  bus.die(0, Die::gyro).freeze_output(true);
  clock.set_ns(20'000'000);
  ASSERT_EQ(xfer(0x6B, {0xA7}, 7), 0);
  EXPECT_FALSE(rbuf[0] & 0x08);
}

TEST_F(FakeBusTest, InjectedErrorsAndRevertedRegisters) {
  bus.fail_next_transfers(2, EIO);
  EXPECT_EQ(xfer(0x6B, {0x0F}, 1), -EIO);
  EXPECT_EQ(xfer(0x6B, {0x0F}, 1), -EIO);
  EXPECT_EQ(xfer(0x6B, {0x0F}, 1), 0);
  ASSERT_EQ(xfer(0x6B, {0x20, 0xBF}), 0);
  bus.die(0, Die::gyro).revert(0x20);
  EXPECT_EQ(read1(0x6B, 0x20), 0x07);
  bus.die(0, Die::gyro).set_who_am_i(0x00);
  EXPECT_EQ(read1(0x6B, 0x0F), 0x00);
}

TEST_F(FakeBusTest, CountsTransfersAndSpendsTheBusTimeAndTheTransferOverheadOnItsClock) {
  FakeLsm9ds0Bus timed{source, clock, Params{}, FakeBusOptions{true}};
  clock.set_ns(1'000'000);
  uint8_t sub = 0x0F, v = 0;
  hw::I2cMessage m[2] = {{0x6B, 0, 1, &sub}, {0x6B, hw::I2cMessage::kRead, 1, &v}};
  ASSERT_EQ(timed.transfer(m), 0);
  // 4 bytes (2 address, sub-address, data) + START, repeated START, STOP = 39 bit times, and
  // the ioctl's own cost.
  EXPECT_EQ(clock.now_ns(), 1'000'000 + 39 * 2'500 + timed.options().transfer_overhead_ns);
  EXPECT_EQ(timed.transfers(), 1u);
  EXPECT_EQ(timed.totals().wire_ns, 39 * 2'500);
}

TEST(FakeBusRealClock, TransferTakesAtLeastItsWireTime) {
  TestSource source;
  MonotonicClock clock;
  FakeLsm9ds0Bus bus(source, clock);  // spend_bus_time defaults on
  uint8_t sub = 0xA7, out[7] = {};
  hw::I2cMessage m[2] = {{0x1D, 0, 1, &sub}, {0x1D, hw::I2cMessage::kRead, 7, out}};
  const int64_t t0 = clock.now_ns();
  ASSERT_EQ(bus.transfer(m), 0);
  // 10 bytes + 3 conditions = 93 bit times = 232.5 µs at 400 kHz, and the transfer's overhead;
  // only a lower bound is safe.
  EXPECT_GE(clock.now_ns() - t0, 232'500 + bus.options().transfer_overhead_ns);
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
