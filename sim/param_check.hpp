// How the simulator's validate() functions refuse a parameter (plant.cpp, sensor_model_params.cpp):
// std::invalid_argument "sim.KEY = VALUE: expected WHAT", KEY dotted below [sim] as in the file.
#pragma once

#include <stdexcept>
#include <string>

#include "config/number_range.hpp"

namespace cubed::sim {

[[noreturn]] inline void refuse_param(const std::string& key, const std::string& value, const std::string& expected) {
  throw std::invalid_argument("sim." + key + " = " + value + ": expected " + expected);
}

// Refuses value unless range contains it (NaN never does); unit as the table declares it.
inline void check_param(const std::string& key, double value, const config::NumberRange& range, const char* unit) {
  if (!range.contains(value))
    refuse_param(key, std::to_string(value), std::string(unit) + (*unit ? " " : "") + "in " + range.text());
}

}  // namespace cubed::sim
