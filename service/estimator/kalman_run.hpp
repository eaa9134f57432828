// The bookkeeping both Kalman modes share (fused and model; modes.hpp): start only from a
// complete, plausible sample; predict and correct; judge the sample from what the correction
// found, taps included; count good and bad samples; restart after more than max_bad_samples bad
// in a row, or when the filter's numbers are no longer finite; warm up before a sample is valid.
// Each mode owns one KalmanRun beside its filter, so switching modes can never carry one
// filter's counts into another.
#pragma once

#include <cmath>
#include <cstdint>

#include "estimator/fused.hpp"
#include "estimator/measurement.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator {

class KalmanRun {
 public:
  explicit KalmanRun(const Params& params) noexcept : params_(params) {}

  // One cycle of `filter` (FusedFilter or ModelFilter): restart when asked (a gap too long to
  // predict through), start from m, or predict and correct through predict_correct(bad) ->
  // CorrectResult (bad: the sample must not be ingested, predict only). Without a gyro (both
  // saturated) phi_dot comes from the accelerometers alone: trusted only while the filter's own
  // uncertainty of it stays small. Returns whether this sample is bad.
  template <class Filter, class PredictCorrect>
  bool advance(Filter& filter, int phi_dot_index, const Measurement& m, bool restart, PredictCorrect&& predict_correct,
               Output& out) noexcept {
    bool bad = m.bad;
    if (restart) initialised_ = false;
    if (!initialised_) {
      if (!bad && !m.accel_suspect && m.fused.has_accel) {
        filter.initialise(m.fused);
        initialised_ = filter.healthy();
        good_since_start_ = 1;
        bad_run_ = 0;
      } else {
        bad = true;
      }
    } else {
      bad = !judge(m, predict_correct(bad), out) || bad;
      last_gyro_count_ = bad ? 0 : m.fused.gyro_count;
      if (!filter.healthy()) {
        // A non-finite state or covariance would never recover by itself: start afresh.
        bad = true;
        initialised_ = false;
        filter.reset();
        out.status |= status::implausible;
      }
      if (!bad && good_since_start_ < params_.warmup_samples) ++good_since_start_;
      if (good_since_start_ >= params_.warmup_samples) converged_once_ = true;
    }
    if (bad) {
      ++bad_run_;
      if (bad_run_ > params_.max_bad_samples) initialised_ = false;  // re-converge from scratch
    } else {
      bad_run_ = 0;
    }
    if (!bad && m.fused.gyro_count == 0 && m.gyro_saturated &&
        !(std::sqrt(filter.covariance()(phi_dot_index, phi_dot_index)) <= params_.max_phi_dot_sigma_rad_s)) {
      bad = true;
    }
    out.bad_sample_run = bad_run_;
    return bad;
  }

  // How the filter may excuse a rejected accelerometer pair this cycle (kalman_run.cpp).
  Excuse excuse() const noexcept;
  // warming_up until the filter has converged (again); valid when `usable` and warm.
  void mark_warmup_and_validity(bool usable, Output& out) const noexcept;

 private:
  bool judge(const Measurement& m, const CorrectResult& r, Output& out) noexcept;

  Params params_;
  bool initialised_ = false;
  uint32_t good_since_start_ = 0;
  bool converged_once_ = false;  // a full warm-up has completed: the gyro bias is known
  uint32_t bad_run_ = 0;
  bool in_tap_ = false;          // a tap began (the gyros surprised) and its motion still shows
  uint32_t excused_run_ = 0;     // samples of the current tap whose accelerometer pair was excused
  int last_gyro_count_ = 0;      // gyros the last good sample ingested (0 after a bad one)
};

}  // namespace cubed::estimator
