// Scenarios that stress the estimator with the motions a real cube sees (scenario.hpp lists
// them all):
//   taps   balancing (the built-in BalanceLaw) and tapped every 1.5 s by a finger: a
//          half-sine torque pulse of 20 ms (φ̇ rises 10–90 % in about 10 ms) that changes φ̇
//          by 1–1.5 rad/s, either sign (seeded); the law's reaction rings down afterwards.
//   rock   rocked by hand about upright: 12° at 0.5 Hz + 7° at 1.7 Hz + 1° at 4 Hz (peak
//          about ±20°, φ̇ up to 2.5 rad/s, φ̈ up to 30 rad/s²); the hand prescribes the motion.
#pragma once

#include <cstdint>
#include <memory>

#include "sim/scenario.hpp"

namespace cubed::sim {

std::unique_ptr<Scenario> make_taps(const Plant& plant, uint64_t seed);
std::unique_ptr<Scenario> make_rock(const Plant& plant);

}  // namespace cubed::sim
