#include "config/config.hpp"

#include <ostream>
#include <vector>

#include <toml++/toml.h>

#include "config/config_file.hpp"
#include "config/shm_names.hpp"
#include "config/sections.hpp"

namespace cubed::config {
namespace {

Config read_document(const toml::table& document, const std::string& name) {
  Config config;
  config.path = name;
  TableReader root(name, &document, "", SourcePosition{1, 1});
  read_service(root, config);
  read_lsm9ds0(root, config);
  read_estimator(root, config);
  read_calibration(root, config);
  read_sim(root, config);
  root.finish();
  check_shm_names(config);
  return config;
}

}  // namespace

Config parse_config(std::string_view text, const std::string& name) {
  toml::table document;
  try {
    document = toml::parse(text, name);
  } catch (const toml::parse_error& error) {
    throw ConfigError(name, position_of(error.source()), {}, {},
                      "TOML syntax error: " + std::string(error.description()));
  }
  return read_document(document, name);
}

void check_shm_names(const Config& config) {
  std::vector<ShmNameUse> uses{{"shm.name", config.shm.name, ""}};
  uses.push_back({config.shm.motor_channel.empty() ? "shm.name" : "shm.motor_channel", config.shm.motor_channel_name(),
                  config.shm.motor_channel.empty() ? "shm.name + \".motor\"" : ""});
  if (config.bus.kind == BusParams::Kind::fake)
    uses.push_back({config.sim.command_channel.empty() ? "shm.name" : "sim.command_channel", config.sim_command_channel(),
                    config.sim.command_channel.empty() ? "shm.name + \".command\"" : ""});
  check_shm_names(config.path, uses);
}

Config load_config(const std::string& path) { return parse_config(read_config_file(path), path); }

int check_config(const std::string& path, std::ostream& out) {
  try {
    load_config(path);
  } catch (const ConfigError& error) {
    out << error.what() << '\n';
    return kConfigErrorExitStatus;
  }
  out << path << ": ok\n";
  return 0;
}

}  // namespace cubed::config
