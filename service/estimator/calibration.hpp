// Per-sensor, per-axis map from the driver's datasheet-scaled chip values to the cube frame:
//   cube = sign · scale · datasheet_si + offset
// sign fixes the chip's mounting (the commissioning report's chips read x and y inverted,
// docs/physics.md §1: a 180° turn about z), scale corrects the datasheet sensitivity the report
// found wrong (§7), offset is in SI units in the cube frame. The calibration tool fits
// a_true = k·raw + c per axis over poses; sign = sign(k), scale = |k|, offset = c.
#pragma once

#include <array>
#include <string>

#include "estimator/types.hpp"

namespace cubed::estimator {

struct AxisCalibration {
  double sign = 1.0;    // +1 or -1
  double scale = 1.0;   // dimensionless, > 0, ≈ 1
  double offset = 0.0;  // SI (m/s² or rad/s), cube frame
};

struct TriadCalibration {
  std::array<AxisCalibration, 3> axis{};  // x, y, z of the cube frame
};

struct SensorCalibration {
  TriadCalibration accel{};
  TriadCalibration gyro{};
};

// Identity by default: chip axes are taken as cube axes.
struct Calibration {
  std::array<SensorCalibration, 2> sensor{};
};

// cube = sign·scale·chip + offset, axis by axis. Call it qualified (estimator::apply): with a
// std::array argument, unqualified lookup also finds std::apply.
Vec3 apply(const TriadCalibration& calibration, const Vec3& chip) noexcept;

// Empty when usable, otherwise a message naming the field (e.g.
// "sensor[1].gyro.axis[2].sign: expected +1 or -1, got 0.5").
std::string check(const Calibration& calibration);

}  // namespace cubed::estimator
