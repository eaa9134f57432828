// Writes the identified parameters as the config's [estimator.model] table (read by
// service/config/read_estimator.cpp for mode = "model"), each key with its unit and the fit's
// standard error in the comment above it, so the operator pastes the table into cubed.toml.
// The table always loads: a friction fitted below 0 is written as 0 (noted in the comment), and
// an inertia or lever outside the loader's range throws std::invalid_argument (nothing written).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "dynamics_fit.hpp"

namespace cubed::cubeid {

void write_model_toml(std::ostream& out, const DynamicsFit& fit, const std::string& header_comment);
// One line per value the table does not hold as fitted (for the report).
std::vector<std::string> model_table_notes(const DynamicsFit& fit);

}  // namespace cubed::cubeid
