// The simulated cube is a plug-in. The production `cubed` contains no simulator: with
// bus.kind = "fake" it loads cubed-sim-hardware.so (sim/hardware_plugin.cpp, installed in
// LIBDIR/cubed/) and asks it for the fake LSM9DS0 bus, which the loop then drives exactly as
// it drives /dev/i2c-1. With bus.kind = "linux" the plug-in is never opened.
//
// The interface is a table of plain function pointers behind one C symbol, versioned, so a
// plug-in from another build is refused by its number instead of crashing; both sides are
// built from this header in the same project.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "config/config.hpp"
#include "hw/i2c_bus.hpp"

namespace cubed::service {

struct SimulatedBus {
  // The simulator, the simulated motor driver and its clock, which the bus reads; released
  // after the bus (declared first).
  std::shared_ptr<void> simulation;
  std::unique_ptr<hw::I2cBus> bus;
  // When the loop last read sensor 1's accelerometer data (its data-ready level falls then):
  // the timer data-ready models the level with it (hw/timerfd_data_ready.hpp).
  std::function<int64_t()> data_read_ns;
  uint64_t seed = 0;  // sim.sensors.seed: the timer's edge drops draw from it too
};

inline constexpr uint32_t kSimulationPluginAbi = 1;
inline constexpr const char* kSimulationPluginFile = "cubed-sim-hardware.so";
inline constexpr const char* kSimulationPluginSymbol = "cubed_simulation_plugin";

struct SimulationPlugin {
  uint32_t abi;  // kSimulationPluginAbi of the build that made it
  // Reads and checks the configuration's [sim] tables; throws config::ConfigError.
  void (*check)(const config::Config& config);
  // Builds the simulated cube and its fake bus; throws std::exception naming what failed.
  void (*open)(const config::Config& config, SimulatedBus& out);
};

// Loads the plug-in once (later calls return the same): first beside the running executable
// (the build tree), then in the install's LIBDIR/cubed/ relative to it. Never unloaded.
// Throws std::runtime_error naming every path tried and dlopen's error.
const SimulationPlugin& simulation_plugin();
// For a program that is not cubed (a test running the loop in its own process): the plug-in
// at `file`, used by every later simulation_plugin(). Throws as above.
void load_simulation_plugin(const std::filesystem::path& file);

}  // namespace cubed::service
