// The text report of `cubecal fit`, laid out like the commissioning report's tables
// (docs/physics.md §7): raw means, the fitted polynomials, standard deviations, angle accuracy
// with and without the n = 5 moving average.
#pragma once

#include <optional>
#include <ostream>
#include <vector>

#include "angle_error.hpp"
#include "gyro_motion_fit.hpp"
#include "offline/pose_fit.hpp"
#include "svg_figure.hpp"

namespace cubed::cubecal {

void print_fit_report(std::ostream& out, const std::vector<offline::PoseRecording>& poses, const offline::PoseFit& fit,
                      const std::optional<GyroMotionFit>& motion, const std::vector<PoseErrors>& errors);

}  // namespace cubed::cubecal
