#include "id_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/raw_sampler.hpp"
#include "sim/counter_random.hpp"
#include "sim/scenario.hpp"

namespace cubed::cubeid::testing {

std::vector<ExperimentRow> run_experiment(const sim::PlantParams& plant, const sim::SensorModelParams& sensors,
                                          int64_t period_ns, double duration_s, uint64_t seed,
                                          const Observer& observe) {
  constexpr int64_t kStartNs = 10'000'000'000;  // past 2^32 ns, as cube-sim
  constexpr double kDeg = std::numbers::pi / 180.0;
  // Cycle: fall with the motor off until |phi| > 4° (~0.2 s from 0.5°), then 2.5 s of balancing
  // with a ±0.04 N m step every 0.25 s, drawn from the seed.
  constexpr double kCatchRad = 4.0 * kDeg, kBalance_s = 2.5, kStep_s = 0.25, kStepNm = 0.04;
  const sim::Plant scratch(plant);
  sim::CubeSimulator sim(plant, sensors, sim::parse_scenario("external:0.5", scratch, seed));
  sim.anchor(kStartNs);
  const double J = scratch.body_inertia_about_pivot(), mlg = scratch.gravity_torque_gain();

  std::vector<ExperimentRow> rows;
  bool falling = true;
  int64_t balance_start_ns = 0;
  double applied = 0.0;  // what the plant integrated over the last interval
  sim.set_motor_enabled(false);
  sim::RawSampler sampler = sim::RawSampler::as_configured(period_ns);  // cubed's rates
  const auto edges = static_cast<int64_t>(duration_s * 1e9 / static_cast<double>(period_ns));
  uint64_t steps = 0;
  for (int64_t k = 1; k <= edges; ++k) {
    const int64_t edge_ns = kStartNs + k * period_ns;
    ExperimentRow row;
    row.raw = sampler.sample(sim, edge_ns);
    row.truth = sim.truth_at(edge_ns);
    row.torque_nm = applied;
    rows.push_back(row);

    sim::Truth t = row.truth;
    if (observe) {
      const logfmt::Motion seen = observe(row);
      t.phi = seen.phi;
      t.phi_dot = seen.phi_dot;
    }
    if (falling && std::fabs(t.phi) > kCatchRad) {
      falling = false;
      balance_start_ns = edge_ns;
      sim.set_motor_enabled(true);
    }
    double torque = 0.0;
    if (!falling) {
      const double since_s = static_cast<double>(edge_ns - balance_start_ns) * 1e-9;
      if (since_s > kBalance_s && std::fabs(t.phi) < 0.5 * kDeg && std::fabs(t.phi_dot) < 0.1 &&
          std::fabs(t.wheel_speed) < 20.0) {
        falling = true;  // near upright and slow: release for the next fall
        sim.set_motor_enabled(false);
        steps += 1000;  // fresh steps next cycle
      } else {
        const auto step = static_cast<uint64_t>(since_s / kStep_s);
        const double dither = since_s < kBalance_s ? kStepNm * (sim::standard_normal(seed, 0xC0BE1D, steps + step) > 0 ? 1 : -1) : 0.0;
        // J·φ̈ = mlg·sin φ − T: PD to a lean phi_ref, ω_n = 10 rad/s, critically damped, plus
        // the step. Catching at 4° and ~0.4 rad/s asks ~0.3 N m, inside the motor's 0.4. The
        // lean phi_ref = −k·ψ̇ lets gravity's torque unwind the wheel (τ ≈ J_w/(k·mlg) ≈ 1.3 s);
        // without it the bearing friction's reaction winds the wheel up without bound.
        const double phi_ref = -3e-4 * t.wheel_speed;
        const double want = -100.0 * (t.phi - phi_ref) - 20.0 * t.phi_dot;
        torque = mlg * std::sin(t.phi) - J * want + dither;
      }
    }
    sim.set_motor_torque(torque);
    applied = falling ? 0.0 : std::clamp(torque, -plant.motor_max_torque_nm, plant.motor_max_torque_nm);
  }
  return rows;
}

}  // namespace cubed::cubeid::testing
