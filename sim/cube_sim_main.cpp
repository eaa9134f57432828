// cube-sim: runs the cube simulator in virtual time and writes what the service would have
// read at each data-ready edge (the raw log, with the motor driver's report) and the plant's
// true state and inputs at that edge.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cli/command_line.hpp"
#include "config/config.hpp"
#include "logfmt/csv_row.hpp"
#include "logfmt/drive_columns.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "sim/cube_sim.hpp"
#include "sim/raw_sampler.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"

namespace {

// Virtual CLOCK_MONOTONIC at t = 0: past 2³² ns on purpose, so 32-bit time bugs show.
constexpr int64_t kStartNs = 10'000'000'000;

// The raw log with the motor driver's columns after the fresh flags. The raw columns come from
// logfmt's RawLogWriter (into a scratch line, so their format exists once, as cubestat --record
// does it) and format_drive appends the drive columns (logfmt/drive_columns.hpp).
class RawDriveLogWriter {
 public:
  explicit RawDriveLogWriter(std::ostream& out) : out_(out), raw_(scratch_) {
    std::vector<std::string_view> columns(cubed::logfmt::kRawColumns.begin(), cubed::logfmt::kRawColumns.end());
    columns.insert(columns.end(), cubed::logfmt::kRawFreshColumns.begin(), cubed::logfmt::kRawFreshColumns.end());
    columns.insert(columns.end(), cubed::logfmt::kDriveColumns.begin(), cubed::logfmt::kDriveColumns.end());
    cubed::logfmt::write_header(out_, columns);
  }
  void write(const cubed::logfmt::RawRow& row, const cubed::logfmt::DriveRow& drive) {
    scratch_.str({});
    raw_.write(row);
    std::string line = scratch_.str();
    if (!line.empty() && line.back() == '\n') line.pop_back();
    line += cubed::logfmt::format_drive(drive);
    line.push_back('\n');
    out_.write(line.data(), static_cast<std::streamsize>(line.size()));
  }

