#include "config/config.hpp"

#include <ostream>
#include <vector>

#include <toml++/toml.h>

#include "config/config_file.hpp"
#include "config/config_layers.hpp"
#include "config/shm_names.hpp"
#include "config/sections.hpp"
#include "config/timing_advice.hpp"

namespace cubed::config {
namespace {

Config read_document(toml::table document, const std::string& name, std::vector<std::string> files) {
  Config config;
  config.path = name;
  config.files = std::move(files);
  config.document = std::make_shared<const toml::table>(std::move(document));
  TableReader root(name, config.document.get(), "", SourcePosition{1, 1});
  read_service(root, config);
  read_lsm9ds0(root, config);
  read_estimator(root, config);
  read_calibration(root, config);
  (void)root.table("sim");  // the simulator's (sim/sim_config.hpp): only its type is checked here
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
  check_shm_names(config.path, uses);  // the simulator checks its command channel (sim_config.cpp)
}

Config load_config(const std::string& path) {
  LayeredToml layered = read_layered_toml(path);
  return read_document(std::move(layered.document), path, std::move(layered.files));
}

int check_config(const std::string& path, std::ostream& out, const std::function<void(const Config&)>& also) {
  Config config;
  try {
    config = load_config(path);
    if (also) also(config);
  } catch (const ConfigError& error) {
    out << error.what() << '\n';
    return kConfigErrorExitStatus;
  }
  // Which files made it: a drop-in the operator forgot (or one that is not there) shows here.
  out << path << ": ok\n";
  if (const std::string advice = deadline_advice(config); !advice.empty()) out << "  warning: " << advice << '\n';
  for (const std::string& file : config.files) out << "  read " << file << '\n';
  if (config.files.size() == 1) out << "  (no drop-ins: no *.toml in " << dropin_directory(path) << "/)\n";
  return 0;
}

}  // namespace cubed::config
