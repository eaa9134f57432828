#include "estimator/params.hpp"

#include <cmath>
#include <sstream>
#include <type_traits>

#include "estimator/param_table.hpp"

namespace cubed::estimator {

namespace {

// "<section>.<key>: expected <range>, got <value>" when value is outside the range or NaN.
std::string outside(const char* section, const char* key, double value, const Range& r) {
  const bool ok = std::isfinite(value) && (r.lo_open ? value > r.lo : value >= r.lo) && value <= r.hi;
  if (ok) return {};
  std::ostringstream message;
  message << section << "." << key << ": expected " << (r.lo_open ? "(" : "[") << r.lo << ", " << r.hi
          << "], got " << value;
  return message.str();
}

}  // namespace

std::string check(const Params& p) {
  // Not a key (service.period_ms sets it), but every filter is built for it.
  if (std::string e = outside("estimator", "nominal_period_s", p.nominal_period_s, kNominalPeriodRange); !e.empty())
    return e;
  std::string error;
  for_each_param(p, [&](const char* section, const char* key, const auto& field, const Range& r, const char*) {
    if (error.empty()) error = outside(section, key, static_cast<double>(field), r);
  });
  if (!error.empty()) return error;
  if (!radii_apart(p.r1_m, p.r2_m)) {
    std::ostringstream message;
    message << "geometry.r1_m, geometry.r2_m: expected radii at least 1 mm apart, got " << p.r1_m << " and "
            << p.r2_m;
    return message.str();
  }
  return {};
}

}  // namespace cubed::estimator
