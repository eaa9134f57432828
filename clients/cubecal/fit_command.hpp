// `cubecal fit`: the whole pose calibration (docs/physics.md §7) from recorded poses to a
// calibration file and a report — read the logs, fit the poses (offline/pose_fit.hpp) and, given the
// cube lying on its two large faces, the accelerometer z axes (offline/face_fit.hpp), optionally the
// gyro z from a motion recording (gyro_motion_fit.hpp), measure the angle error per pose before
// and after (angle_error.hpp), write the TOML sections and the SVG. Offline only.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "angle_error.hpp"
#include "offline/face_fit.hpp"
#include "gyro_motion_fit.hpp"
#include "offline/pose_fit.hpp"
#include "svg_figure.hpp"

namespace cubed::cubecal {

struct PoseArg {
  double phi_deg = 0;
  std::string path;
};

// "DEG:FILE", e.g. "-45:pose_m45.csv". Throws std::invalid_argument saying what was expected.
PoseArg parse_pose_arg(const std::string& text);

struct FaceArg {
  offline::Face face = offline::Face::z_up;
  std::string path;
};

// "z-up:FILE" or "z-down:FILE". Throws std::invalid_argument saying what was expected.
FaceArg parse_face_arg(const std::string& text);

struct FitOptions {
  std::string config_path;          // geometry, g and the mounting signs to compare against
  std::vector<PoseArg> poses;
  std::vector<FaceArg> faces;       // none, or one z-up and one z-down: the accelerometer z axes
  std::string out_path;             // CAL.toml; empty: the drop-in CONFIG.d/50-calibration.toml
  std::optional<std::string> motion_path;
  std::optional<std::string> plot_path;
};

struct FitOutcome {
  offline::PoseFit fit;
  std::optional<GyroMotionFit> motion;
  std::vector<PoseErrors> errors;  // per pose, in the order given
  std::string written;             // the calibration file written (out_path or the drop-in)
};

// Throws config::ConfigError for a bad config, std::invalid_argument when the data cannot
// determine the fit, std::runtime_error / logfmt::FormatError for unreadable logs or outputs.
// Writes the report to `report`.
FitOutcome run_fit(const FitOptions& options, std::ostream& report);

}  // namespace cubed::cubecal
