#include "fit_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lsm9ds0/decode.hpp"

namespace cubed::cubecal {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMgPerMps2 = 1000.0 / lsm9ds0::kStandardGravity_mps2;
constexpr double kDpsPerRadS = kRadToDeg;

// The accelerometer z axes: from the faces, or why not.
void print_z_axes(std::ostream& out, const offline::PoseFit& fit) {
  if (!fit.faces) {
    out << "\nAccelerometer z: NOT calibrated (no face recordings): scale 1, offset 0, sign from x and y; "
           "theta below is uncalibrated\n";
    return;
  }
  const offline::FaceFit& faces = *fit.faces;
  out << fmt::format("\nAccelerometer z from the faces: f_z = k * chip_si + c through +g lying z up ({}) and -g "
                     "z down ({})\n", faces.up_source, faces.down_source);
  for (std::size_t s = 0; s < 2; ++s) {
    const offline::FaceZFit& z = faces.sensor[s];
    const estimator::AxisCalibration& c = fit.calibration.sensor[s].accel.axis[2];
    out << fmt::format("  sensor{} accel z: chip {:+.4f} g up, {:+.4f} g down -> k = {:+.6f}, c = {:+.5f} m/s^2 -> "
                       "sign {:+.0f}, scale {:.5f}, offset {:+.2f} mg; sd {:.2f} / {:.2f} mg\n",
                       s + 1, z.chip_up / fit.g_mps2, z.chip_down / fit.g_mps2, z.k, z.c, c.sign, c.scale,
                       c.offset * kMgPerMps2, faces.up.accel[s][2].stddev * kMgPerMps2,
                       faces.down.accel[s][2].stddev * kMgPerMps2);
  }
  out << "  The faces read with the whole calibration, mg (x and y should be 0: a check of their offsets;\n"
         "  z is +-g by construction)\n";
  out << fmt::format("  {:>8} | {:>8} {:>8} {:>9} | {:>8} {:>8} {:>9}\n", "face", "s1 x", "s1 y", "s1 z", "s2 x",
                     "s2 y", "s2 z");
  for (std::size_t f = 0; f < 2; ++f) {
    const auto& v = fit.face_f[f];
    out << fmt::format("  {:>8} | {:+8.2f} {:+8.2f} {:+9.1f} | {:+8.2f} {:+8.2f} {:+9.1f}\n", f == 0 ? "z-up" : "z-down",
                       v[0][0] * kMgPerMps2, v[0][1] * kMgPerMps2, v[0][2] * kMgPerMps2, v[1][0] * kMgPerMps2,
                       v[1][1] * kMgPerMps2, v[1][2] * kMgPerMps2);
  }
}

// Θ per pose as the estimator computes it, its mean and spread, and what to do if uncalibrated.
void print_theta(std::ostream& out, const std::vector<offline::PoseRecording>& poses, const offline::PoseFit& fit) {
  out << "\nTheta (print tilt) with this calibration, as the estimator computes it: atan2 form of G = f1 - mu f2, "
         "deg\n";
  out << fmt::format("{:>8} | {:>8}\n", "phi deg", "theta");
  double sum = 0, lo = 1e300, hi = -1e300;
  for (std::size_t p = 0; p < poses.size() && p < fit.theta_pose_rad.size(); ++p) {
    const double t = fit.theta_pose_rad[p] * kRadToDeg;
    out << fmt::format("{:8.2f} | {:+8.3f}\n", poses[p].phi_rad * kRadToDeg, t);
    sum += t;
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  const double mean = fit.theta_pose_rad.empty() ? 0.0 : sum / static_cast<double>(fit.theta_pose_rad.size());
  out << fmt::format("theta = {:+.3f} deg (range over the poses {:.3f} deg; sensor1 alone {:+.3f}, sensor2 alone "
                     "{:+.3f})",
                     mean, hi - lo, fit.theta_rad[0] * kRadToDeg, fit.theta_rad[1] * kRadToDeg);
  if (fit.faces) {
    out << ": calibrated, the z axes from the faces\n";
    return;
  }
  // An offset e on sensor 1's z moves G_z by e, on sensor 2's by mu·e; G_z ≈ (1 − mu)·g·sin Θ.
  constexpr double k20mg = 0.020 * lsm9ds0::kStandardGravity_mps2;
  const double one_minus_mu = std::fabs(1.0 - fit.mu);
  out << fmt::format(
      ": UNCALIBRATED\n"
      "  The accelerometer z offsets read as tilt: 20 mg on sensor 1's z moves theta by {:.1f} deg, on sensor 2's\n"
      "  by {:.1f} deg (mu = {:.3f}). To calibrate theta, lay the cube still on a large face with z up and run\n"
      "    cubecal record --face z-up --out face_z-up.csv\n"
      "  turn it over onto the other large face (z down) and run\n"
      "    cubecal record --face z-down --out face_z-down.csv\n"
      "  then fit again with --face=z-up:face_z-up.csv --face=z-down:face_z-down.csv (docs/calibration.md).\n",
      std::asin(std::min(1.0, k20mg / (one_minus_mu * fit.g_mps2))) * kRadToDeg,
      std::asin(std::min(1.0, fit.mu * k20mg / (one_minus_mu * fit.g_mps2))) * kRadToDeg, fit.mu);
}

}  // namespace

void print_fit_report(std::ostream& out, const std::vector<offline::PoseRecording>& poses, const offline::PoseFit& fit,
                      const std::optional<GyroMotionFit>& motion, const std::vector<PoseErrors>& errors) {
  out << fmt::format("cubecal fit: {} poses{}, g = {} m/s^2, targets f_x = -g sin(phi) cos(theta), "
                     "f_y = g cos(phi) cos(theta), theta = {:.2f} deg ({})\n\n",
                     poses.size(), fit.faces ? " and the two faces" : "", fit.g_mps2, fit.theta_used_rad * kRadToDeg,
                     fit.faces ? "from the calibrated z" : "as read, z uncalibrated");

  out << "Raw values per pose (docs/physics.md section 7): mean and standard deviation in LSB, chip axes\n";
  out << fmt::format("{:>8} {:>7} | {:>9} {:>6} {:>9} {:>6} {:>8} | {:>9} {:>6} {:>9} {:>6} {:>8}\n", "phi deg", "n",
                     "s1 ax", "sd", "s1 ay", "sd", "s1 gz", "s2 ax", "sd", "s2 ay", "sd", "s2 gz");
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const offline::PoseStats& st = fit.stats[p];
    std::string row = fmt::format("{:8.2f} {:7}", poses[p].phi_rad * kRadToDeg, st.samples);
    for (std::size_t s = 0; s < 2; ++s) {
      const double lsb = lsm9ds0::kAccelMps2PerLsb;
      row += fmt::format(" | {:9.1f} {:6.1f} {:9.1f} {:6.1f} {:8.1f}", st.accel[s][0].mean / lsb,
                         st.accel[s][0].stddev / lsb, st.accel[s][1].mean / lsb, st.accel[s][1].stddev / lsb,
                         st.gyro[s][2].mean / lsm9ds0::kGyroRadSPerLsb);
    }
    out << row << '\n';
  }

