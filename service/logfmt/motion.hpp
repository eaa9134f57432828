// The cube's motion at one instant: the fields that the simulator's truth, the estimate and
// truth logs and cubeid's samples all share, defined once; each row type adds its own
// (logfmt::StateRow the tilt Θ, sim::StateSample the wheel, cubeid::IdSample the drive).
// Signs and axes: docs/physics.md §1.
#pragma once

#include <cstdint>

namespace cubed::logfmt {

struct Motion {
  int64_t t_ns = 0;       // CLOCK_MONOTONIC (a log's) or the simulation's time
  double phi = 0.0;       // rad
  double phi_dot = 0.0;   // rad/s
  double phi_ddot = 0.0;  // rad/s²
};

// And the reaction wheel's speed: the plant's state as the simulator and cubeid see it.
struct WheelMotion : Motion {
  double wheel_speed = 0.0;  // rad/s, relative to the body (ψ̇, docs/physics.md §5)
};

}  // namespace cubed::logfmt
