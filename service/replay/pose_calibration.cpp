#include "replay/pose_calibration.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "logfmt/raw_log.hpp"
#include "lsm9ds0/decode.hpp"

namespace cubed::replay {
namespace {

struct PoseMeans {
  std::array<std::array<double, 3>, 2> accel{};  // datasheet SI, chip axes
  std::array<std::array<double, 3>, 2> gyro{};
};

PoseMeans mean_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the raw log for reading", path));
  logfmt::RawLogReader reader(in, path);
  PoseMeans sum;
  uint64_t n = 0;
  logfmt::RawRow row;
  while (reader.next(row)) {
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        sum.accel[s][a] += lsm9ds0::accel_mps2_from_raw(row.accel[s][a]);
        sum.gyro[s][a] += lsm9ds0::gyro_rad_s_from_raw(row.gyro[s][a]);
      }
    }
    ++n;
  }
  if (n == 0) throw std::runtime_error(fmt::format("{}: no samples", path));
  for (auto* triads : {&sum.accel, &sum.gyro}) {
    for (auto& triad : *triads) {
      for (double& v : triad) v /= static_cast<double>(n);
    }
  }
  return sum;
}

}  // namespace

estimator::Calibration fit_static_poses(const std::vector<StaticPose>& poses, const estimator::Calibration& base,
                                        double g_mps2) {
  if (poses.size() < 2) throw std::invalid_argument("static-pose fit: need at least 2 poses");
  std::vector<PoseMeans> means;
  means.reserve(poses.size());
  for (const StaticPose& p : poses) means.push_back(mean_of(p.raw_log));

  estimator::Calibration cal = base;
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 2; ++a) {  // x and y only: the poses turn about z
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      const auto n = static_cast<double>(poses.size());
      for (std::size_t p = 0; p < poses.size(); ++p) {
        const double chip = means[p].accel[s][a];
        const double truth = a == 0 ? -g_mps2 * std::sin(poses[p].phi_rad) : g_mps2 * std::cos(poses[p].phi_rad);
        sx += chip;
        sy += truth;
        sxx += chip * chip;
        sxy += chip * truth;
      }
      const double det = n * sxx - sx * sx;
      if (!(std::fabs(det) > 1e-12 * n * sxx)) {
        throw std::invalid_argument(fmt::format("static-pose fit: sensor{} accel axis {}: the poses do not vary it "
                                                "(need distinct angles)", s + 1, "xy"[a]));
      }
      const double k = (n * sxy - sx * sy) / det;
      const double c = (sy - k * sx) / n;
      cal.sensor[s].accel.axis[a] = {k < 0 ? -1.0 : 1.0, std::fabs(k), c};
    }
    for (std::size_t a = 0; a < 3; ++a) {
      double rest = 0;
      for (const PoseMeans& m : means) rest += m.gyro[s][a];
      rest /= static_cast<double>(means.size());
      estimator::AxisCalibration& axis = cal.sensor[s].gyro.axis[a];
      axis.offset = -axis.sign * axis.scale * rest;  // cube rate 0 at rest
    }
  }
  return cal;
}

estimator::Calibration fit_static_poses(const std::vector<StaticPose>& poses, const FacePoses& faces,
                                        const estimator::Calibration& base, double g_mps2) {
  estimator::Calibration cal = fit_static_poses(poses, base, g_mps2);
  const PoseMeans up = mean_of(faces.z_up_log), down = mean_of(faces.z_down_log);
  for (std::size_t s = 0; s < 2; ++s) {
    const double chip_up = up.accel[s][2], chip_down = down.accel[s][2];
    if ((chip_up > 0) == (chip_down > 0)) {
      throw std::invalid_argument(fmt::format("face fit: sensor{} accel z reads {:+.3f} m/s^2 in {} (z up) and "
                                              "{:+.3f} m/s^2 in {} (z down): not the two opposite faces",
                                              s + 1, chip_up, faces.z_up_log, chip_down, faces.z_down_log));
    }
    const double k = 2.0 * g_mps2 / (chip_up - chip_down);
    const double sign = k < 0 ? -1.0 : 1.0;
    const auto& xy = cal.sensor[s].accel.axis;
    if (sign != xy[0].sign * xy[1].sign) {
      throw std::invalid_argument(fmt::format("face fit: sensor{} accel z: {} and {} give sign {:+.0f}, its x, y "
                                              "signs {:+.0f} {:+.0f} need {:+.0f} (faces swapped?)",
                                              s + 1, faces.z_up_log, faces.z_down_log, sign, xy[0].sign, xy[1].sign,
                                              xy[0].sign * xy[1].sign));
    }
    cal.sensor[s].accel.axis[2] = {sign, std::fabs(k), g_mps2 - k * chip_up};
  }
  return cal;
}

}  // namespace cubed::replay
