// The cube's sensor path in virtual time: fake bus + test source + the production driver,
// behind the emulated rules of one kernel I²C adapter (the Pi 4's i2c-bcm2835 unless a test
// picks another).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "hw/i2c_adapter_model.hpp"
#include "lsm9ds0/clock.hpp"
#include "lsm9ds0/driver.hpp"
#include "sim/fake_bus.hpp"
#include "test_source.hpp"

namespace cubed::lsm9ds0::test {

inline constexpr int64_t kPeriodNs = 5'000'000;

// The same bus under another name, to check the operator hints for /dev/i2c-N.
class RenamedBus final : public hw::I2cBus {
 public:
  RenamedBus(hw::I2cBus& inner, const char* name) : inner_(inner), name_(name) {}
  int transfer(std::span<hw::I2cMessage> m) noexcept override { return inner_.transfer(m); }
  const char* name() const noexcept override { return name_; }
  const char* adapter_name() const noexcept override { return inner_.adapter_name(); }

 private:
  hw::I2cBus& inner_;
  const char* name_;
};

inline FakeBusOptions virtual_time_options(hw::I2cAdapterModel adapter) {
  FakeBusOptions o;
  o.adapter = adapter;
  return o;
}

// Independent die clocks; sensor 1's accelerometer converts on the edges.
inline void stagger_die_clocks(TestSource& source) {
  source.state(0, Die::gyro).phase_ns = 1'234'567;
  source.state(1, Die::accel).phase_ns = 987'654;
  source.state(1, Die::gyro).phase_ns = 3'210'987;
}

// Start-up's error text, or "" if it succeeded.
inline std::string start_error(Lsm9ds0Pair& d) {
  try {
    d.start();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class DriverTest : public ::testing::Test {
 protected:
  explicit DriverTest(hw::I2cAdapterModel adapter = hw::I2cAdapterModel::bcm2835)
      : bus{source, clock, params, virtual_time_options(adapter)}, driver{bus, params} {
    stagger_die_clocks(source);
  }

  // Runs one loop cycle: the edge at k·period, the burst 100 µs later.
  BurstResult cycle() {
    ++k;
    clock.set_ns(k * kPeriodNs + 100'000);
    return driver.read_burst();
  }

  TestSource source;
  VirtualClock clock{0};
  Params params;
  FakeLsm9ds0Bus bus;
  Lsm9ds0Pair driver;
  int64_t k = 0;
};

}  // namespace cubed::lsm9ds0::test
