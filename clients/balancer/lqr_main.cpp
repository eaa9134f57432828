// cube-balancer-lqr: prints the LQR gains for a plant (default: the simulator's, or the
// [sim.plant] of a cubed config file), in the form of config/balancer.toml's [gains].
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "cli/command_line.hpp"
#include "config/config_error.hpp"
#include "lqr_design.hpp"
#include "sim/sim_config.hpp"

int main(int argc, char** argv) {
  using namespace cubed;
  CLI::App app{
      "cube-balancer-lqr: the balancer's state-feedback gains K (u = -K [phi, phi_dot, psi_dot])\n"
      "by discrete LQR on the cube linearised about upright, zero-order hold over one period.\n"
      "Weights by Bryson's rule: 1/(largest acceptable value)^2.",
      "cube-balancer-lqr"};
  std::string config_path;
  double period_ms = 5.0, phi_deg = 1.0, phi_dot = 0.5, wheel = 100.0, torque = 0.2;
  app.add_option("--config", config_path, "cubed config whose [sim.plant] to use (default: the simulator's defaults)");
  app.add_option("--period-ms", period_ms, "Control period, ms")->capture_default_str();
  app.add_option("--max-phi-deg", phi_deg, "Acceptable phi, degrees")->capture_default_str();
  app.add_option("--max-phi-dot", phi_dot, "Acceptable phi_dot, rad/s")->capture_default_str();
  app.add_option("--max-wheel-speed", wheel, "Acceptable wheel speed, rad/s")->capture_default_str();
  app.add_option("--max-torque", torque, "Acceptable torque, N m")->capture_default_str();
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;
  try {
    sim::PlantParams p;
    if (!config_path.empty()) p = sim::load_sim_config(config_path).plant;
    const balancer::LinearPlant lin{p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m,
                                    (p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m) * p.gravity_m_s2,
                                    p.wheel_inertia_kg_m2, p.pivot_friction_nm_s, p.wheel_friction_nm_s};
    const double phi = phi_deg * M_PI / 180.0;
    const balancer::Weights w{{1 / (phi * phi), 1 / (phi_dot * phi_dot), 1 / (wheel * wheel)}, 1 / (torque * torque)};
    const auto d = balancer::discretise(lin, period_ms * 1e-3);
    const auto k = balancer::lqr_gain(d, w);
    fmt::print("# discrete LQR, period {} ms, Q = diag({:.6g}, {:.6g}, {:.6g}), R = {:.6g}\n", period_ms, w.q_diag[0],
               w.q_diag[1], w.q_diag[2], w.r);
    const Eigen::Matrix3d closed = d.a - d.b * k;
    const double rho = Eigen::EigenSolver<Eigen::Matrix3d>(closed).eigenvalues().cwiseAbs().maxCoeff();
    fmt::print("# closed-loop spectral radius {:.4f}, with one period of delay {:.4f}\n", rho,
               balancer::delayed_spectral_radius(d, k));
    fmt::print("k_phi = {:.6g}\nk_phi_dot = {:.6g}\nk_wheel = {:.6g}\n", k(0), k(1), k(2));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cube-balancer-lqr: %s\n", e.what());
    return 1;
  }
}
