// cube-replay: runs the service's own estimator path (replay_sample.hpp) over a raw log.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/command_line.hpp"
#include "config/config.hpp"
#include "logfmt/format_error.hpp"
#include "offline/replay_log.hpp"
#include "recording_input.hpp"

namespace {

constexpr int kRuntimeErrorExitStatus = 1;
constexpr int kUsageExitStatus = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace cubed;
  CLI::App app{
      "cube-replay - run the cubed estimator offline over a raw IMU log\n\n"
      "Reads a raw log as cubed's ring, cube-sim --out or a recording on the cube writes it and feeds\n"
      "every row through exactly the code the service loop runs each cycle: the LSM9DS0 driver's\n"
      "decode (datasheet sensitivity, saturation flag), the loop's estimator input, the Estimator\n"
      "(calibration, plausibility checks, fused, baseline or model mode) and the published status bits.\n"
      "The geometry ([geometry]), filter tuning ([estimator], [estimator.model]), calibration\n"
      "([calibration.*]) and period (service.period_ms) come from --config (default\n"
      "/etc/cubed/cubed.toml) and its drop-ins, so replaying a log recorded by the service with the\n"
      "service's configuration reproduces what it published.\n\n"
      "Input (--in), one row per data-ready edge, int16 register values in chip axes:\n"
      "  t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,...,s2_gz\n"
      "  [,s1_a_fresh,s1_g_fresh,s2_a_fresh,s2_g_fresh]\n"
      "  Without the four fresh columns every sample counts as a new conversion.\n"
      "  Optional drive columns (the motor driver's report; cube-sim and cubestat --record write them):\n"
      "  wheel_speed,motor_torque_nm[,brake,drive_fresh]  (rad/s wheel vs body, N m over the period\n"
      "  ending at the row, 0/1, 0/1). Only --mode model uses them, as its inputs on rows with\n"
      "  drive_fresh = 1 (under the brake, its unmeasured torque is the model's disturbance); without\n"
      "  them the model mode has no inputs and publishes no valid sample. Baseline and fused ignore them.\n"
      "  An MCAP recording (cubestat --record FILE.mcap) is read as the CSV recording of the same\n"
      "  samples: its /cube/state messages, with their raw registers and drive columns.\n"
      "Output (--out):\n"
      "  t_ns,phi,phi_dot,phi_ddot,theta,status   (rad, rad/s, rad/s^2, rad; status = the shared\n"
      "  segment's status bits, bit 0 = valid; see shm/include/cubed/shm/layout.hpp)\n\n"
      "Example:\n"
      "  cube-sim --config config/sim.toml --scenario balance --duration 10 --out raw.csv --truth truth.csv\n"
      "  cube-replay --config config/sim.toml --in raw.csv --out est.csv --mode baseline\n"
      "  cube-replay --config config/sim.toml --in raw.csv --out est.csv --mode model\n\n"
      "Exit status: 0 on success, 1 on a malformed log or an I/O error (the message names file,\n"
      "line and column), 2 on bad arguments or a bad configuration.",
      "cube-replay"};
  std::string config_path;
  std::string in_path;
  std::string out_path;
  std::string mode;
  config_path = config::kDefaultConfigPath;
  auto* config_opt = app.add_option("--config", config_path,
                                    "cubed TOML configuration, with its drop-ins FILE.d/*.toml (e.g. config/sim.toml)")
                         ->capture_default_str();
  app.add_option("--in", in_path, "Raw log CSV, or a cubestat recording (CSV or MCAP), to read")->required();
  app.add_option("--out", out_path, "Estimate CSV to write (replaced)")->required();
  app.add_option("--mode", mode, "Estimator mode: fused (Kalman filter), baseline (the commissioning report's "
                                 "formulas) or model (EKF on [estimator.model]'s dynamics, needs the drive "
                                 "columns); default: the file's estimator.mode")
      ->check(CLI::IsMember({"fused", "baseline", "model"}))
      ->type_name("fused|baseline|model");
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;

  if (const auto status = cli::check_default_config(app, config_opt->count() > 0, config_path)) return *status;
  config::Config cfg;
  try {
    cfg = config::load_config(config_path);
  } catch (const config::ConfigError& e) {
    std::cerr << "cube-replay: " << e.what() << '\n';
    return config::kConfigErrorExitStatus;
  }
  if (mode == "baseline") cfg.estimator.mode = estimator::Mode::baseline;
  if (mode == "fused") cfg.estimator.mode = estimator::Mode::fused;
  if (mode == "model") cfg.estimator.mode = estimator::Mode::model;

  std::unique_ptr<std::istream> in;
  try {
    in = mcap::open_recording(in_path);  // a raw log or a cubestat recording, CSV or MCAP
  } catch (const std::exception& e) {
    std::cerr << "cube-replay: " << e.what() << '\n';
    return kRuntimeErrorExitStatus;
  }
  if (!in) {
    std::cerr << fmt::format("cube-replay: {}: cannot open the raw log for reading\n", in_path);
    return kRuntimeErrorExitStatus;
  }
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  if (!out) {
    std::cerr << fmt::format("cube-replay: {}: cannot open the estimate log for writing\n", out_path);
    return kRuntimeErrorExitStatus;
  }
  try {
    const replay::ReplaySummary summary = replay::replay_log(*in, in_path, out, cfg.estimator, cfg.calibration);
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("{}: writing failed", out_path));
    std::cerr << fmt::format("cube-replay: {} samples, {} valid{}{}\n", summary.rows, summary.valid,
                             summary.had_fresh_flags ? "" : " (no fresh columns: all taken as fresh)",
                             summary.had_drive ? fmt::format(", {} with a valid drive input", summary.drive_valid)
                             : cfg.estimator.mode == estimator::Mode::model
                                 ? " (no drive columns: the model mode has no inputs, so nothing is valid)"
                                 : "");
  } catch (const std::invalid_argument& e) {
    std::cerr << fmt::format("cube-replay: {}: {}\n", config_path, e.what());
    return kUsageExitStatus;
  } catch (const std::exception& e) {  // logfmt::FormatError names file, line and column itself
    std::cerr << "cube-replay: " << e.what() << '\n';
    return kRuntimeErrorExitStatus;
  }
  return 0;
}
