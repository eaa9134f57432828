// The estimator as the loop sees it: one call per data-ready edge.
//   calibration → plausibility (sensor not ok, saturation, non-finite, stale, |G| check,
//   gyro cross-check) → mode (fused, baseline or model) → status.
// A failing sample is flagged and never reported valid; the fused filter predicts through it
// instead of ingesting it, and after more than max_bad_samples in a row it restarts and reports
// warming_up until warmup_samples good samples have converged it again.
#pragma once

#include <cstdint>

#include "estimator/calibration.hpp"
#include "estimator/fused.hpp"
#include "estimator/model_mode.hpp"
#include "estimator/params.hpp"
#include "estimator/baseline_mode.hpp"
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
  struct Measured;  // one cycle's calibrated, checked measurements (estimator.cpp)
  struct Motion {   // magnitudes the plausibility checks allow for
    double phi_dot = 0, phi_ddot = 0, phi_dddot = 0;
  };

  double advance_clock(int64_t edge_time_ns, Measured& m, Output& out) noexcept;
  Motion predicted_motion() const noexcept;
  void measure_accel_pair(const Input& in, const Vec3 (&f)[2], const bool (&usable)[2], Motion& motion, Measured& m,
                          Output& out) noexcept;
  void measure_gyros(const Input& in, const Vec3 (&w)[2], const bool (&gyro_usable)[2], Motion& motion, Measured& m,
                     Output& out) noexcept;
  void check_radial(const Vec3 (&f)[2], const bool (&usable)[2], const Motion& motion, Measured& m,
                    Output& out) noexcept;
  template <class Filter, class PredictCorrect>
  bool advance_filter(Filter& filter, int phi_dot_index, Measured& m, PredictCorrect&& predict_correct,
                      Output& out) noexcept;
  Excuse excuse() const noexcept;
  bool judge(const Measured& m, const CorrectResult& r, Output& out) noexcept;
  void mark_warmup_and_validity(bool usable, Output& out) const noexcept;
  void run_fused(Measured& m, double dt_s, Output& out) noexcept;
  void run_baseline(Measured& m, Output& out) noexcept;
  void run_model(Measured& m, double dt_s, const DriveInput& drive, Output& out) noexcept;

  Params params_;
  Calibration calibration_;
  double mu_;
  FusedFilter fused_;
  BaselineMode baseline_;
  ModelFilter model_;
  bool have_edge_ = false;
  int64_t last_edge_ns_ = 0;
  bool initialised_ = false;
  bool restart_ = false;  // this cycle starts the filter afresh (first sample, long gap)
  uint32_t good_since_start_ = 0;
  bool converged_once_ = false;  // a full warm-up has completed: the gyro bias is known
  uint32_t bad_run_ = 0;
  bool in_tap_ = false;       // a tap began (the gyros surprised) and its motion still shows
  uint32_t excused_run_ = 0;  // samples of the current tap whose accelerometer pair was excused
  int last_gyro_count_ = 0;   // gyros the last good sample ingested (0 after a bad one)
  double last_phi_dot_gyro_ = 0;
  BaselineMode::Result baseline_last_{0, 0, 0, 0};
  // The last estimate's motion and gyro bias, from the mode that made it: the fused filter's
  // state stays at zero in the other modes, which never advance it.
  Motion last_motion_{};
  double last_gyro_bias_rad_s_ = 0;
};

}  // namespace cubed::estimator
