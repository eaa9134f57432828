#include "fit_command.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "calibration_toml.hpp"
#include "config/config.hpp"
#include "config/config_layers.hpp"
#include "config/dropin_writer.hpp"
#include "estimator/two_accel_geometry.hpp"
#include "fit_report.hpp"
#include "raw_samples.hpp"

namespace cubed::cubecal {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

PoseArg parse_pose_arg(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument(fmt::format("--pose '{}': expected DEG:FILE, e.g. -45:pose_m45.csv", text));
  }
  PoseArg arg;
  const char* first = text.data();
  const char* last = text.data() + colon;
  const auto [end, ec] = std::from_chars(first, last, arg.phi_deg);
  if (ec != std::errc{} || end != last || !std::isfinite(arg.phi_deg) || std::fabs(arg.phi_deg) > 90.0) {
    throw std::invalid_argument(
        fmt::format("--pose '{}': expected an angle in degrees in [-90, 90] before the ':'", text));
  }
  arg.path = text.substr(colon + 1);
  return arg;
}

FaceArg parse_face_arg(const std::string& text) {
  const auto colon = text.find(':');
  const std::optional<offline::Face> face =
      colon == std::string::npos ? std::nullopt : offline::face_from_name(std::string_view(text).substr(0, colon));
  if (!face || colon + 1 == text.size()) {
    throw std::invalid_argument(
        fmt::format("--face '{}': expected z-up:FILE or z-down:FILE, e.g. z-up:face_z-up.csv", text));
  }
  return {*face, text.substr(colon + 1)};
}

FitOutcome run_fit(const FitOptions& options, std::ostream& report) {
  const config::Config cfg = config::load_config(options.config_path);
  const double mu = estimator::geometry::mu(cfg.estimator.r1_m, cfg.estimator.r2_m);

  std::vector<offline::PoseRecording> poses;
  for (const PoseArg& arg : options.poses) {
    poses.push_back({arg.phi_deg * kDegToRad, arg.path, read_raw_samples(arg.path)});
  }
  std::vector<offline::FaceRecording> faces;
  for (const FaceArg& arg : options.faces) faces.push_back({arg.face, arg.path, read_raw_samples(arg.path)});
  FitOutcome outcome;
  outcome.fit = offline::fit_poses(poses, cfg.calibration, cfg.estimator, faces);
  if (options.motion_path) {
    const std::vector<estimator::Input> motion = read_raw_samples(*options.motion_path);
    const std::array<double, 2> rest{outcome.fit.gyro_rest_rad_s[0][2], outcome.fit.gyro_rest_rad_s[1][2]};
    outcome.motion = fit_gyro_motion(motion, outcome.fit.calibration, mu, rest, *options.motion_path);
    apply_gyro_motion(*outcome.motion, rest, outcome.fit.calibration);
  }
  // The fitted calibration must pass the loader's own checks before anyone pastes it.
  if (const std::string error = estimator::check(outcome.fit.calibration); !error.empty()) {
    throw std::invalid_argument("the fitted calibration is outside the accepted ranges: " + error);
  }

  const estimator::Calibration before = signs_only(outcome.fit.calibration);
  for (const offline::PoseRecording& p : poses) {
    outcome.errors.push_back({angle_error(p.samples, before, mu, p.phi_rad),
                              angle_error(p.samples, outcome.fit.calibration, mu, p.phi_rad)});
  }
  print_fit_report(report, poses, outcome.fit, outcome.motion, outcome.errors);

  std::string header = fmt::format("Written by cubecal fit from {} poses (config {}).\n", poses.size(),
                                   options.config_path);
  for (const PoseArg& arg : options.poses) header += fmt::format("  pose {:+.2f} deg: {}\n", arg.phi_deg, arg.path);
  for (const FaceArg& arg : options.faces) {
    header += fmt::format("  face {}: {}\n", offline::face_name(arg.face), arg.path);
  }
  if (options.motion_path) header += fmt::format("  motion: {}\n", *options.motion_path);
  if (outcome.fit.faces) {
    header += "The accelerometer z axes are fitted from the two face recordings: theta is calibrated.\n";
  } else {
    header += "The accelerometer z axes are not determined by poses about the pivot and no face recordings\n"
              "were given (fit --face=z-up:FILE --face=z-down:FILE): scale 1, offset 0; theta stays uncalibrated.\n";
  }
  if (!options.motion_path) header += "Gyro z sign and scale are the config's (no motion recording).\n";
  if (options.out_path.empty()) {
    header += fmt::format("A drop-in of {}: its sections override the main file's [calibration.*]\n"
                          "key by key; `cubecal fit` replaces this file, `systemctl restart cubed` applies it.",
                          options.config_path);
  } else {
    header += fmt::format("Copy it to {} to use it (a drop-in: it overrides the main file's\n"
                          "[calibration.*] key by key), then `systemctl restart cubed`.",
                          config::dropin_directory(options.config_path) + "/" + config::kCalibrationDropIn);
  }
  std::ostringstream text;  // complete before a file is touched: a refusal above writes nothing
  write_calibration_toml(text, outcome.fit.calibration, header);
  if (options.out_path.empty()) {
    outcome.written = config::write_dropin(options.config_path, config::kCalibrationDropIn, text.str());
  } else {
    config::write_output_file(options.out_path, text.str());
    outcome.written = options.out_path;
  }

  if (options.plot_path) write_fit_svg(*options.plot_path, poses, outcome.fit, outcome.errors);
  return outcome;
}

}  // namespace cubed::cubecal
