// [sim] -> SimParams, [sim.plant] -> PlantParams, [sim.sensors] [sim.sensors.chip1|chip2] ->
// SensorModelParams. Ranges: sim/plant_params.hpp and sensor_model_params.hpp.
#include "sim/sim_config.hpp"

#include <stdexcept>

#include <cubed/shm/names.hpp>

#include "config/shm_names.hpp"
#include "config/table_reader.hpp"
#include "sim/plant.hpp"
#include "sim/scenario.hpp"

namespace cubed::sim {
namespace {

using config::TableReader;

void read_plant(TableReader& sim, PlantParams& p) {
  TableReader t = sim.table("plant");
  t.number("body_mass_kg", p.body_mass_kg, {0, 10, true}, "kg");
  t.number("body_com_distance_m", p.body_com_distance_m, {0, 0.5, true}, "metres");
  t.number("body_inertia_kg_m2", p.body_inertia_kg_m2, {0, 1, true}, "kg m^2");
  t.number("wheel_mass_kg", p.wheel_mass_kg, {0, 2, true}, "kg");
  t.number("wheel_distance_m", p.wheel_distance_m, {0, 0.5, true}, "metres");
  t.number("wheel_inertia_kg_m2", p.wheel_inertia_kg_m2, {0, 0.1, true}, "kg m^2");
  t.number("pivot_friction_nm_s", p.pivot_friction_nm_s, {0, 0.1}, "N m s/rad");
  t.number("wheel_friction_nm_s", p.wheel_friction_nm_s, {0, 0.01}, "N m s/rad");
  t.number("motor_max_torque_nm", p.motor_max_torque_nm, {0, 5, true}, "N m");
  t.number("brake_max_torque_nm", p.brake_max_torque_nm, {0, 50, true}, "N m");
  t.number("brake_damping_nm_s", p.brake_damping_nm_s, {0, 2, true}, "N m s/rad");
  t.number("floor_angle_deg", p.floor_angle_deg, {0, 90, true}, "degrees");
  t.number("floor_stiffness_nm_per_rad", p.floor_stiffness_nm_per_rad, {0, 1e5, true}, "N m/rad");
  t.number("floor_damping_nm_s_per_rad", p.floor_damping_nm_s_per_rad, {0, 100}, "N m s/rad");
  t.number("gravity_m_s2", p.gravity_m_s2, {0, 20, true}, "m/s^2");
  t.number("theta_deg", p.theta_deg, {-10, 10}, "degrees");
  t.number("substep_s", p.substep_s, {1e-5, 1e-3}, "seconds");
  t.finish();
}

void read_chip(TableReader& sensors, const char* key, ChipModelParams& c) {
  TableReader t = sensors.table(key);
  t.number("radius_m", c.radius_m, {1e-4, 0.5}, "metres");
  t.signs3("axis_sign", c.axis_sign);
  t.numbers3("accel_offset_mg", c.accel_offset_mg, {-200, 200}, "mg");
  t.numbers3("accel_gain_error", c.accel_gain_error, {-0.2, 0.2}, "");
  t.numbers3("gyro_zero_rate_dps", c.gyro_zero_rate_dps, {-30, 30}, "dps");
  t.numbers3("gyro_gain_error", c.gyro_gain_error, {-0.2, 0.2}, "");
  t.finish();
}

void read_sensor_model(TableReader& sim, SensorModelParams& p) {
  TableReader t = sim.table("sensors");
  read_chip(t, "chip1", p.chips[0]);
  read_chip(t, "chip2", p.chips[1]);
  t.number("accel_noise_mg_rms", p.accel_noise_mg_rms, {0, 50}, "mg rms");
  t.number("gyro_noise_dps_rms", p.gyro_noise_dps_rms, {0, 10}, "dps rms");
  t.number("accel_bias_sigma_mg", p.accel_bias_sigma_mg, {0, 200}, "mg");
  t.number("gyro_bias_sigma_dps", p.gyro_bias_sigma_dps, {0, 30}, "dps");
  t.number("clock_error_max", p.clock_error_max, {0, 0.05}, "");
  t.number("clock_phase", p.clock_phase, {-1, 0.999}, "fraction of a period, -1 = drawn");
  t.number("accel_sensitivity_mg_per_lsb", p.accel_sensitivity_mg_per_lsb, {1e-3, 10}, "mg/LSB");
  t.number("gyro_sensitivity_mdps_per_lsb", p.gyro_sensitivity_mdps_per_lsb, {1e-2, 100}, "mdps/LSB");
  t.number("standard_gravity_m_s2", p.standard_gravity_m_s2, {1, 20}, "m/s^2");
  int64_t seed = int64_t(p.seed);
  t.integer("seed", seed, 0, INT64_MAX, "random seed");
  p.seed = uint64_t(seed);
  t.finish();
}

// Empty (derive from [shm] name) or a POSIX shm name (cubed/shm/names.hpp).
bool valid_channel_name(const std::string& name) { return name.empty() || shm::valid_name(name); }

bool valid_scenario(const std::string& spec) {
  try {
    const Plant plant{PlantParams{}};
    (void)parse_scenario(spec, plant, 1);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

SimConfig read_sim_config(const config::Config& cubed) {
  SimConfig config;
  if (!cubed.document) return config;  // built in code, not read: the defaults
  TableReader root(cubed.path, cubed.document.get(), "", config::SourcePosition{1, 1});
  TableReader sim = root.table("sim");
  sim.string("scenario", config.sim.scenario, valid_scenario,
             "a scenario: \"balance\", \"external:DEG\", \"static:DEG\", \"fall:DEG\", \"jumpup\" or "
             "\"face:z-up|z-down\"");
  const std::string channel = "\"\" or a POSIX shm name: " + shm::name_rule();
  sim.string("command_channel", config.sim.command_channel, valid_channel_name, channel);
  read_plant(sim, config.plant);
  read_sensor_model(sim, config.sensors);
  sim.finish();
  config.command_channel = config.sim.command_channel.empty() ? cubed.shm.name + ".command" : config.sim.command_channel;
  if (cubed.bus.kind == config::BusParams::Kind::fake)
    config::check_shm_names(cubed.path, {{config.sim.command_channel.empty() ? "shm.name" : "sim.command_channel",
                                          config.command_channel,
                                          config.sim.command_channel.empty() ? "shm.name + \".command\"" : ""}});
  return config;
}

SimConfig load_sim_config(const std::string& path) { return read_sim_config(config::load_config(path)); }

}  // namespace cubed::sim
