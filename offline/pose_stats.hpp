// Per sensor, per die and per axis: mean, variance and standard deviation of one recording at
// rest (docs/physics.md §7), in the driver's datasheet SI and chip axes, plus what makes a
// recording unusable for the fit (saturation, failed transfers). Offline only.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "estimator/types.hpp"

namespace cubed::offline {

struct AxisStats {
  double mean = 0;      // m/s² (accel) or rad/s (gyro), datasheet sensitivity, chip axis
  double variance = 0;  // of one sample, (unit)²
  double stddev = 0;
  double max_abs = 0;   // largest |value| seen
};

struct PoseStats {
  std::size_t samples = 0;
  std::size_t not_ok = 0;     // samples whose transfer failed (estimator::SensorInput::ok false)
  std::size_t saturated = 0;  // samples with an axis at the full-scale limit (lsm9ds0/decode.hpp)
  // [sensor 0/1][x, y, z]
  std::array<std::array<AxisStats, 3>, 2> accel{};
  std::array<std::array<AxisStats, 3>, 2> gyro{};
};

// Two-pass (mean, then squared deviations) so a 1 g mean does not cost the variance its digits.
PoseStats pose_stats(const std::vector<estimator::Input>& samples);

// Refuses (std::invalid_argument naming `source`, the file) a recording with failed transfers
// or a saturated axis: its means are not a pose's. For the pivot and the face poses alike.
void require_usable(const std::string& source, const PoseStats& st);

}  // namespace cubed::offline
