// The commissioning report's static-pose calibration (docs/physics.md §7) in the team's
// physical convention (estimator/two_accel_geometry.hpp): at rest in pose phi the cube-frame
// specific force is f_x = −g·sin phi·cos Θ, f_y = g·cos phi·cos Θ. Per sensor and in-plane
// accelerometer axis, a first-order least-squares fit f_true = k·chip + c over the pose means
// gives sign = sign(k) (the mounting, found from the data: the report's chips read x and y
// inverted, docs/physics.md §1), scale = |k| (the correction of the datasheet sensitivity) and
// offset = c.
//
// What in-plane poses cannot determine: the z accelerometer axis, since its offset is
// indistinguishable from Θ. Given the two face recordings (face_fit.hpp) its sign, scale and
// offset come from them, and the sign must agree with the one a right-handed chip must have,
// sign_z = sign_x·sign_y (a mounting is a rotation, det = +1). Without them z gets that sign,
// scale 1 and offset 0, and Θ stays uncalibrated (it carries the z offsets: 20 mg ≈ 1° on one
// chip). Θ enters the targets as cos Θ, where even a few degrees of error move the scale by
// < 0.2 %; it is taken from the calibrated z when the faces are given.
// Gyro: zero-rate offsets from the mean at rest over all poses; x and y signs follow the same
// chip's accelerometer (the LSM9DS0's dies share the package axes), z and every gyro scale are
// left to the motion fit (cubecal's gyro_motion_fit.hpp) or to `base`.
// Offline only (allocates, throws).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "estimator/calibration.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"
#include "offline/face_fit.hpp"
#include "offline/pose_stats.hpp"

namespace cubed::offline {

struct PoseRecording {
  double phi_rad = 0;                       // the known pose angle
  std::string source;                       // the file, for messages
  std::vector<estimator::Input> samples;    // read_raw_samples()
};

struct AxisLineFit {
  double k = 0, c = 0;          // f_true = k·chip + c (SI)
  double k_se = 0, c_se = 0;    // standard errors from the residual covariance
  std::vector<double> target;   // f_true per pose, m/s²
  std::vector<double> residual; // f_true − (k·chip_mean + c) per pose, m/s²
  double residual_rms = 0;      // m/s²
};

struct PoseFit {
  estimator::Calibration calibration;          // base with the fitted fields replaced
  std::vector<PoseStats> stats;                // per pose
  std::array<std::array<AxisLineFit, 2>, 2> accel;  // [sensor][x, y]
  std::optional<FaceFit> faces;                // the z axes' fit, when the face recordings were given
  std::array<double, 2> theta_rad{};           // per sensor, atan2(f_z, |f_xy|) with the fitted calibration
                                               // (uncorrected z without faces), mean over the poses
  std::vector<double> theta_pose_rad;          // per pose: Θ as the estimator computes it, theta_from_g
                                               // of G = f1 − mu·f2, with the fitted calibration
  double theta_used_rad = 0;                   // in the targets (calibrated, or the mean magnitude as read)
  std::array<std::array<estimator::Vec3, 2>, 2> face_f{};  // [z-up, z-down][sensor]: calibrated mean f
                                               // on the faces, ideally (0, 0, ±g); with faces only
  double g_mps2 = 0;                           // the g of the targets (estimator.g_mps2)
  double mu = 0;                               // r1/r2 of the geometry, for G = f1 − mu·f2
  std::array<estimator::Vec3, 2> gyro_rest_rad_s{};  // mean chip rate at rest over all poses
  std::vector<std::string> notes;              // e.g. a sign that differs from the config's
};

// Refuses (std::invalid_argument with a message naming the pose file, sensor and axis) when
// fewer than three distinct angles (1° apart) are given, a pose has failed or saturated samples,
// or an in-plane axis did not change with the pose as it must (a dead or stuck sensor); with
// faces also as fit_faces does, and when a face-fitted z sign contradicts the x, y signs.
PoseFit fit_poses(const std::vector<PoseRecording>& poses, const estimator::Calibration& base,
                  const estimator::Params& params, const std::vector<FaceRecording>& faces = {});

// f_true at rest in pose phi for axis 0 (x) or 1 (y), team convention.
double rest_specific_force(std::size_t axis, double phi_rad, double theta_rad, double g_mps2) noexcept;

}  // namespace cubed::offline
