// The commissioning report's calibration (docs/physics.md §7) from raw logs of static poses:
// per sensor and in-plane accelerometer axis a least-squares line a_true = k·chip + c over the
// poses (sign = sign(k), scale = |k|, offset = c), with a_true from the pose angle phi:
// f_x = −g·sin phi, f_y = g·cos phi (two_accel_geometry.hpp; cos Θ ≈ 1 is a 0.03 % error at
// Θ = 1.5°). Gyro offsets are the negated mean rate at rest. Poses in the plane cannot
// determine the z accelerometer axis (its offset is indistinguishable from Θ): given the cube
// lying on its two large faces (FacePoses: f = (0, 0, +g) z up, (0, 0, −g) z down) it is the
// line through those two points, f_z = k·chip + c, k = 2g/(up − down); otherwise it keeps the
// given calibration, as does every gyro scale (no motion). Offline only (allocates, throws).
#pragma once

#include <string>
#include <vector>

#include "estimator/calibration.hpp"

namespace cubed::replay {

struct StaticPose {
  std::string raw_log;  // path of the raw log recorded at rest in this pose
  double phi_rad = 0;   // the pose's angle
};

struct FacePoses {
  std::string z_up_log;    // raw log at rest lying on a large face, z up
  std::string z_down_log;  // turned over, z down
};

// base: signs of the mounting (z and the gyros keep them) and whatever the fit cannot
// determine. Throws std::invalid_argument with fewer than 2 distinct poses, logfmt::FormatError
// on a malformed log, std::runtime_error if a log cannot be opened or is empty.
estimator::Calibration fit_static_poses(const std::vector<StaticPose>& poses, const estimator::Calibration& base,
                                        double g_mps2);
// The same and the z accelerometer axes from the faces. Also throws std::invalid_argument,
// naming the logs, when a chip's z does not read opposite signs on the two faces or the sign it
// gives contradicts its fitted x, y signs (a right-handed chip has sign_z = sign_x·sign_y).
estimator::Calibration fit_static_poses(const std::vector<StaticPose>& poses, const FacePoses& faces,
                                        const estimator::Calibration& base, double g_mps2);

}  // namespace cubed::replay
