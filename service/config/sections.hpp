// One function per part of the file, each mapping its sections onto one component's struct.
// Internal to the loader (config.cpp calls them in file order).
#pragma once

#include "config/config.hpp"
#include "config/table_reader.hpp"

namespace cubed::config {

void read_service(TableReader& root, Config& config);      // [service] [shm] [bus] [data_ready]
void read_lsm9ds0(TableReader& root, Config& config);      // [lsm9ds0]
void read_estimator(TableReader& root, Config& config);    // [geometry] [estimator]
void read_calibration(TableReader& root, Config& config);  // [calibration.*]

}  // namespace cubed::config
