// A number key's valid range, as a parameter table declares it beside its struct
// (sim/plant_params.hpp, sim/sensor_model_params.hpp) and the loader checks it
// (table_reader.hpp). No TOML here: a component's own validate() uses it too.
#pragma once

#include <string>

namespace cubed::config {

struct NumberRange {
  double lo;
  double hi;
  bool lo_open = false;  // (lo, ... instead of [lo, ...
  bool hi_open = false;
  std::string text() const;  // "[1, 100]", "(0, 1]"
  bool contains(double value) const noexcept;  // false for NaN
};

}  // namespace cubed::config
