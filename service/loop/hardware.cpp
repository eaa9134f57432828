#include "loop/hardware.hpp"

#include <cmath>
#include <utility>

#include <cubed/shm/clock.hpp>

#include "hw/gpiod_data_ready.hpp"
#include "hw/linux_i2c_bus.hpp"
#include "hw/timerfd_data_ready.hpp"
#include "sim/fake_bus.hpp"
#include "sim/scenario.hpp"

namespace cubed::service {

Hardware open_hardware(const config::Config& config) {
  Hardware hw;
  const int64_t period_ns = config.service.period_ns();

  if (config.bus.kind == config::BusParams::Kind::fake) {
    hw.clock = std::make_unique<lsm9ds0::MonotonicClock>();
    sim::Plant plant(config.plant);  // the scenario reads the plant's geometry
    hw.simulator = std::make_unique<sim::CubeSimulator>(
        config.plant, config.sensors, sim::parse_scenario(config.sim.scenario, plant, config.sensors.seed));
    // Scenario t = 0 on a multiple of the period: sensor 1's simulated accelerometer then
    // converts exactly at the timerfd's edges (k·period), as the real one drives DRDY.
    const int64_t now = shm::monotonic_ns();
    hw.simulator->anchor(now - now % period_ns);
    sim::CommandedPlantParams driver;
    driver.command_channel = config.sim_command_channel();
    driver.motor_channel = config.shm.motor_channel_name();
    driver.period_ns = period_ns;
    hw.motor_driver = std::make_unique<sim::CommandedPlant>(*hw.simulator, driver);
    lsm9ds0::FakeBusOptions fake;
    fake.spend_bus_time = config.bus.emulate_bus_time;
    fake.adapter = config.bus.controller;
    fake.transfer_overhead_ns = int64_t{config.bus.transfer_overhead_us} * 1000;
    fake.timeout_ns = int64_t{config.bus.timeout_ms} * 1'000'000;
    hw.bus = std::make_unique<lsm9ds0::FakeLsm9ds0Bus>(*hw.motor_driver, *hw.clock, config.lsm9ds0, fake);
  } else {
    hw.bus = std::make_unique<hw::LinuxI2cBus>(config.lsm9ds0.i2c_device, config.bus.timeout_ms);
  }

  if (config.data_ready.kind == config::DataReadyParams::Kind::timer) {
    hw::TimerfdDataReadyOptions timer;
    timer.drop_fraction = config.data_ready.drop_fraction;
    timer.drop_every_nth = config.data_ready.drop_every_nth;
    timer.drop_seed = config.sensors.seed;
    // On the simulated cube the line follows the fake chip's data-ready level: sensor 1's
    // accelerometer drives it (INT1_XM), and it falls when the loop reads that die's data.
    if (auto* fake = dynamic_cast<lsm9ds0::FakeLsm9ds0Bus*>(hw.bus.get())) {
      const lsm9ds0::FakeDie* die = &fake->die(0, lsm9ds0::Die::accel);
      timer.data_read_ns = [die] { return die->data_read_ns(); };
    }
    hw.data_ready = std::make_unique<hw::TimerfdDataReady>(period_ns, std::move(timer));
  } else {
    hw::GpioDataReadyParams gpio;
    gpio.chip = config.data_ready.chip;
    gpio.line_offset = config.data_ready.line;
    gpio.period_ns = period_ns;  // lost edges are counted from gaps in the kernel's timestamps
    hw.data_ready = std::make_unique<hw::GpiodDataReady>(gpio);
  }
  return hw;
}

}  // namespace cubed::service
