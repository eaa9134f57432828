// The bus measured from its own transfers (hw/bus_meter.hpp): the production driver's bursts on
// the fake bus in real time (MonotonicClock: each transfer busy-waits its wire time at the SCL
// rate the adapter runs and its per-transfer cost), timed by the sequencer, must give back the
// fake's SCL rate and per-transfer cost within 5 % in each controller profile, with the core
// clock pinned and scaled as a Pi 3's and a Pi 4's are.
#include <gtest/gtest.h>
#include <sched.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <cubed/shm/clock.hpp>

#include "hw/bus_meter.hpp"
#include "lsm9ds0/clock.hpp"
#include "lsm9ds0/driver.hpp"
#include "sim/fake_bus.hpp"
#include "test_source.hpp"

namespace cubed::lsm9ds0::test {
namespace {

struct Case {
  hw::I2cAdapterModel adapter;
  hw::CoreClockScaling scaling;
  int64_t overhead_ns;
};

std::string name_of(const Case& c) {
  return std::string(hw::to_string(c.adapter)) + "/" + hw::to_string(c.scaling) + "/" +
         std::to_string(c.overhead_ns / 1000) + "us";
}

// SCHED_FIFO for the calling thread while it lives, as the loop runs (where permitted): a normal
// thread's busy-waiting transfers are preempted by any other load, which the loop's are not.
class Fifo {
 public:
  Fifo() {
    const sched_param p{80};
    on_ = ::sched_setscheduler(0, SCHED_FIFO, &p) == 0;
  }
  ~Fifo() {
    const sched_param p{0};
    if (on_) ::sched_setscheduler(0, SCHED_OTHER, &p);
  }
  Fifo(const Fifo&) = delete;
  Fifo& operator=(const Fifo&) = delete;

