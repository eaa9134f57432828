// cubed-sim-hardware.so: the simulated cube behind the service's hardware factory
// (service/loop/simulation_plugin.hpp). It builds what a real cube has — two LSM9DS0 chips
// behind a Raspberry Pi's I²C controller, a motor driver on the command channel — from the
// simulator: the plant, the sensor model and the register-level fake bus.
#include <cstdint>
#include <memory>

#include <cubed/shm/clock.hpp>

#include "hw/timerfd_data_ready.hpp"
#include "loop/simulation_plugin.hpp"
#include "lsm9ds0/clock.hpp"
#include "sim/commanded_plant.hpp"
#include "sim/cube_sim.hpp"
#include "sim/fake_bus.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"

namespace cubed::sim {
namespace {

// Everything the fake bus reads, kept alive by the service as one object. Members in order
// of construction; the bus (the service's) goes first.
struct SimulatedCube {
  lsm9ds0::MonotonicClock clock;
  std::unique_ptr<CubeSimulator> simulator;
  std::unique_ptr<CommandedPlant> motor_driver;
};

void check(const config::Config& config) { (void)read_sim_config(config); }

void open(const config::Config& config, service::SimulatedBus& out) {
  const SimConfig sim = read_sim_config(config);
  const int64_t period_ns = config.service.period_ns();
  auto cube = std::make_shared<SimulatedCube>();
  const Plant plant(sim.plant);  // the scenario reads the plant's geometry
  cube->simulator = std::make_unique<CubeSimulator>(sim.plant, sim.sensors,
                                                    parse_scenario(sim.sim.scenario, plant, sim.sensors.seed));
  // Scenario t = 0 on the fake data-ready's grid: sensor 1's simulated accelerometer then
  // converts exactly at the timerfd's edges, as the real one drives DRDY.
  cube->simulator->anchor(hw::TimerfdDataReady::grid_point_at_or_before(shm::monotonic_ns(), period_ns));
  CommandedPlantParams driver;
  driver.command_channel = sim.command_channel;
  driver.motor_channel = config.shm.motor_channel_name();
  driver.period_ns = period_ns;
  cube->motor_driver = std::make_unique<CommandedPlant>(*cube->simulator, driver);

  lsm9ds0::FakeBusOptions fake;
  fake.spend_bus_time = config.bus.emulate_bus_time;
  fake.adapter = config.bus.controller;
  fake.transfer_overhead_ns = int64_t{config.bus.transfer_overhead_us} * 1000;
  fake.timeout_ns = int64_t{config.bus.timeout_ms} * 1'000'000;
  fake.core_clock = config.bus.core_clock_scaling;
  auto bus = std::make_unique<lsm9ds0::FakeLsm9ds0Bus>(*cube->motor_driver, cube->clock, config.lsm9ds0, fake);
  const lsm9ds0::FakeDie* die = &bus->die(0, lsm9ds0::Die::accel);
  out.data_read_ns = [die] { return die->data_read_ns(); };
  out.seed = sim.sensors.seed;
  out.bus = std::move(bus);
  out.simulation = std::move(cube);
}

constexpr service::SimulationPlugin kPlugin{service::kSimulationPluginAbi, &check, &open};

}  // namespace
}  // namespace cubed::sim

extern "C" __attribute__((visibility("default"))) const cubed::service::SimulationPlugin* cubed_simulation_plugin() {
  return &cubed::sim::kPlugin;
}
