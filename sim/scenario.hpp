// Named scenarios: what the plant starts in and how its inputs are driven over time.
//   static:DEG   held still by hand at DEG (default 0; the calibration poses −45, −30, −15, 0,
//                15, 30, 45 °, docs/physics.md §7), motor off.
//   balance      starts at 2°, held near upright by the built-in BalanceLaw, with a tap
//                (angular impulse, σ = 0.01 N m s, seeded) every 1.5 s.
//   fall:DEG     released at DEG (default 0.5°) with no input; falls onto a face.
//   jumpup       lying at −45°: the motor spins the wheel up (its reaction presses the cube
//                onto the floor), the brake then hands the wheel's momentum to the body, which
//                rises; near upright the brake is released and the BalanceLaw catches it.
//   taps, rock   disturbances for the estimator (motion_scenarios.hpp).
//   external:DEG starts at rest at DEG (default −45, on a face); inputs come only from
//                CubeSimulator::set_motor_torque / set_brake / set_motor_enabled.
//   face:z-up    lying still on a large face, z up (face:z-down: turned over, z down); the
//                calibration of the accelerometer z axes (sim/face_pose.hpp).
// command() is called once per plant sub-step, in time order, from the simulator's thread;
// it must not allocate or throw.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "sim/plant.hpp"

namespace cubed::sim {

struct ScenarioCommand {
  PlantInputs inputs;
  double impulse_nms = 0.0;  // angular impulse on the body this sub-step (a tap), N m s
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual PlantState initial_state() const noexcept = 0;
  // t_s: scenario time (s since t = 0). external: the inputs set through the simulator's
  // actuator calls; scenarios that drive the cube themselves ignore them.
  virtual ScenarioCommand command(double t_s, const PlantState& state, const PlantInputs& external) noexcept = 0;
  virtual const std::string& name() const noexcept = 0;
  // Where "up" points in the cube frame (a unit vector) for a scenario that puts the cube in a
  // position the plant's φ does not describe (lying on a large face): the sensor model then
  // reads the specific force g·up. Empty (the default): from the plant's φ and the print tilt Θ.
  virtual std::optional<std::array<double, 3>> cube_frame_up() const noexcept { return std::nullopt; }
};

// "static:15", "balance", "fall", "fall:-2", "jumpup", "external:-45", "face:z-up". seed drives the
// balance scenario's taps. Throws std::invalid_argument naming the spec and the valid names.
std::unique_ptr<Scenario> parse_scenario(std::string_view spec, const Plant& plant, uint64_t seed);

// For --help: one line per scenario.
const char* scenario_help() noexcept;

}  // namespace cubed::sim
