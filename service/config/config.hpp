// The whole configuration of cubed: one TOML file (default /etc/cubed/cubed.toml) and its
// drop-ins (/etc/cubed/cubed.toml.d/*.toml, e.g. the fitted calibration), read and validated
// completely before anything is opened. Aggregates the components' own parameter
// structs; section by section, see config/sections.hpp and the documented shipped files
// config/cubed.toml (the cube) and config/sim.toml (the simulated cube).
//
// Required keys: bus.kind and data_ready.kind (real or simulated must be explicit), and for
// data_ready.kind = "gpio" also data_ready.chip and data_ready.line (the wiring has no
// default). Every other key may be left out and keeps the default documented beside it.
#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "config/config_error.hpp"
#include "config/service_params.hpp"
#include "estimator/calibration.hpp"
#include "estimator/params.hpp"
#include "lsm9ds0/params.hpp"

namespace cubed::config {

inline constexpr const char* kDefaultConfigPath = "/etc/cubed/cubed.toml";

struct Config {
  ServiceParams service;
  ShmParams shm;
  BusParams bus;
  DataReadyParams data_ready;
  lsm9ds0::Params lsm9ds0;          // [bus] device, [bus.sensorN] addresses, [lsm9ds0] the rest
  estimator::Params estimator;      // [geometry] r1_m r2_m g_mps2, [estimator] the rest;
                                    // nominal_period_s is service.period_ms, not a key
  estimator::Calibration calibration;  // [calibration.sensorN.accel|gyro]
  std::string path;                 // the main file it came from
  std::vector<std::string> files;   // every file read: path, then its drop-ins in order
  // The merged document (path and its drop-ins, each value with the file and line that set
  // it). [sim] and below are the simulator's, read by its own loader (sim/sim_config.hpp);
  // this loader checks only that [sim] is a table. Null for a Config built in code.
  std::shared_ptr<const toml::table> document;
};

// Reads `path` and then its drop-ins, every *.toml in `path`.d/ in byte order of the names,
// merged (a later key wins, tables merge key by key, arrays are replaced whole;
// config/config_layers.hpp). Throws ConfigError for a missing or unreadable file, a syntax
// error, an unknown key, a wrong type, a value out of range, or inconsistent values, naming
// the file (main or drop-in) that set the key.
Config load_config(const std::string& path);
// Parses TOML text as if it were the file `name`, without drop-ins (for tests).
Config parse_config(std::string_view text, const std::string& name);

// Every shared-memory name the service will open or create (shm.name, the motor channel, on the
// simulated cube the command channel, defaults derived from shm.name) against shm::valid_name.
// load_config runs it; main again after --shm. Throws ConfigError naming the key.
void check_shm_names(const Config& config);

// `cubed --check-config FILE`: writes "FILE: ok" and a line per file read (FILE, its drop-ins),
// or the error, to `out`; returns the exit status (0, or kConfigErrorExitStatus). `also`, if
// set, checks what this loader leaves to others (the simulator's [sim]) and throws ConfigError.
int check_config(const std::string& path, std::ostream& out, const std::function<void(const Config&)>& also = {});

}  // namespace cubed::config