 private:
  std::ostream& out_;
  std::ostringstream scratch_;
  cubed::logfmt::RawLogWriter raw_;  // writes its header into scratch_ once, then one row per write
};

std::ofstream open_out(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw std::runtime_error(fmt::format("cannot open '{}' for writing", path));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cubed;
  CLI::App app{
      "cube-sim - simulate the self-balancing cube and write the raw IMU log and the truth\n\n"
      "Runs the rigid-body plant (cube face on its edge, reaction wheel, motor, brake, floor at\n"
      "+-45 deg) and two LSM9DS0 models in virtual time. At every data-ready edge k*period it\n"
      "takes each die's newest conversion as the fake chip's registers would hold it (each die\n"
      "samples on its own free-running clock; sensor 1's accelerometer converts exactly at the\n"
      "edges, its DRDY being the loop's data-ready), and writes one raw-log row (int16 register\n"
      "values in chip axes) and one truth row (the plant's state at the edge time).\n"
      "Accelerometers at 1/period (200 Hz at the default 5 ms; +-2 g, 0.061 mg/LSB), gyros at\n"
      "380 Hz (+-245 dps, 8.75 mdps/LSB).\n"
      "Parameters come from --config FILE and its drop-ins FILE.d/*.toml (default\n"
      "/etc/cubed/cubed.toml when it exists): the file's [sim.plant] and [sim.sensors.*] tables (the\n"
      "same cubed.toml / sim.toml the service reads), its [sim] scenario and its service.period_ms,\n"
      "so cube-sim and cube-replay --config FILE agree on geometry, mounting and sensor parameters.\n"
      "Without --config and without that file: the built-in defaults of PlantParams and\n"
      "SensorModelParams. Options given on the command line override the file.\n"
      "Edge times start at 10 s of virtual CLOCK_MONOTONIC.\n\n"
      "Scenarios (--scenario):\n" +
      std::string(sim::scenario_help()) +
      "\nOutput formats:\n"
      "  raw:   t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,...,s2_gz,\n"
      "         s1_a_fresh,s1_g_fresh,s2_a_fresh,s2_g_fresh,\n"
      "         wheel_speed,motor_torque_nm,brake,drive_fresh\n"
      "  truth: t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed,motor_torque_nm,brake\n"
      "         (rad, rad/s, rad/s^2, rad, rad/s, N m, 0/1)\n"
      "  The drive columns are the motor driver's report at each edge, as cubestat --record writes\n"
      "  it on the cube: wheel_speed = the wheel relative to the body at the edge, motor_torque_nm =\n"
      "  the mean torque the motor applied over the period that ended at the edge (0 with the motor\n"
      "  off, clamped to sim.plant.motor_max_torque_nm), brake = 1 if the brake was engaged at any\n"
      "  time in that period, drive_fresh = 1 (the simulated driver reports every period).\n"
      "  cube-replay and accuracy hand them to the model estimator mode; cubeid fit reads the truth.\n\n"
      "Exit status: 0 on success, 1 on a runtime error, 2 on bad arguments.",
      "cube-sim"};
  std::string config_path;
  std::string scenario_spec;
  double duration_s = 0.0;
  std::string raw_path;
  std::string truth_path;
  uint64_t seed = 1;
  double period_ms = 5.0;
  bool ideal = false;
  auto* config_opt = app.add_option("--config", config_path,
                                    "cubed TOML configuration (e.g. config/sim.toml) for plant, sensors, scenario, "
                                    "period; default /etc/cubed/cubed.toml when it exists, else built-in defaults");
  auto* scenario_opt =
      app.add_option("--scenario", scenario_spec, "Scenario NAME[:DEG], see above (e.g. static:15, balance, jumpup); "
                                                  "required without --config");
  app.add_option("--duration", duration_s, "Simulated time in seconds")->required()->check(cubed::cli::seconds(0, 86400));
  app.add_option("--out", raw_path, "Raw log CSV to write")->required();
  app.add_option("--truth", truth_path, "Truth CSV to write")->required();
  auto* seed_opt =
      app.add_option("--seed", seed, "Seed of all random draws (noise, biases, clock errors, taps); default 1 or "
                                     "the file's sim.sensors.seed");
  auto* period_opt =
      app.add_option("--period-ms", period_ms, "Data-ready period in ms; sensor 1's accelerometer ODR is 1000/period; "
                                               "default 5 or the file's service.period_ms")
          ->check(CLI::Range(1.0, 100.0));
  app.add_flag("--ideal", ideal, "Ideal sensors: no noise, offsets, gain errors, biases or clock errors (axis signs stay)");
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;

  sim::PlantParams plant_params;
  sim::SensorModelParams sensor_params;
  // As cubestat: the installed configuration if there is one, so on the cube cube-sim simulates
  // the cube the service is configured for; elsewhere the defaults the tests and docs use.
  if (config_opt->count() == 0 && ::access(config::kDefaultConfigPath, F_OK) == 0)
    config_path = config::kDefaultConfigPath;
  if (!config_path.empty()) {
    try {
      const config::Config cubed = config::load_config(config_path);
      const sim::SimConfig cfg = sim::read_sim_config(cubed);
      plant_params = cfg.plant;
      sensor_params = cfg.sensors;
      if (scenario_opt->count() == 0) scenario_spec = cfg.sim.scenario;
      if (seed_opt->count() == 0) seed = cfg.sensors.seed;
      if (period_opt->count() == 0) period_ms = cubed.service.period_ms;
    } catch (const config::ConfigError& e) {
      std::cerr << "cube-sim: " << e.what() << '\n';
      return config::kConfigErrorExitStatus;
    }
  } else if (scenario_opt->count() == 0) {
    std::cerr << "cube-sim: --scenario is required without --config (see --help)\n";
    return 2;
  }
  if (ideal) {
    // The mounting (radius, axis signs) is geometry, not an error: keep the file's.
    sim::SensorModelParams clean = sim::SensorModelParams::ideal();
    for (std::size_t c = 0; c < 2; ++c) {
      clean.chips[c].radius_m = sensor_params.chips[c].radius_m;
      clean.chips[c].axis_sign = sensor_params.chips[c].axis_sign;
    }
    clean.accel_sensitivity_mg_per_lsb = sensor_params.accel_sensitivity_mg_per_lsb;
    clean.gyro_sensitivity_mdps_per_lsb = sensor_params.gyro_sensitivity_mdps_per_lsb;
    clean.standard_gravity_m_s2 = sensor_params.standard_gravity_m_s2;
    sensor_params = clean;
  }
  sensor_params.seed = seed;

  try {
    const sim::Plant scratch(plant_params);  // for the scenario's gains
    sim::CubeSimulator sim(plant_params, sensor_params, sim::parse_scenario(scenario_spec, scratch, seed));

    const int64_t period_ns = config::ms_to_ns(period_ms);
    sim.anchor(kStartNs);

    std::ofstream raw_file = open_out(raw_path);
    std::ofstream truth_file = open_out(truth_path);
    RawDriveLogWriter raw(raw_file);
    static constexpr std::string_view kTruthExtra[] = {"wheel_speed", "motor_torque_nm", "brake"};
    logfmt::StateLogWriter truth(truth_file, kTruthExtra);

    const auto edges = static_cast<int64_t>(std::floor(duration_s * 1e9 / static_cast<double>(period_ns)));
    // The dies at the rates cubed configures (RawSampler::as_configured).
    sim::RawSampler sampler = sim::RawSampler::as_configured(period_ns);
    for (int64_t k = 1; k <= edges; ++k) {
      const int64_t edge_ns = kStartNs + k * period_ns;
      const logfmt::RawRow row = sampler.sample(sim, edge_ns);
      // latest() advanced the plant to this edge: the totals are the sub-steps since the previous
      // edge, exactly (k−1, k] when the sub-step divides the period (sim.toml: 0.25 ms into 5 ms).
      const sim::Truth t = sim.truth_at(edge_ns);
      const sim::DriveTotals interval = sim.take_drive_totals();
      logfmt::DriveRow drive;
      drive.wheel_speed_rad_s = t.wheel_speed;
      // substeps ≥ 1: the period (≥ 1 ms) is never shorter than a sub-step (≤ 1 ms).
      drive.motor_torque_nm = interval.motor_torque_sum_nm / static_cast<double>(interval.substeps);
      drive.brake = interval.braked_substeps > 0;
      drive.fresh = true;
      raw.write(row, drive);
      const double extra[] = {t.wheel_speed, drive.motor_torque_nm, drive.brake ? 1.0 : 0.0};
      truth.write({t, t.theta}, extra);
    }
    raw_file.flush();
    truth_file.flush();
    if (!raw_file || !truth_file) {
      throw std::runtime_error(fmt::format("writing '{}' or '{}' failed", raw_path, truth_path));
    }
  } catch (const std::exception& e) {
    std::cerr << "cube-sim: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
