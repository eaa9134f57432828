// [geometry] [estimator] -> estimator::Params; [calibration.sensorN.accel|gyro] ->
// estimator::Calibration. Keys and ranges: estimator/param_table.hpp and calibration.hpp; the
// estimator's own check() runs last, over what the drop-ins merged.
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

#include "config/config_layers.hpp"
#include "config/sections.hpp"
#include "estimator/param_table.hpp"

namespace cubed::config {
namespace {

void read_triad(TableReader& sensor, const char* key, const char* offset_unit, double offset_limit,
                estimator::TriadCalibration& triad) {
  TableReader t = sensor.table(key);
  std::array<double, 3> sign{}, scale{}, offset{};
  for (size_t i = 0; i < 3; ++i) {
    sign[i] = triad.axis[i].sign;
    scale[i] = triad.axis[i].scale;
    offset[i] = triad.axis[i].offset;
  }
  t.signs3("sign", sign);
  // The commissioning report's fitted sensitivities were off by percent, not by factors
  // (docs/physics.md §7).
  t.numbers3("scale", scale, {0.5, 2.0}, "");
  t.numbers3("offset", offset, {-offset_limit, offset_limit}, offset_unit);
  t.finish();
  for (size_t i = 0; i < 3; ++i) triad.axis[i] = {sign[i], scale[i], offset[i]};
}

}  // namespace

void read_estimator(TableReader& root, Config& config) {
  estimator::Params& p = config.estimator;
  TableReader geometry = root.table("geometry");
  TableReader t = root.table("estimator");
  // The baseline mode was called "seed" up to 0.1.0: refused naming the new word rather than
  // accepted, so an old file is corrected once instead of keeping a name the project dropped.
  if (t.string_value("mode") == "seed")
    t.fail("mode", "\"seed\"", "renamed: expected \"baseline\" (the same method: the commissioning report's "
                                 "formulas), or \"fused\" or \"model\"");
  t.choice("mode", p.mode,
           {{"fused", estimator::Mode::fused}, {"baseline", estimator::Mode::baseline}, {"model", estimator::Mode::model}});
  p.nominal_period_s = config.service.period_s();  // one source: service.period_ms
  TableReader model = t.table("model");
  // Every other key, its range and unit: estimator/param_table.hpp.
  estimator::for_each_param(p, [&](std::string_view section, const char* key, auto& field,
                                   const estimator::Range& r, const char* unit) {
    TableReader& reader = section == "geometry" ? geometry : section == "estimator" ? t : model;
    if constexpr (std::is_floating_point_v<std::remove_reference_t<decltype(field)>>)
      reader.number(key, field, {r.lo, r.hi, r.lo_open}, unit);
    else
      reader.integer(key, field, static_cast<int64_t>(r.lo), static_cast<int64_t>(r.hi), unit);
  });
  if (!estimator::radii_apart(p.r1_m, p.r2_m))  // mu = 1 measures nothing (docs/physics.md §3)
    geometry.fail(geometry.has("r2_m") ? "r2_m" : "r1_m", fmt::format("{} (r1_m = {})", p.r2_m, p.r1_m),
                  "expected r1_m and r2_m at least 1 mm apart (either sensor may be the inner one)");
  geometry.finish();
  model.finish();
  t.finish();
  // If max_gap_s was left at its default and period_ms grew past half of it.
  if (!(p.max_gap_s >= 2 * p.nominal_period_s))
    t.fail("max_gap_s", fmt::format("{} (default)", p.max_gap_s),
           fmt::format("expected at least 2 * service.period_ms = {} s", 2 * p.nominal_period_s));
  if (const std::string error = estimator::check(p); !error.empty())
    throw ConfigError(config.path, {}, {}, {}, error);
}

void read_calibration(TableReader& root, Config& config) {
  TableReader calibration = root.table("calibration");
  for (size_t s = 0; s < 2; ++s) {
    TableReader sensor = calibration.table(s == 0 ? "sensor1" : "sensor2");
    estimator::SensorCalibration& c = config.calibration.sensor[s];
    // Offsets in the cube frame after sign and scale: within ±2 g and ±30 dps (the ±2 g /
    // ±245 dps ranges, and the gyro's ±10 dps zero-rate level with margin).
    read_triad(sensor, "accel", "m/s^2", 2 * 9.80665, c.accel);
    read_triad(sensor, "gyro", "rad/s", 30.0 * 3.14159265358979323846 / 180.0, c.gyro);
    sensor.finish();
  }
  calibration.finish();
  // A check over all the sections names the layer that changed them last (e.g. cubecal's drop-in).
  if (const std::string error = estimator::check(config.calibration); !error.empty())
    throw ConfigError(calibration.present() ? last_file_in(*calibration.node(), config.files, config.path)
                                            : config.path,
                      {}, "calibration", {}, error);
}

}  // namespace cubed::config
