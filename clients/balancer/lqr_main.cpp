// cube-balancer-lqr: the balancer's LQR gains for a plant (the identified cube's, the simulator's,
// or a cubed config's [sim.plant]), with the closed loop's poles, margins and tilt response, in
// the form of config/balancer.toml's [gains]; --write puts them in the balancer's drop-in.
#include <cmath>
#include <complex>
#include <cstdio>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <toml++/toml.h>

#include "balancer_config.hpp"
#include "cli/command_line.hpp"
#include "config/config.hpp"
#include "config/config_error.hpp"
#include "config/config_file.hpp"
#include "config/config_layers.hpp"
#include "config/dropin_writer.hpp"
#include "lqr_design.hpp"
#include "sim/sim_config.hpp"

namespace {

using namespace cubed;

constexpr const char* kGainsDropIn = "50-gains.toml";

struct Design {
  balancer::LinearPlant plant{};
  std::string source;            // what the plant came from, for the report and the drop-in
  std::optional<double> period_ms;  // the service's, when the source says it
};

Design from_sim_plant(const std::string& path) {
  Design d;
  sim::PlantParams p;
  if (!path.empty()) {
    const config::Config cfg = config::load_config(path);
    const toml::node* plant = cfg.document ? cfg.document->at_path("sim.plant").node() : nullptr;
    if (plant == nullptr) {
      throw std::runtime_error(fmt::format(
          "{}: has no [sim.plant] table (a simulator's config, such as /usr/share/cubed/sim.toml, has one); for the "
          "cube identified by cubeid use --model {}",
          path, path));
    }
    p = sim::read_sim_config(cfg).plant;
    d.period_ms = cfg.service.period_ms;
    d.source = "[sim.plant] of " + path;
  } else {
    d.source = "the simulator's default plant";
  }
  d.plant = {p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m,
             (p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m) * p.gravity_m_s2,
             p.wheel_inertia_kg_m2, p.pivot_friction_nm_s, p.wheel_friction_nm_s};
  return d;
}

// The [estimator.model] of a cubed config with its drop-ins, or of the model drop-in alone
// (cubeid's 60-model.toml): read by the service's own loader, so a key it would refuse is refused.
Design from_model(const std::string& path, double wheel_inertia_kg_m2) {
  const toml::table first = config::parse_toml(config::read_config_file(path), path);
  config::Config cfg;
  Design d;
  if (first.contains("bus")) {
    cfg = config::load_config(path);
    d.period_ms = cfg.service.period_ms;
    d.source = "[estimator.model] of " + path + (cfg.files.size() > 1 ? " and its drop-ins" : "");
  } else {
    if (!first.at_path("estimator.model").is_table()) {
      throw std::runtime_error(fmt::format(
          "{}: has no [estimator.model] table (expected cubed's config, /etc/cubed/cubed.toml, or the drop-in "
          "`cubeid fit` writes, /etc/cubed/cubed.toml.d/60-model.toml)",
          path));
    }
    // A drop-in alone: checked as the service checks it, with the service's other sections at
    // their defaults (appended, so that errors keep the file's own line numbers).
    cfg = config::parse_config(config::read_config_file(path) + "\n[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n",
                               path);
    d.source = "[estimator.model] of " + path;
  }
  const auto& m = cfg.estimator.model;
  d.plant = {m.inertia_kg_m2, m.mass_distance_kg_m * cfg.estimator.g_mps2, wheel_inertia_kg_m2, m.pivot_friction_nm_s,
             m.wheel_friction_nm_s};
  return d;
}

void print_design(const balancer::Discrete& d, const Eigen::RowVector3d& k, double dt_s) {
  fmt::print("# closed loop with the one period of delay the balancer has (z, and as s = ln(z)/T):\n");
  for (const std::complex<double> z : balancer::delayed_poles(d, k)) {
    const std::complex<double> s = std::log(z) / dt_s;
    const double wn = std::abs(s);
    fmt::print("#   pole z = {:+.5f} {:+.5f}i  |z| = {:.5f}   s: {:.3g} rad/s, damping {:.3f}\n", z.real(), z.imag(),
               std::abs(z), wn, wn > 0 ? -s.real() / wn : 1.0);
  }
  const balancer::Margins m = balancer::margins(d, k, dt_s);
  if (m.gain_high == 0) {
    fmt::print("# NOT STABLE with one period of delay: no margins\n");
    return;
  }
  fmt::print("# gain margin: stable for the gains scaled by {:.3g} to {:.3g} ({:+.1f} dB, {:+.1f} dB)\n", m.gain_low,
             m.gain_high, 20 * std::log10(m.gain_low), std::isfinite(m.gain_high) ? 20 * std::log10(m.gain_high) : INFINITY);
  if (m.crossover_found) {
    fmt::print("# phase margin: {:.1f} deg at {:.3g} rad/s ({:.3g} Hz): {:.1f} ms more delay before it goes unstable\n",
               m.phase_margin_deg, m.crossover_rad_s, m.crossover_rad_s / (2 * M_PI), m.delay_margin_s * 1e3);
  } else {
    fmt::print("# phase margin: |L| never crosses 1 below Nyquist\n");
  }
  const double phi0 = M_PI / 180.0;
  const balancer::TiltResponse r = balancer::tilt_response(d, k, phi0, dt_s, 5.0);
  fmt::print("# from 1 deg at rest: peak torque {:.3f} N m at {:.0f} ms, peak wheel speed {:.1f} rad/s, "
             "overshoot {:.3f} deg, ",
             r.peak_torque_nm, r.peak_torque_s * 1e3, r.peak_wheel_speed_rad_s, r.overshoot_rad * 180.0 / M_PI);
  if (r.settle_s >= 0) fmt::print("within 0.05 deg after {:.2f} s\n", r.settle_s);
  else fmt::print("not within 0.05 deg after 5 s\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cube-balancer-lqr - the balancer's state-feedback gains K (u = -K [phi, phi_dot, psi_dot])\n\n"
      "By discrete LQR on the cube linearised about upright, zero-order hold over one period;\n"
      "weights by Bryson's rule, 1/(largest acceptable value)^2. The plant is, in order:\n"
      "  --model FILE  the cube identified by `cubeid fit`: [estimator.model] of cubed's config\n"
      "                with its drop-ins, or of the drop-in 60-model.toml alone; the wheel's own\n"
      "                inertia is not identified: give it with --wheel-inertia;\n"
      "  --config FILE the [sim.plant] of a simulator's config;\n"
      "  neither       the simulator's default plant.\n"
      "It prints the gains as balancer.toml's [gains], and the closed loop as the balancer runs it\n"
      "(the torque one period after the sample): its poles, gain and phase margins, and its\n"
      "response to 1 deg of tilt. --write puts the gains in the drop-in\n"
      "BALANCER_CONFIG.d/50-gains.toml, which `cube-balancer` reads after balancer.toml.\n\n"
      "Exit status: 0 ok, 1 refused (a bad file, no stable design), 2 bad arguments.",
      "cube-balancer-lqr"};
  std::string config_path, model_path, balancer_config = balancer::kDefaultConfigPath;
  double period_ms = 5.0, phi_deg = 1.0, phi_dot = 0.5, wheel = 100.0, torque = 0.2, wheel_inertia = 0.0;
  bool write = false;
  auto* model_opt = app.add_option("--model", model_path, "cubed config (with drop-ins) or model drop-in to design for");
  auto* config_opt = app.add_option("--config", config_path, "Simulator config whose [sim.plant] to design for")
                         ->excludes(model_opt);
  auto* inertia_opt = app.add_option("--wheel-inertia", wheel_inertia,
                                     "With --model: the wheel's inertia about its axle, kg m^2 (a disc: m r^2 / 2)")
                          ->check(CLI::Range(1e-7, 0.1))
                          ->needs(model_opt);
  model_opt->needs(inertia_opt);
  auto* period_opt = app.add_option("--period-ms", period_ms, "Control period, ms (default: the config's, else 5)");
  app.add_option("--max-phi-deg", phi_deg, "Acceptable phi, degrees")->capture_default_str();
  app.add_option("--max-phi-dot", phi_dot, "Acceptable phi_dot, rad/s")->capture_default_str();
  app.add_option("--max-wheel-speed", wheel, "Acceptable wheel speed, rad/s")->capture_default_str();
  app.add_option("--max-torque", torque, "Acceptable torque, N m")->capture_default_str();
  app.add_flag("--write", write, "Write the gains to BALANCER_CONFIG.d/50-gains.toml");
  app.add_option("--balancer-config", balancer_config, "The balancer's config, beside which the drop-in goes")
      ->capture_default_str();
  (void)config_opt;
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;
  try {
    const Design design = model_path.empty() ? from_sim_plant(config_path) : from_model(model_path, wheel_inertia);
    if (period_opt->count() == 0 && design.period_ms) period_ms = *design.period_ms;
    const double dt_s = period_ms * 1e-3;
    const double phi = phi_deg * M_PI / 180.0;
    const balancer::Weights w{{1 / (phi * phi), 1 / (phi_dot * phi_dot), 1 / (wheel * wheel)}, 1 / (torque * torque)};
    const auto d = balancer::discretise(design.plant, dt_s);
    const auto k = balancer::lqr_gain(d, w);
    const balancer::LinearPlant& p = design.plant;
    const std::string header =
        fmt::format("# discrete LQR for {}: J {:.6g} kg m^2, m l g {:.6g} N m/rad, wheel {:.4g} kg m^2, C_b {:.4g}, "
                    "C_w {:.4g} N m s/rad\n# period {} ms, Q = diag({:.6g}, {:.6g}, {:.6g}), R = {:.6g}\n",
                    design.source, p.body_inertia_kg_m2, p.gravity_torque_nm, p.wheel_inertia_kg_m2,
                    p.pivot_friction_nm_s, p.wheel_friction_nm_s, period_ms, w.q_diag[0], w.q_diag[1], w.q_diag[2], w.r);
    const std::string gains = fmt::format("k_phi = {:.6g}\nk_phi_dot = {:.6g}\nk_wheel = {:.6g}\n", k(0), k(1), k(2));
    fmt::print("{}", header);
    print_design(d, k, dt_s);
    fmt::print("{}", gains);
    const bool stable = balancer::delayed_spectral_radius(d, k) < 1.0;
    if (!stable) {
      std::fprintf(stderr, "cube-balancer-lqr: the design is not stable with the balancer's one period of delay: "
                           "nothing %s\n", write ? "written" : "to use");
      return 1;
    }
    if (write) {
      const std::string text = header +
                               "# Written by cube-balancer-lqr; read after balancer.toml. `cube-balancer --check-config` "
                               "checks it,\n# `systemctl restart cube-balancer` applies it.\n[gains]\n" + gains;
      const std::string written = config::write_dropin(balancer_config, kGainsDropIn, text);
      fmt::print("Wrote {}: `cube-balancer --check-config {}` checks it, `sudo systemctl restart cube-balancer` "
                 "applies it.\n",
                 written, balancer_config);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cube-balancer-lqr: %s\n", e.what());
    return 1;
  }
}
