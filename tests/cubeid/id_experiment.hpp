// The identification experiment of docs/calibration.md, run on the simulator library in
// virtual time: repeated cycles of a free fall from near upright with the motor off (it
// identifies a = m l g/J and the pivot friction), caught by the wheel, then balancing with
// random torque steps added (they identify c = 1/J and the wheel friction, whose speed the
// steps wind up). The catching/balancing law is a computed-torque PD on the plant's true state,
// standing in for cube-balancer (on the truth, or on what `observe` says). Each row holds the truth at the data-ready edge, the torque the
// motor applied over the interval that ended there (clamped as the driver clamps it) and the
// raw registers cube-sim would have written, for the estimator-based variant.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "logfmt/raw_log.hpp"
#include "sim/cube_sim.hpp"

namespace cubed::cubeid::testing {

struct ExperimentRow {
  sim::Truth truth;
  double torque_nm = 0;
  logfmt::RawRow raw;
};

// What the catching law acts on, from the row just sampled: by default the truth; a test closes
// the loop on an estimator instead, as cube-balancer does on cubed's state.
using Observer = std::function<logfmt::Motion(const ExperimentRow&)>;

std::vector<ExperimentRow> run_experiment(const sim::PlantParams& plant, const sim::SensorModelParams& sensors,
                                          int64_t period_ns, double duration_s, uint64_t seed,
                                          const Observer& observe = {});

}  // namespace cubed::cubeid::testing
