// How well a calibration lets the two accelerometers give the angle of a pose
// (docs/physics.md §7): per sample phi = phi_from_g(f1 − mu·f2) with each sensor mapped by the
// calibration (estimator/two_accel_geometry.hpp, the estimator's own formula), its error
// against the known pose angle, the mean and standard deviation of that error, and the same
// after the n = 5 moving average of phi (docs/physics.md §7). Offline only.
#pragma once

#include <vector>

#include "estimator/calibration.hpp"
#include "estimator/types.hpp"

namespace cubed::cubecal {

struct AngleError {
  double mean_deg = 0;      // mean of phi − phi_pose
  double stddev_deg = 0;    // of one sample
  double ma5_mean_deg = 0;  // the same after the n = 5 moving average (docs/physics.md §7)
  double ma5_stddev_deg = 0;
};

AngleError angle_error(const std::vector<estimator::Input>& samples, const estimator::Calibration& calibration,
                       double mu, double phi_pose_rad);

// The "before" calibration of the commissioning report's tables (docs/physics.md §7): datasheet
// sensitivity, only the signs fixed.
estimator::Calibration signs_only(const estimator::Calibration& calibration);

}  // namespace cubed::cubecal
