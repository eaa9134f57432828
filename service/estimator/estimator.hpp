// The estimator as the loop sees it: one call per data-ready edge.
//   calibration → plausibility (sensor not ok, saturation, non-finite, stale, |G| check,
//   gyro cross-check, radial check): measurement.hpp, the same for every mode
//   → the edge clock (here) → the mode (fused, baseline or model; modes.hpp) → status.
// A failing sample is flagged and never reported valid; a Kalman mode predicts through it
// instead of ingesting it, and after more than max_bad_samples in a row it restarts and reports
// warming_up until warmup_samples good samples have converged it again (kalman_run.hpp).
#pragma once

#include <cstdint>

#include "estimator/calibration.hpp"
#include "estimator/measurement.hpp"
#include "estimator/model_mode.hpp"
#include "estimator/modes.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator {

class Estimator {
 public:
  // Throws std::invalid_argument naming the key when params or calibration are unusable.
  Estimator(const Params& params, const Calibration& calibration);

  // Real-time: no allocation, no exception, no system call.
  Output update(const Input& input) noexcept { return update(input, DriveInput{}); }
  // With the motor driver's values, which only Mode::model uses: without them (drive.valid
  // false) it predicts with T_M = 0 and reports stale, never valid.
  Output update(const Input& input, const DriveInput& drive) noexcept;

  const Params& params() const noexcept { return params_; }

 private:
  // Time since the last edge; a gap too long to predict through asks the mode for a restart.
  double advance_clock(int64_t edge_time_ns, bool& restart, Measurement& m, Output& out) noexcept;

  Params params_;
  MeasurementStep measure_;
  ModeRun mode_;
  bool have_edge_ = false;
  int64_t last_edge_ns_ = 0;
  // What the next cycle's checks allow for: the last estimate's motion and gyro bias, from the
  // mode that made it.
  Motion last_motion_{};
  double last_gyro_bias_rad_s_ = 0;
};

}  // namespace cubed::estimator
