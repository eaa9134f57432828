// cubeid: system identification of the cube's dynamics (docs/physics.md §5) from recorded logs.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>

#include "cli/command_line.hpp"
#include "config/config.hpp"
#include "config/config_layers.hpp"
#include "config/dropin_writer.hpp"
#include "dynamics_fit.hpp"
#include "id_log.hpp"
#include "model_toml.hpp"

namespace {

// "  label = value +- standard error", the value to `digits` significant figures.
std::string estimate_text(std::string_view label, const cubed::cubeid::Estimate& e, int digits = 6) {
  return fmt::format("  {} = {:.{}g} +- {:.3g}", label, e.value, digits, e.standard_error);
}

void print_report(std::ostream& out, const cubed::cubeid::DynamicsFit& f, double window_ms) {
  out << fmt::format("cubeid fit: {} windows of {:g} ms, {} samples in them, {} left out (|phi| above the limit, "
                     "brake, not published as valid, no fresh motor report, not finite, or too short a run)\n",
                     f.windows, window_ms, f.samples_used, f.samples_excluded);
  out << "Model (sim/plant.hpp): phi_ddot = a sin(phi) - b_pivot phi_dot + b_wheel wheel_speed - c T_M,\n"
         "integrated over each window (the change of phi_dot); +- a block jackknife's standard error\n";
  out << estimate_text("a      ", f.a_rad_s2) << " 1/s^2   (m l g / J)\n";
  out << estimate_text("b_pivot", f.b_pivot_per_s) << " 1/s     (C_b / J)\n";
  out << estimate_text("b_wheel", f.b_wheel_per_s) << " 1/s     (C_w / J)\n";
  out << estimate_text("c      ", f.c_per_kg_m2) << " 1/(kg m^2)   (1 / J)\n";
  out << "Physical parameters:\n";
  out << estimate_text("J = Theta_K + m_w l^2", f.inertia_kg_m2) << " kg m^2\n";
  out << estimate_text("m l = m_K l_K + m_w l", f.mass_distance_kg_m) << " kg m\n";
  out << estimate_text("C_b (pivot)          ", f.pivot_friction_nm_s, 4) << " N m s/rad\n";
  out << estimate_text("C_w (wheel bearing)  ", f.wheel_friction_nm_s, 4)
      << fmt::format(" N m s/rad; in the commissioning report's form '- C_K phi_dot_w' (docs/physics.md section 5) "
                     "this is C_K = {:.4g}\n",
                     -f.wheel_friction_nm_s.value);
  out << fmt::format("Residual rms {:.4g} rad/s against the windows' phi_dot change of {:.4g} rad/s rms ({:.1f} %); "
                     "lag-1 correlation {:.2f}\n",
                     f.residual_rms_rad_s, f.delta_phi_dot_rms_rad_s,
                     f.delta_phi_dot_rms_rad_s > 0 ? 100 * f.residual_rms_rad_s / f.delta_phi_dot_rms_rad_s : 0.0,
                     f.residual_lag1_correlation);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cubed;
  CLI::App app{
      "cubeid - identify the cube's dynamics (docs/physics.md section 5) by linear least squares on\n"
      "the equation integrated over short windows (phi_dot's change, not the estimated phi_ddot)\n\n"
      "Input, either of:\n"
      "  a recording of the running service, `cubestat --record FILE` (each sample's estimate and\n"
      "  the motor driver's wheel speed and torque; rows not published as valid, or without a fresh\n"
      "  motor report, are left out);\n"
      "  a state log t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed,motor_torque_nm[,brake,drive_fresh]\n"
      "  (rad, rad/s, rad/s^2, rad, rad/s, N m), e.g. cube-sim --truth.\n"
      "The torque is the one applied over the interval ending at the row.\n\n"
      "The experiment that makes the parameters identifiable, free falls from near upright with\n"
      "the motor off (a, b_pivot) and torque steps (c, b_wheel), is `cube-balancer --identify`;\n"
      "record it with `cubestat --record FILE --duration 70`. See docs/calibration.md.\n\n"
      "Exit status: 0 ok, 1 refused or failed, 2 bad arguments.",
      "cubeid"};
  app.require_subcommand(1);
  std::string config_path, out_path;
  std::vector<std::string> inputs;
  double max_phi_deg = 40.0;
  double window_ms = 100.0;
  CLI::App* fit_cmd = app.add_subcommand("fit", "Fit J, m l, C_b, C_w from logs");
  config_path = config::kDefaultConfigPath;
  auto* config_opt = fit_cmd->add_option("--config", config_path,
                                         "The service's TOML config and its drop-ins (for geometry.g_mps2); the model "
                                         "drop-in goes beside it")
                         ->capture_default_str();
  fit_cmd->add_option("--in", inputs, "Recording(s) or log(s) to fit, concatenated (e.g. two identification runs)")
      ->required();
  bool no_write = false;
  auto* out_opt = fit_cmd->add_option("--out", out_path, "Write the [estimator.model] table here instead of the drop-in "
                                                         "CONFIG.d/60-model.toml");
  fit_cmd->add_flag("--no-write", no_write, "Print the fit only; write no table")->excludes(out_opt);
  fit_cmd->add_option("--max-phi-deg", max_phi_deg, "Leave out rows with |phi| above this (the floor is at 45 deg)")
      ->check(CLI::Range(1.0, 44.0));
  fit_cmd->add_option("--window-ms", window_ms, "Integrate the equation over windows this long (the fit compares the "
                                                "change of phi_dot in each)")
      ->capture_default_str()
      ->check(CLI::Range(10.0, 2000.0));
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;
  if (const auto status = cli::check_default_config(app, config_opt->count() > 0, config_path)) return *status;
  try {
    const config::Config cfg = config::load_config(config_path);
    std::vector<cubeid::IdSample> samples;
    for (const std::string& path : inputs) {
      const std::vector<cubeid::IdSample> part = cubeid::read_id_log(path);
      samples.insert(samples.end(), part.begin(), part.end());
    }
    cubeid::FitOptions options;
    options.g_mps2 = cfg.estimator.g_mps2;
    options.max_phi_rad = max_phi_deg * std::numbers::pi / 180.0;
    options.window_ns = static_cast<int64_t>(window_ms * 1e6);
    const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, options);
    print_report(std::cout, fit, window_ms);
    if (!no_write) {
      const std::string dropin = config::dropin_directory(config_path) + "/" + config::kModelDropIn;
      std::string header = fmt::format("Written by cubeid fit (config {}) from:\n", config_path);
      for (const std::string& path : inputs) header += "  " + path + "\n";
      if (!out_path.empty()) header += fmt::format("Copy it to {} to use it (a drop-in).\n", dropin);
      // The mode stays the operator's decision: the model mode is switched on in the main file
      // or its own drop-in (70-mode.toml), not as a side effect of a fit (docs/calibration.md).
      header += "The table takes effect with [estimator] mode = \"model\" (in the main file or a drop-in\n"
                "such as 70-mode.toml) and `systemctl restart cubed`.";
      std::ostringstream table;  // complete before the file is touched: a refusal writes nothing
      cubeid::write_model_toml(table, fit, header);
      for (const std::string& note : cubeid::model_table_notes(fit)) std::cout << "Note: " << note << '\n';
      if (out_path.empty()) {
        const std::string written = config::write_dropin(config_path, config::kModelDropIn, table.str());
        std::cout << fmt::format("Wrote {}: with [estimator] mode = \"model\", `sudo systemctl restart cubed` "
                                 "applies it (`cubed --check-config {}` lists the files it reads).\n",
                                 written, config_path);
      } else {
        config::write_output_file(out_path, table.str());
        std::cout << fmt::format("Wrote {}.\n", out_path);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "cubeid: " << e.what() << '\n';
    return 1;
  }
}
