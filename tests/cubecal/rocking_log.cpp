#include "rocking_log.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "logfmt/raw_log.hpp"
#include "sim/cube_sim.hpp"
#include "sim/raw_sampler.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"

namespace cubed::cubecal::testing {

RockingStats write_rocking_log(const config::Config& cfg, double amplitude_deg, double frequency_hz,
                               double duration_s, uint64_t seed, const std::string& path) {
  constexpr int64_t kStartNs = 10'000'000'000;  // past 2^32 ns, as cube-sim
  const sim::SimConfig simulated = sim::read_sim_config(cfg);
  sim::SensorModelParams sensors = simulated.sensors;
  sensors.seed = seed;
  const sim::Plant scratch(simulated.plant);
  sim::CubeSimulator sim(simulated.plant, sensors, sim::parse_scenario("external:0", scratch, seed));
  sim.anchor(kStartNs);
  const int64_t period_ns = cfg.service.period_ns();

  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error(path + ": cannot open for writing");
  logfmt::RawLogWriter raw(file);
  const double amplitude = amplitude_deg * std::numbers::pi / 180.0;
  const double w = 2 * std::numbers::pi * frequency_hz;
  const double J = scratch.body_inertia_about_pivot();
  const double mlg = scratch.gravity_torque_gain();
  // ω_n = 20 rad/s, critically damped: well inside the 200 Hz update.
  constexpr double kP = 400.0, kD = 40.0;
  RockingStats st{1e9, -1e9, 0};
  sim::RawSampler sampler = sim::RawSampler::as_configured(period_ns);  // cubed's rates
  const auto edges = static_cast<int64_t>(duration_s * 1e9 / static_cast<double>(period_ns));
  for (int64_t k = 1; k <= edges; ++k) {
    const int64_t edge_ns = kStartNs + k * period_ns;
    raw.write(sampler.sample(sim, edge_ns));
    // J·φ̈ = mlg·sin φ − T_M (sim/plant.hpp, frictions small): choose T_M for φ̈ = the PD target.
    const sim::Truth t = sim.truth_at(edge_ns);
    const double ts = static_cast<double>(edge_ns - kStartNs) * 1e-9;
    const double ref = amplitude * std::sin(w * ts), ref_dot = amplitude * w * std::cos(w * ts),
                 ref_ddot = -amplitude * w * w * std::sin(w * ts);
    const double want = ref_ddot - kP * (t.phi - ref) - kD * (t.phi_dot - ref_dot);
    sim.set_motor_torque(mlg * std::sin(t.phi) - J * want);
    st.phi_min_deg = std::min(st.phi_min_deg, t.phi * 180 / std::numbers::pi);
    st.phi_max_deg = std::max(st.phi_max_deg, t.phi * 180 / std::numbers::pi);
    st.max_phi_dot_rad_s = std::max(st.max_phi_dot_rad_s, std::fabs(t.phi_dot));
  }
  file.flush();
  if (!file) throw std::runtime_error(path + ": write failed");
  return st;
}

}  // namespace cubed::cubecal::testing
