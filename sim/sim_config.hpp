// The simulated cube's part of a cubed configuration: [sim] (who drives the plant), [sim.plant]
// and [sim.sensors.*]. The service's loader leaves these tables to this one; it reads them
// from the same merged document (the main file and its drop-ins), so an error names the file
// and line that set the key, as the service's own errors do.
#pragma once

#include <string>

#include "config/config.hpp"
#include "sim/plant_params.hpp"
#include "sim/sensor_model_params.hpp"

namespace cubed::sim {

// [sim]: who drives the plant's inputs.
struct SimParams {
  // A cube-sim scenario (sim/scenario.hpp): "balance" (a built-in law keeps it upright, with
  // taps), "external:-45" (lying on a face; only a controller such as cube-balancer moves it
  // through the command segment), "static:DEG", "fall:DEG", "jumpup". Default "balance".
  std::string scenario = "balance";
  // The simulated motor driver (sim/commanded_plant.hpp) reads the controller's MotorCommand
  // from command_channel and reports on [shm] motor_channel. A POSIX shm name; empty (the
  // default) = the state segment's name + ".command", so every `cubed --shm NAME` instance has
  // its own pair.
  std::string command_channel;
};

struct SimConfig {
  SimParams sim;                 // [sim] scenario, command_channel
  PlantParams plant;             // [sim.plant]
  SensorModelParams sensors;     // [sim.sensors], [sim.sensors.chip1|chip2]
  std::string command_channel;   // sim.command_channel, or shm.name + ".command"
};

// Reads the [sim] tables of `cubed` (its merged document; a Config built in code gives the
// defaults). With bus.kind = "fake" the command channel's name is checked too. Throws
// config::ConfigError naming file, line and key.
[[nodiscard]] SimConfig read_sim_config(const config::Config& cubed);
// config::load_config(path), then the above.
[[nodiscard]] SimConfig load_sim_config(const std::string& path);

}  // namespace cubed::sim
