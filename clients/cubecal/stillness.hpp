// Is the cube at rest? cubecal record refuses a pose recording that moves: a pose's mean is
// only the value to fit against if the cube stood still (docs/physics.md §7, 10,000 samples at
// rest).
// Judged per block of samples on the raw register values: the standard deviation of every
// axis (vibration, a hand holding it) and the drift of the accelerometer block means from the
// first block's (a slow turn, which a variance alone would miss).
// Defaults: about 4–5 times the sensor noise the team assumes (estimator/params.hpp: 2 mg rms
// per accelerometer axis after the chip's filter, 0.2 dps rms gyro), and a drift of 10 mg
// (0.6° of pose).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace cubed::cubecal {

struct StillnessLimits {
  double accel_sd_mg = 8.0;     // per axis, within a block
  double gyro_sd_dps = 1.0;     // per axis, within a block
  double gyro_mean_dps = 3.0;   // |block mean| per axis: a turn (datasheet zero-rate level ±10 dps
                                // is not calibrated yet, so generous)
  double accel_drift_mg = 10.0; // block mean against the first block's, per axis
  uint32_t block_samples = 200; // 1 s at 5 ms
};

class StillnessCheck {
 public:
  explicit StillnessCheck(const StillnessLimits& limits) : limits_(limits) {}

  // raw[sensor][ax ay az gx gy gz] as the ring carries it. Returns a message when a block has
  // just completed and the cube moved in it ("sensor2 accel x: standard deviation 23.1 mg above
  // 8 mg"), otherwise nothing.
  std::optional<std::string> add(const int16_t (&raw)[2][6]);
  // Judges the samples since the last full block (the end of a recording), if there are at
  // least 20 of them; nothing otherwise.
  std::optional<std::string> finish();

  uint64_t blocks_checked() const noexcept { return blocks_; }

 private:
  std::optional<std::string> judge();

  StillnessLimits limits_;
  std::array<double, 12> sum_{}, sum_sq_{};
  std::array<double, 6> first_accel_mean_{};
  uint32_t in_block_ = 0;
  uint64_t blocks_ = 0;
};

}  // namespace cubed::cubecal
