// [geometry] [estimator] -> estimator::Params; [calibration.sensorN.accel|gyro] ->
// estimator::Calibration. Ranges: service/estimator/params.hpp and calibration.hpp; the
// estimator's own check() runs last for what spans keys (r1 vs r2).
#include <fmt/format.h>

#include "config/config_layers.hpp"
#include "config/sections.hpp"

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
  geometry.number("r1_m", p.r1_m, {0, 1, true}, "metres");
  geometry.number("r2_m", p.r2_m, {0, 1, true}, "metres");
  if (p.r2_m < p.r1_m + 1e-3)  // r1 < r2; mu = 1 measures nothing (docs/physics.md §3)
    geometry.fail(geometry.has("r2_m") ? "r2_m" : "r1_m", fmt::format("{} (r1_m = {})", p.r2_m, p.r1_m),
                  "expected r2_m at least 1 mm larger than r1_m (sensor 1 is the inner one)");
  geometry.number("g_mps2", p.g_mps2, {9.7, 9.9}, "m/s^2");
  geometry.finish();

  TableReader t = root.table("estimator");
  // The baseline mode was called "seed" up to 0.1.0: refused naming the new word rather than
  // accepted, so an old file is corrected once instead of keeping a name the project dropped.
  if (t.string_value("mode") == "seed")
    t.fail("mode", "\"seed\"", "renamed: expected \"baseline\" (the same method: the commissioning report's "
                                 "formulas), or \"fused\" or \"model\"");
  t.choice("mode", p.mode,
           {{"fused", estimator::Mode::fused}, {"baseline", estimator::Mode::baseline}, {"model", estimator::Mode::model}});
  p.nominal_period_s = config.service.period_ms / 1000.0;  // one source: service.period_ms
  t.number("max_gap_s", p.max_gap_s, {2 * p.nominal_period_s, 1}, "seconds (at least 2 periods)");
  t.number("accel_noise_mps2", p.accel_noise_mps2, {0, 1, true}, "m/s^2");
  t.number("gyro_noise_rad_s", p.gyro_noise_rad_s, {0, 1, true}, "rad/s");
  t.number("snap_psd_rad2_s9", p.snap_psd_rad2_s9, {0, 1e12, true}, "rad^2/s^9");
  t.number("gyro_bias_psd_rad2_s3", p.gyro_bias_psd_rad2_s3, {0, 1, true}, "rad^2/s^3");
  t.number("theta_psd_rad2_s", p.theta_psd_rad2_s, {0, 1, true}, "rad^2/s");
  t.number("initial_gyro_bias_sigma_rad_s", p.initial_gyro_bias_sigma_rad_s, {0, 1, true}, "rad/s");
  t.number("gravity_tolerance", p.gravity_tolerance, {0, 1, true}, "");
  t.number("innovation_gate_sigma", p.innovation_gate_sigma, {3, 100}, "standard deviations");
  t.number("gyro_scale_tolerance", p.gyro_scale_tolerance, {0, 0.5}, "");
  t.integer("max_excused_samples", p.max_excused_samples, 0, 20, "number of samples");
  t.integer("max_bad_samples", p.max_bad_samples, 1, 1000, "number of samples");
  t.integer("warmup_samples", p.warmup_samples, 1, 10'000, "number of samples");
  t.integer("rewarmup_samples", p.rewarmup_samples, 1, 10'000, "number of samples");
  t.number("max_phi_dot_sigma_rad_s", p.max_phi_dot_sigma_rad_s, {0, 10, true}, "rad/s");
  // [estimator.model]: the identified dynamics (cubeid writes this table; docs/calibration.md).
  TableReader model = t.table("model");
  model.number("inertia_kg_m2", p.model.inertia_kg_m2, {0, 1, true}, "kg m^2");
  model.number("mass_distance_kg_m", p.model.mass_distance_kg_m, {0, 5, true}, "kg m");
  model.number("pivot_friction_nm_s", p.model.pivot_friction_nm_s, {0, 0.1}, "N m s/rad");
  model.number("wheel_friction_nm_s", p.model.wheel_friction_nm_s, {0, 0.01}, "N m s/rad");
  model.number("disturbance_psd_rad2_s5", p.model.disturbance_psd_rad2_s5, {0, 1e6, true}, "(rad/s^2)^2/s");
  model.number("max_torque_nm", p.model.max_torque_nm, {0, 50, true}, "N m");
  model.number("max_wheel_speed_rad_s", p.model.max_wheel_speed_rad_s, {0, 1e4, true}, "rad/s");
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