 private:
  bool on_ = false;
};

// Runs bursts for at least `run_ns` and `bursts`, as the loop would (the meter fed each burst).
hw::BusEstimate measure(const Case& c, int64_t run_ns, int bursts) {
  const Fifo fifo;
  TestSource source;
  MonotonicClock clock;
  Params params;  // 400 kHz
  // A re-verify read every other cycle: both transfer sizes under either plan (under the combined
  // plan the burst with and without it), as on the cube (once a second there).
  params.reverify_every_cycles = 2;
  FakeBusOptions options;
  options.adapter = c.adapter;
  options.core_clock = c.scaling;
  options.transfer_overhead_ns = c.overhead_ns;
  FakeLsm9ds0Bus bus(source, clock, params, options);
  Lsm9ds0Pair driver(bus, params);
  driver.start();
  hw::BusMeter meter;
  const int64_t start = shm::monotonic_ns();
  for (int i = 0; i < bursts || shm::monotonic_ns() - start < run_ns; ++i) {
    const BurstResult r = driver.read_burst();
    EXPECT_EQ(r.error, 0);
    meter.add({r.transfer_times.data(), r.timed_transfers});
  }
  return meter.estimate();
}

void expect_recovered(const Case& c, const hw::BusEstimate& e, double scl_fraction) {
  const double scl = 400'000.0 * scl_fraction;
  std::printf("%-28s measured %7u Hz (fake %7.0f Hz, %+5.2f %%), %6lld ns a transfer (fake %lld, %+5.2f %%), %llu transfers\n",
              name_of(c).c_str(), e.scl_hz, scl, 100.0 * (e.scl_hz / scl - 1.0), static_cast<long long>(e.overhead_ns),
              static_cast<long long>(c.overhead_ns),
              100.0 * (static_cast<double>(e.overhead_ns) / static_cast<double>(c.overhead_ns) - 1.0),
              static_cast<unsigned long long>(e.transfers));
  EXPECT_NEAR(e.scl_hz, scl, 0.05 * scl) << name_of(c);
  // Under an emulator the code between the sequencer's clock reads and the fake's own (a few
  // calls, translated) is slow enough to count: it is part of the transfer's real cost there.
  const double extra = std::getenv("CUBED_TEST_EMULATOR") != nullptr ? 30'000.0 : 0.0;
  EXPECT_GE(static_cast<double>(e.overhead_ns), 0.95 * c.overhead_ns) << name_of(c);
  EXPECT_LE(static_cast<double>(e.overhead_ns), 1.05 * c.overhead_ns + extra) << name_of(c);
}

TEST(BusMeter, RecoversTheSclRateAndTheTransferCostInEachControllerProfile) {
  for (const hw::I2cAdapterModel adapter :
       {hw::I2cAdapterModel::bcm2835, hw::I2cAdapterModel::designware, hw::I2cAdapterModel::generic}) {
    for (const int64_t overhead : {50'000, 150'000}) {
      const Case c{adapter, hw::CoreClockScaling::none, overhead};
      expect_recovered(c, measure(c, 0, 200), 1.0);
    }
  }
}

TEST(BusMeter, SeesTheSclOfAScaledCoreClock) {
  for (const hw::I2cAdapterModel adapter : {hw::I2cAdapterModel::bcm2835, hw::I2cAdapterModel::generic}) {
    const Case c{adapter, hw::CoreClockScaling::pi3, 50'000};
    expect_recovered(c, measure(c, 0, 200), 250.0 / 400.0);
  }
  // A Pi 4: the full rate for 2 s, then half; the window follows within its 256 transfers.
  const Case pi4{hw::I2cAdapterModel::bcm2835, hw::CoreClockScaling::pi4, 50'000};
  expect_recovered(pi4, measure(pi4, 2'500'000'000, 0), 0.5);
}

TEST(BusMeter, NoEstimateFromOneSizeOrTooFewPairsThenTheExactFigures) {
  hw::BusMeter meter;
  EXPECT_EQ(meter.estimate().scl_hz, 0u);
  // Bits at 400 kHz (2.5 us) plus 50 us: a die's read 93 bits, the re-verify read 39.
  const hw::I2cTransferTime die{93, 282'500}, reverify{39, 147'500}, preempted{93, 900'000};
  for (int i = 0; i < 100; ++i) meter.add(std::array{die, die, die, die});
  EXPECT_EQ(meter.estimate().scl_hz, 0u) << "one size cannot separate the rate from the cost";
  EXPECT_EQ(meter.estimate().overhead_ns, -1);
  meter.add(std::array{die, preempted, die, die, reverify});
  meter.add(std::array{preempted, die, die, die, reverify});
  EXPECT_EQ(meter.estimate().scl_hz, 0u) << "two pairs are not enough";
  meter.add(std::array{die, die, die, preempted, reverify});
  hw::BusEstimate e = meter.estimate();
  EXPECT_EQ(e.scl_hz, 400'000u) << "the quickest of each size: a preempted transfer is not the bus";
  EXPECT_EQ(e.overhead_ns, 50'000);
  EXPECT_EQ(e.transfers, 415u);

  // The combined plan: one transfer a cycle, 369 bits, and 407 on a re-verify cycle.
  hw::BusMeter combined;
  const hw::I2cTransferTime plain{369, 972'500}, with_reverify{407, 1'067'500};
  for (int i = 0; i < 3; ++i) {
    combined.add(std::array{plain});
    combined.add(std::array{with_reverify});  // paired with the cycle before
  }
  e = combined.estimate();
  EXPECT_EQ(e.scl_hz, 400'000u);
  EXPECT_EQ(e.overhead_ns, 50'000);
  // A spoiled pair (an interrupt in the short transfer) is outvoted by the median.
  combined.add(std::array{hw::I2cTransferTime{369, 1'500'000}});
  combined.add(std::array{with_reverify});
  EXPECT_EQ(combined.estimate().scl_hz, 400'000u);
}

}  // namespace
}  // namespace cubed::lsm9ds0::test