  out << "\nVariance per pose, LSB^2\n";
  out << fmt::format("{:>8} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}\n", "phi deg", "s1 ax", "s1 ay", "s1 gz", "s2 ax",
                     "s2 ay", "s2 gz");
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const offline::PoseStats& st = fit.stats[p];
    const double a2 = lsm9ds0::kAccelMps2PerLsb * lsm9ds0::kAccelMps2PerLsb;
    const double g2 = lsm9ds0::kGyroRadSPerLsb * lsm9ds0::kGyroRadSPerLsb;
    out << fmt::format("{:8.2f} | {:9.1f} {:9.1f} {:9.1f} | {:9.1f} {:9.1f} {:9.1f}\n", poses[p].phi_rad * kRadToDeg,
                       st.accel[0][0].variance / a2, st.accel[0][1].variance / a2, st.gyro[0][2].variance / g2,
                       st.accel[1][0].variance / a2, st.accel[1][1].variance / a2, st.gyro[1][2].variance / g2);
  }

  out << "\nFit per axis: f_true = k * chip_si + c, least squares over the pose means\n";
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 2; ++a) {
      const offline::AxisLineFit& l = fit.accel[s][a];
      const estimator::AxisCalibration& c = fit.calibration.sensor[s].accel.axis[a];
      out << fmt::format("  sensor{} accel {}: k = {:+.6f} +- {:.6f}, c = {:+.5f} +- {:.5f} m/s^2 -> sign {:+.0f}, "
                         "scale {:.5f}, offset {:+.2f} mg; residual rms {:.3f} mg\n",
                         s + 1, "xy"[a], l.k, l.k_se, l.c, l.c_se, c.sign, c.scale, c.offset * kMgPerMps2,
                         l.residual_rms * kMgPerMps2);
    }
    const estimator::TriadCalibration& g = fit.calibration.sensor[s].gyro;
    out << fmt::format("  sensor{} gyro zero-rate offsets (x y z): {:+.4f} {:+.4f} {:+.4f} dps\n", s + 1,
                       g.axis[0].offset * kDpsPerRadS, g.axis[1].offset * kDpsPerRadS, g.axis[2].offset * kDpsPerRadS);
  }

  print_z_axes(out, fit);

  out << "\nResidual per pose, mg (f_true - fitted line at the pose mean)\n";
  out << fmt::format("{:>8} {:>9} {:>9} {:>9} {:>9}\n", "phi deg", "s1 x", "s1 y", "s2 x", "s2 y");
  for (std::size_t p = 0; p < poses.size(); ++p) {
    out << fmt::format("{:8.2f} {:9.3f} {:9.3f} {:9.3f} {:9.3f}\n", poses[p].phi_rad * kRadToDeg,
                       fit.accel[0][0].residual[p] * kMgPerMps2, fit.accel[0][1].residual[p] * kMgPerMps2,
                       fit.accel[1][0].residual[p] * kMgPerMps2, fit.accel[1][1].residual[p] * kMgPerMps2);
  }

  if (motion) {
    out << fmt::format("\nGyro z from the motion recording ({:.1f} s, {:.1f} deg swing; phi_dot = -omega_z):\n",
                       motion->duration_s, motion->phi_range_deg);
    for (std::size_t s = 0; s < 2; ++s) {
      out << fmt::format("  sensor{} gyro z: sign {:+.0f}, scale {:.5f} +- {:.5f}, residual {:.3f} deg\n", s + 1,
                         motion->sign[s], motion->scale[s], motion->scale_se[s], motion->residual_rms_deg[s]);
    }
  } else {
    out << "\nGyro z sign and scale: kept from the config (no --motion recording)\n";
  }

  out << "\nAngle estimate phi = atan2 form of f1 - mu f2 against the pose, deg\n";
  out << fmt::format("{:>8} | {:>8} {:>7} | {:>8} {:>7} | {:>8} {:>7}\n", "phi deg", "before", "sd", "after", "sd",
                     "ma5", "sd");
  double worst_before = 0, worst_after = 0;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const PoseErrors& e = errors[p];
    out << fmt::format("{:8.2f} | {:+8.3f} {:7.3f} | {:+8.3f} {:7.3f} | {:+8.3f} {:7.3f}\n",
                       poses[p].phi_rad * kRadToDeg, e.before.mean_deg, e.before.stddev_deg, e.after.mean_deg,
                       e.after.stddev_deg, e.after.ma5_mean_deg, e.after.ma5_stddev_deg);
    worst_before = std::max(worst_before, std::fabs(e.before.mean_deg));
    worst_after = std::max(worst_after, std::fabs(e.after.mean_deg));
  }
  out << fmt::format(
      "largest |mean error|: {:.3f} deg before, {:.3f} deg after (the commissioning report: below 1 deg)\n",
      worst_before, worst_after);

  print_theta(out, poses, fit);

  if (!fit.notes.empty()) out << "\nNotes:\n";
  for (const std::string& note : fit.notes) out << "  " << note << '\n';
}

}  // namespace cubed::cubecal
