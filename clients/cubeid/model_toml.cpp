#include "model_toml.hpp"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

namespace cubed::cubeid {
namespace {

// The ranges service/config/read_estimator.cpp accepts for [estimator.model]: a table outside
// them would be refused by cubed, so cubeid says so here instead.
struct Range {
  double lo, hi;
};
constexpr Range kInertia{0, 1}, kMassDistance{0, 5}, kPivotFriction{0, 0.1}, kWheelFriction{0, 0.01};

void require_positive(const char* key, const Estimate& e, Range r) {
  if (!(e.value > r.lo && e.value <= r.hi))
    throw std::invalid_argument(fmt::format(
        "the fitted {} = {:.6g} +- {:.3g} is outside ({}, {}]: the recording cannot identify the cube (see "
        "docs/calibration.md for the experiment); no table written",
        key, e.value, e.standard_error, r.lo, r.hi));
}

// A friction coefficient dissipates, so it is >= 0. A fit can land below 0 when the term is
// small against the noise (the pivot friction is ~0.03 rad/s^2 of phi_ddot): written as 0,
// with the fitted value in the comment, so the table still loads.
std::string friction_line(const char* key, const char* what, const Estimate& e, Range r) {
  if (e.value < r.lo)
    return fmt::format("# {} N m s/rad: fitted {:.4g} +- {:.3g}, below 0 (not physical: a friction dissipates), "
                       "written as 0.\n{} = 0.0\n",
                       what, e.value, e.standard_error, key);
  if (e.value > r.hi)
    throw std::invalid_argument(fmt::format("the fitted {} = {:.6g} +- {:.3g} is above {}: no table written", key,
                                            e.value, e.standard_error, r.hi));
  return fmt::format("# {} N m s/rad, fitted +- {:.3g}.\n{} = {:.17g}\n", what, e.standard_error, key, e.value);
}

}  // namespace

std::vector<std::string> model_table_notes(const DynamicsFit& fit) {
  std::vector<std::string> notes;
  if (fit.pivot_friction_nm_s.value < 0)
    notes.push_back(fmt::format("C_b fitted {:.4g} < 0 is written as 0", fit.pivot_friction_nm_s.value));
  if (fit.wheel_friction_nm_s.value < 0)
    notes.push_back(fmt::format("C_w fitted {:.4g} < 0 is written as 0", fit.wheel_friction_nm_s.value));
  return notes;
}

void write_model_toml(std::ostream& out, const DynamicsFit& fit, const std::string& header_comment) {
  require_positive("inertia_kg_m2", fit.inertia_kg_m2, kInertia);
  require_positive("mass_distance_kg_m", fit.mass_distance_kg_m, kMassDistance);
  const std::string pivot =
      friction_line("pivot_friction_nm_s", "C_b, pivot friction (body against floor).", fit.pivot_friction_nm_s,
                    kPivotFriction);
  const std::string wheel = friction_line("wheel_friction_nm_s",
                                          "C_w, wheel-bearing friction; reacts on the body as +C_w * wheel_speed.",
                                          fit.wheel_friction_nm_s, kWheelFriction);
  std::istringstream lines(header_comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  out << "\n[estimator.model]\n";
  out << fmt::format("# J = Theta_K + m_w l^2, body inertia about the pivot. kg m^2, fitted +- {:.3g}.\n"
                     "inertia_kg_m2 = {:.17g}\n",
                     fit.inertia_kg_m2.standard_error, fit.inertia_kg_m2.value);
  out << fmt::format("# m l = m_K l_K + m_w l, gravity lever. kg m, fitted +- {:.3g}.\n"
                     "mass_distance_kg_m = {:.17g}\n",
                     fit.mass_distance_kg_m.standard_error, fit.mass_distance_kg_m.value);
  out << pivot << wheel;
}

}  // namespace cubed::cubeid
