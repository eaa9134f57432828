// The two figures of the commissioning report's calibration (docs/physics.md §7) as one SVG
// (self-written, no dependency): left, the raw mean of each in-plane accelerometer axis against
// the pose angle with the fitted line; right, the angle error per pose before and after the fit
// and with the n = 5 moving average, mean ± one standard deviation. bench/accuracy's writer
// draws line plots only and lives in another engineer's target, so cubecal has its own.
#pragma once

#include <string>
#include <vector>

#include "angle_error.hpp"
#include "offline/pose_fit.hpp"

namespace cubed::cubecal {

struct PoseErrors {
  AngleError before, after;
};

// Throws std::runtime_error naming the path if it cannot be written.
void write_fit_svg(const std::string& path, const std::vector<offline::PoseRecording>& poses,
                   const offline::PoseFit& fit, const std::vector<PoseErrors>& errors);

}  // namespace cubed::cubecal
