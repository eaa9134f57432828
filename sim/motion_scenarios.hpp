// Scenarios that stress the estimator with the motions a real cube sees (scenario.hpp lists
// them all):
//   taps   balancing (the built-in BalanceLaw) and tapped every 1.5 s by a finger: a
//          half-sine torque pulse of 20 ms on the body (φ̇ rises 10–90 % in about 10 ms) whose
//          impulse alone would change φ̇ by 1–1.5 rad/s, either sign (seeded); the law's motor
//          (saturating at its 0.4 N m) takes some 0.2–0.3 rad/s of it back during the pulse and
//          rings down afterwards.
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
