// The gyro z sign and scale from a recording of the cube rocked by hand (docs/physics.md §4: a
// recording with motion fixes the gyro's sign against d/dt of the accelerometer angle). The
// two-sensor angle phi_acc = phi_from_g(f1 − mu·f2) is exact during motion (every dynamic term
// cancels, docs/physics.md §3), and phi_dot = −omega_z (cube frame, docs/physics.md §4). Rather
// than differentiate the noisy phi_acc we integrate the gyro, which is the same relation in the
// angle domain and keeps the noise in the dependent variable where least squares tolerates it:
//   phi_acc(t) = beta·∫(chip_z − rest_z) dt + c,   cube_z = sign·scale·chip_z + offset
// so sign·scale = −beta and offset = −sign·scale·rest_z (rest_z: the static poses' mean).
// Offline only.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "estimator/calibration.hpp"
#include "estimator/types.hpp"

namespace cubed::cubecal {

struct GyroMotionFit {
  std::array<double, 2> sign{};            // per sensor, gyro z
  std::array<double, 2> scale{};
  std::array<double, 2> scale_se{};        // standard error of the scale
  std::array<double, 2> residual_rms_deg{};  // phi_acc against the integrated gyro
  double phi_range_deg = 0;                // how far the recording moved
  double duration_s = 0;
};

// calibration: the static fit's (its accelerometers give phi_acc). rest_rad_s: chip z at rest
// per sensor. Refuses (std::invalid_argument naming `source`) a recording that moves less
// than 5°, has failed transfers, saturates a gyro z, or whose gyro does not follow phi_acc.
GyroMotionFit fit_gyro_motion(const std::vector<estimator::Input>& samples, const estimator::Calibration& calibration,
                              double mu, const std::array<double, 2>& rest_rad_s, const std::string& source);

// Writes sign, scale and the matching offset of gyro z into the calibration.
void apply_gyro_motion(const GyroMotionFit& fit, const std::array<double, 2>& rest_rad_s,
                       estimator::Calibration& calibration);

}  // namespace cubed::cubecal
