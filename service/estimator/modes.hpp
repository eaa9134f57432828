// The estimator's three modes (Params::mode), each owning its filter and its bookkeeping; the
// Estimator holds exactly one of them (a std::variant) and hands each cycle's Measurement to it.
//   fused:    the Kalman filter on the integrator chain (fused.hpp), KalmanRun's bookkeeping
//   model:    the Kalman filter on the identified dynamics (model_mode.hpp), the same
//             bookkeeping, and the motor driver's inputs
//   baseline: the commissioning report's formulas and moving averages (baseline_mode.hpp)
// run() fills out's estimate, gyro bias, bad-sample run, warming_up and valid. jerk_rad_s3() is what
// the next cycle's checks allow for beyond the estimate's φ̇ and φ̈ (only the fused filter
// carries a jerk).
#pragma once

#include <cstdint>
#include <variant>

#include "estimator/baseline_mode.hpp"
#include "estimator/fused.hpp"
#include "estimator/kalman_run.hpp"
#include "estimator/measurement.hpp"
#include "estimator/model_mode.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator {

// What a mode gets besides the measurement, each cycle.
struct Cycle {
  double dt_s = 0;       // since the last edge
  bool restart = false;  // start afresh: a gap between edges too long to predict through
  DriveInput drive;      // the motor driver's inputs (Mode::model only)
};

class FusedRun {
 public:
  explicit FusedRun(const Params& params) noexcept : filter_(params), run_(params) {}
  void run(const Measurement& m, const Cycle& cycle, Output& out) noexcept;
  double jerk_rad_s3() const noexcept;

 private:
  FusedFilter filter_;
  KalmanRun run_;
};

// A cycle without the drive inputs is predicted (T_M = 0) and reported stale, never valid. The
// inputs are clamped to what the motor can do ([estimator.model] max_torque_nm,
// max_wheel_speed_rad_s); a non-finite one counts as absent.
class ModelRun {
 public:
  explicit ModelRun(const Params& params) noexcept : limits_(params.model), filter_(params), run_(params) {}
  void run(const Measurement& m, const Cycle& cycle, Output& out) noexcept;
  double jerk_rad_s3() const noexcept { return 0.0; }

 private:
  ModelParams limits_;
  ModelFilter filter_;
  KalmanRun run_;
};

// phi_dot is the gyro's, so with both gyros saturated there is none; there is no gyro to follow
// through a tap, so a suspect accelerometer pair is a bad sample here. Its warm-up is its
// window filling (docs/physics.md §8).
class BaselineRun {
 public:
  explicit BaselineRun(const Params& params) noexcept
      : baseline_(params), max_bad_samples_(params.max_bad_samples) {}
  void run(const Measurement& m, const Cycle& cycle, Output& out) noexcept;
  double jerk_rad_s3() const noexcept { return 0.0; }

 private:
  BaselineMode baseline_;
  uint32_t max_bad_samples_;
  bool started_ = false;
  uint32_t bad_run_ = 0;
  double last_phi_dot_gyro_ = 0;
  BaselineMode::Result last_{0, 0, 0, 0};
};

// The one mode an Estimator runs, for good (Params::mode).
using ModeRun = std::variant<FusedRun, BaselineRun, ModelRun>;

}  // namespace cubed::estimator
