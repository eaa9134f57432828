#include "offline/pose_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "estimator/two_accel_geometry.hpp"
#include "offline/least_squares.hpp"
#include "lsm9ds0/decode.hpp"

namespace cubed::offline {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kDistinctAngleRad = std::numbers::pi / 180.0;
constexpr const char* kAxisName = "xyz";

void require_distinct_angles(const std::vector<PoseRecording>& poses) {
  std::vector<double> angles;
  for (const PoseRecording& p : poses) angles.push_back(p.phi_rad);
  std::sort(angles.begin(), angles.end());
  std::size_t distinct = angles.empty() ? 0 : 1;
  for (std::size_t i = 1; i < angles.size(); ++i) {
    if (angles[i] - angles[i - 1] >= kDistinctAngleRad) ++distinct;
  }
  // Two points fix a line exactly and leave nothing to check it with; the commissioning
  // report used 5 and 7 (docs/physics.md §7).
  if (distinct < 3) {
    throw std::invalid_argument(fmt::format(
        "cannot fit: {} distinct pose angle(s) (at least 1 deg apart) given, need at least 3 "
        "(the calibration poses: -45 -30 -15 0 15 30 45 deg)", distinct));
  }
}

// Mean cube-frame specific force per sensor: the calibration applied to the chip means (it is
// affine, so this is the mean of the calibrated samples).
std::array<estimator::Vec3, 2> calibrated_means(const PoseStats& st, const estimator::Calibration& calibration) {
  std::array<estimator::Vec3, 2> f{};
  for (std::size_t s = 0; s < 2; ++s) {
    const estimator::Vec3 chip{st.accel[s][0].mean, st.accel[s][1].mean, st.accel[s][2].mean};
    f[s] = estimator::apply(calibration.sensor[s].accel, chip);
  }
  return f;
}

}  // namespace

double rest_specific_force(std::size_t axis, double phi_rad, double theta_rad, double g_mps2) noexcept {
  const double c = std::cos(theta_rad);
  return axis == 0 ? -g_mps2 * std::sin(phi_rad) * c : g_mps2 * std::cos(phi_rad) * c;
}

