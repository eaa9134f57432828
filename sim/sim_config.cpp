// [sim] -> SimParams, [sim.plant] -> PlantParams, [sim.sensors] [sim.sensors.chip1|chip2] ->
// SensorModelParams. Ranges: sim/plant_params.hpp and sensor_model_params.hpp.
#include "sim/sim_config.hpp"

#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>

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
  for_each_plant_param(p, [&t](const char* key, double& field, const config::NumberRange& range, const char* unit) {
    t.number(key, field, range, unit);
  });
  t.finish();
}

// Reads the number keys of for_each_chip_param's list into c. inner: the chip nearer the pivot
// (the sensor model's geometry: r1 < r2), or nullptr.
void read_chip(TableReader& sensors, const char* key, ChipModelParams& c, const ChipModelParams* inner) {
  TableReader t = sensors.table(key);
  t.signs3("axis_sign", c.axis_sign);
  for_each_chip_param(c, [&t](const char* name, auto& field, const config::NumberRange& range, const char* unit) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>)
      t.number(name, field, range, unit);
    else
      t.numbers3(name, field, range, unit);
  });
  if (inner != nullptr && !(c.radius_m > inner->radius_m))
    t.fail("radius_m", fmt::format("{} (chip1.radius_m = {})", c.radius_m, inner->radius_m),
           "expected chip2 farther from the pivot than chip1");
  t.finish();
}

void read_sensor_model(TableReader& sim, SensorModelParams& p) {
  TableReader t = sim.table("sensors");
  read_chip(t, "chip1", p.chips[0], nullptr);
  read_chip(t, "chip2", p.chips[1], &p.chips[0]);
  for_each_sensor_param(p, [&t](const char* key, double& field, const config::NumberRange& range, const char* unit) {
    t.number(key, field, range, unit);
  });
  t.number("clock_phase", p.clock_phase, {-1, kClockPhaseRange.hi}, "fraction of a period, -1 = drawn");
  if (!valid_clock_phase(p.clock_phase))
    t.fail("clock_phase", fmt::format("{}", p.clock_phase),
           "expected -1 (drawn) or a fraction of a period in " + kClockPhaseRange.text());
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
