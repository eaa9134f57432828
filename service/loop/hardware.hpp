// What the loop talks to, built from the configuration: on the cube the Linux I²C bus and the
// GPIO data-ready line; on the simulated cube the register-level fake LSM9DS0 bus from the
// simulator's plug-in (loop/simulation_plugin.hpp) and a timerfd data-ready. The loop cannot
// tell the difference: it sees only hw::I2cBus and hw::DataReady.
#pragma once

#include <memory>

#include "config/config.hpp"
#include "hw/data_ready.hpp"
#include "hw/i2c_bus.hpp"
#include "loop/simulation_plugin.hpp"

namespace cubed::service {

struct Hardware {
  // Simulated cube only (empty on the real one). Declared first: the bus refers to it.
  std::shared_ptr<void> simulation;

  std::unique_ptr<hw::I2cBus> bus;
  std::unique_ptr<hw::DataReady> data_ready;

  bool simulated() const noexcept { return simulation != nullptr; }
};

// Throws std::runtime_error / std::invalid_argument naming the device and the cause.
Hardware open_hardware(const config::Config& config);

}  // namespace cubed::service