PoseFit fit_poses(const std::vector<PoseRecording>& poses, const estimator::Calibration& base,
                  const estimator::Params& params, const std::vector<FaceRecording>& faces) {
  require_distinct_angles(poses);
  PoseFit fit;
  fit.calibration = base;
  fit.g_mps2 = params.g_mps2;
  for (const PoseRecording& p : poses) {
    fit.stats.push_back(pose_stats(p.samples));
    require_usable(p.source, fit.stats.back());
  }
  const std::size_t n = poses.size();

  // With the faces, the z axes are known before the in-plane fit (fit_faces needs nothing else).
  if (!faces.empty()) fit.faces = fit_faces(faces, params.g_mps2);

  // Θ per sensor for the targets' cos Θ. Calibrated by the faces, f_z = g·sin Θ at rest gives it
  // without the in-plane axes; as read, atan2 against |f_xy| at the datasheet sensitivity.
  for (std::size_t s = 0; s < 2; ++s) {
    double sum = 0;
    for (const PoseStats& st : fit.stats) {
      const auto& m = st.accel[s];
      if (fit.faces) {
        const double f_z = fit.faces->sensor[s].k * m[2].mean + fit.faces->sensor[s].c;
        sum += std::asin(std::clamp(f_z / params.g_mps2, -1.0, 1.0));
      } else {
        sum += std::atan2(m[2].mean, std::hypot(m[0].mean, m[1].mean));
      }
    }
    fit.theta_rad[s] = sum / static_cast<double>(n);
  }
  // Without the faces the z signs are unknown before the x/y fit; a sign only flips a sensor's
  // Θ, and cos Θ is even, so the targets use the mean magnitude.
  fit.theta_used_rad = fit.faces ? 0.5 * (fit.theta_rad[0] + fit.theta_rad[1])
                                 : 0.5 * (std::fabs(fit.theta_rad[0]) + std::fabs(fit.theta_rad[1]));

  for (std::size_t s = 0; s < 2; ++s) {
    estimator::TriadCalibration& accel = fit.calibration.sensor[s].accel;
    for (std::size_t a = 0; a < 2; ++a) {
      const std::string what = fmt::format("sensor{} accel {}", s + 1, kAxisName[a]);
      Eigen::MatrixXd X(static_cast<Eigen::Index>(n), 2);
      Eigen::VectorXd y(static_cast<Eigen::Index>(n));
      AxisLineFit& line = fit.accel[s][a];
      double chip_lo = 1e300, chip_hi = -1e300, target_lo = 1e300, target_hi = -1e300;
      for (std::size_t p = 0; p < n; ++p) {
        const double chip = fit.stats[p].accel[s][a].mean;
        const double target = rest_specific_force(a, poses[p].phi_rad, fit.theta_used_rad, params.g_mps2);
        X(static_cast<Eigen::Index>(p), 0) = chip;
        X(static_cast<Eigen::Index>(p), 1) = 1.0;
        y[static_cast<Eigen::Index>(p)] = target;
        line.target.push_back(target);
        chip_lo = std::min(chip_lo, chip);
        chip_hi = std::max(chip_hi, chip);
        target_lo = std::min(target_lo, target);
        target_hi = std::max(target_hi, target);
      }
      // A sound axis follows the target's swing within the few % a sensitivity can be off
      // (docs/physics.md §7); half of it is a dead, stuck or wrongly wired sensor.
      if (chip_hi - chip_lo < 0.5 * (target_hi - target_lo)) {
        throw std::invalid_argument(fmt::format(
            "cannot fit {}: its mean changed by {:.4f} m/s^2 over the poses, expected about {:.4f} m/s^2 "
            "(a dead or stuck sensor, or the poses are not the angles given)",
            what, chip_hi - chip_lo, target_hi - target_lo));
      }
      const offline::LeastSquaresFit ls = offline::fit_least_squares(X, y, what, {"chip " + std::string(1, kAxisName[a]), "offset"});
      line.k = ls.coefficients[0];
      line.c = ls.coefficients[1];
      line.k_se = ls.standard_errors[0];
      line.c_se = ls.standard_errors[1];
      line.residual.assign(ls.residuals.data(), ls.residuals.data() + ls.residuals.size());
      line.residual_rms = ls.residual_rms;
      const double sign = line.k < 0 ? -1.0 : 1.0;
      if (sign != base.sensor[s].accel.axis[a].sign) {
        fit.notes.push_back(fmt::format("{}: the data give sign {:+.0f}, the config had {:+.0f}", what, sign,
                                        base.sensor[s].accel.axis[a].sign));
      }
      accel.axis[a] = {sign, std::fabs(line.k), line.c};
    }
    const double sign_z = accel.axis[0].sign * accel.axis[1].sign;
    if (sign_z != base.sensor[s].accel.axis[2].sign) {
      fit.notes.push_back(fmt::format("sensor{} accel z: a right-handed chip with x, y signs {:+.0f} {:+.0f} needs z "
                                      "sign {:+.0f}, the config had {:+.0f}", s + 1, accel.axis[0].sign,
                                      accel.axis[1].sign, sign_z, base.sensor[s].accel.axis[2].sign));
    }
    if (fit.faces) {
      const FaceZFit& z = fit.faces->sensor[s];
      const double sign = z.k < 0 ? -1.0 : 1.0;
      if (sign != sign_z) {
        throw std::invalid_argument(fmt::format(
            "sensor{} accel z: the faces give sign {:+.0f} (z reads {:+.3f} g in {} as z-up and {:+.3f} g in {} as "
            "z-down), but a right-handed chip with x, y signs {:+.0f} {:+.0f} needs sign {:+.0f}: were the two face "
            "recordings swapped (z-up is the one lying with the cube's z pointing up), or is the chip mounted "
            "mirrored?",
            s + 1, sign, z.chip_up / params.g_mps2, fit.faces->up_source, z.chip_down / params.g_mps2,
            fit.faces->down_source, accel.axis[0].sign, accel.axis[1].sign, sign_z));
      }
      accel.axis[2] = {sign, std::fabs(z.k), z.c};
    } else {
      accel.axis[2] = {sign_z, 1.0, 0.0};
    }

    // Gyro: the dies share the package axes, so x and y take the accelerometer's signs; z keeps
    // the base sign (motion decides it). Offsets make the mean rate at rest zero.
    estimator::TriadCalibration& gyro = fit.calibration.sensor[s].gyro;
    gyro.axis[0].sign = accel.axis[0].sign;
    gyro.axis[1].sign = accel.axis[1].sign;
    for (std::size_t a = 0; a < 3; ++a) {
      double rest = 0;
      for (const PoseStats& st : fit.stats) rest += st.gyro[s][a].mean / static_cast<double>(n);
      fit.gyro_rest_rad_s[s][a] = rest;
      gyro.axis[a].offset = -gyro.axis[a].sign * gyro.axis[a].scale * rest;
    }
  }

  // Θ with the fitted calibration, as the estimator computes it (theta_from_g of G = f1 − μ·f2),
  // per pose and per sensor; and the faces as the calibration now reads them.
  const double mu = estimator::geometry::mu(params.r1_m, params.r2_m);
  fit.mu = mu;
  fit.theta_rad = {0.0, 0.0};
  for (const PoseStats& st : fit.stats) {
    const std::array<estimator::Vec3, 2> f = calibrated_means(st, fit.calibration);
    const estimator::Vec3 G = estimator::geometry::gravity_difference(f[0], f[1], mu);
    fit.theta_pose_rad.push_back(estimator::geometry::theta_from_g(G, mu));
    for (std::size_t s = 0; s < 2; ++s) {
      fit.theta_rad[s] += std::atan2(f[s][2], std::hypot(f[s][0], f[s][1])) / static_cast<double>(n);
    }
  }
  if (fit.faces) {
    fit.face_f = {calibrated_means(fit.faces->up, fit.calibration), calibrated_means(fit.faces->down, fit.calibration)};
  } else {
    fit.notes.push_back(fmt::format(
        "z axes not determined by the pivot poses, and no face recordings given: scale 1, offset 0; theta "
        "uncalibrated (sensor1 {:.2f} deg, sensor2 {:.2f} deg as read, z offsets included)",
        fit.theta_rad[0] * kRadToDeg, fit.theta_rad[1] * kRadToDeg));
  }
  return fit;
}

}  // namespace cubed::offline
