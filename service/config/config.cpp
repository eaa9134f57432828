#include "config/config.hpp"

#include <ostream>
#include <vector>

#include <toml++/toml.h>

#include "config/config_file.hpp"
#include "config/config_layers.hpp"
#include "config/shm_names.hpp"
#include "config/sections.hpp"

namespace cubed::config {
namespace {

Config read_document(const toml::table& document, const std::string& name, std::vector<std::string> files) {
  Config config;
  config.path = name;
  config.files = std::move(files);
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
  return read_document(parse_toml(text, name), name, {name});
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

Config load_config(const std::string& path) {
  LayeredToml layered = read_layered_toml(path);
  return read_document(layered.document, path, std::move(layered.files));
}

int check_config(const std::string& path, std::ostream& out) {
  Config config;
  try {
    config = load_config(path);
  } catch (const ConfigError& error) {
    out << error.what() << '\n';
    return kConfigErrorExitStatus;
  }
  // Which files made it: a drop-in the operator forgot (or one that is not there) shows here.
  out << path << ": ok\n";
  for (const std::string& file : config.files) out << "  read " << file << '\n';
  if (config.files.size() == 1) out << "  (no drop-ins: no *.toml in " << dropin_directory(path) << "/)\n";
  return 0;
}

}  // namespace cubed::config
