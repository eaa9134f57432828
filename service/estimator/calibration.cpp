#include "estimator/calibration.hpp"

#include <cmath>
#include <string>

namespace cubed::estimator {

Vec3 apply(const TriadCalibration& calibration, const Vec3& chip) noexcept {
  Vec3 cube{};
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisCalibration& a = calibration.axis[i];
    cube[i] = a.sign * a.scale * chip[i] + a.offset;
  }
  return cube;
}

namespace {

std::string check_triad(const TriadCalibration& triad, const std::string& name) {
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisCalibration& a = triad.axis[i];
    const std::string field = name + ".axis[" + std::to_string(i) + "].";
    if (a.sign != 1.0 && a.sign != -1.0) {
      return field + "sign: expected +1 or -1, got " + std::to_string(a.sign);
    }
    // The commissioning report's fitted sensitivities were off by percent, not by factors
    // (docs/physics.md §7).
    if (!std::isfinite(a.scale) || a.scale < 0.5 || a.scale > 2.0) {
      return field + "scale: expected a correction in [0.5, 2], got " + std::to_string(a.scale);
    }
    if (!std::isfinite(a.offset)) return field + "offset: expected a finite number";
  }
  return {};
}

}  // namespace

std::string check(const Calibration& calibration) {
  for (std::size_t s = 0; s < 2; ++s) {
    const std::string name = "sensor[" + std::to_string(s) + "]";
    for (const auto& [triad, what] : {std::pair{&calibration.sensor[s].accel, ".accel"},
                                      std::pair{&calibration.sensor[s].gyro, ".gyro"}}) {
      std::string error = check_triad(*triad, name + what);
      if (!error.empty()) return error;
    }
  }
  return {};
}

}  // namespace cubed::estimator
