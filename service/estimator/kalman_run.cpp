#include "estimator/kalman_run.hpp"

#include <algorithm>

namespace cubed::estimator {

// A sample is good when every part the filter was given passed, or when the only failure is the
// accelerometer pair during a tap: the two gyros — checked against each other — report motion
// the prediction did not foresee, and the pulse's jerk, through the dies' sample skew, moves G
// (sample_timing.hpp). The filter then followed the gyros; the pair waits for the next sample.
// A lone accelerometer fault (a flipped bit) has no such motion in the gyros and stays flagged.
// A tap begins with a gyro surprise and lasts while the samples still surprise the filter (the
// gyros, or the tangential acceleration at the pulse's end); for its later samples two agreeing
// gyros suffice, since the filter has followed them and they surprise no more while the pulse
// still moves G. The excuse is short-lived and needs a filter that was on track: a pulse is over
// within a few samples (max_excused_samples excused per tap), and only a filter that ingested
// the gyros and a good sample just before can tell a tap from its own error (after a saturated
// fall the gyros' return is a surprise too, to a filter that is simply lost).
Excuse KalmanRun::excuse() const noexcept {
  if (excused_run_ >= params_.max_excused_samples || bad_run_ != 0 || last_gyro_count_ == 0) return Excuse::none;
  return in_tap_ ? Excuse::continuing : Excuse::on_surprise;
}

bool KalmanRun::judge(const Measurement& m, const CorrectResult& r, Output& out) noexcept {
  const bool good = !m.bad && !r.gyro_rejected && (!r.accel_rejected || r.excused);
  if (!good) {
    in_tap_ = false;
    excused_run_ = 0;
    if (!m.bad) out.status |= status::implausible;
    return false;
  }
  if (r.excused) {
    in_tap_ = true;
    ++excused_run_;
    out.status &= ~status::implausible;
    return true;
  }
  in_tap_ = in_tap_ ? r.gyro_surprise || r.accel_surprise : r.gyro_surprise;
  if (!in_tap_) excused_run_ = 0;
  return true;
}

void KalmanRun::mark_warmup_and_validity(bool usable, Output& out) const noexcept {
  // A restart after a bad run (the jump-up's brake jolt saturates the accelerometers for a few
  // samples) keeps the learnt gyro bias, so it needs only a short re-convergence: the rise
  // that follows lasts ~200 ms, as long as a full warm-up.
  const uint32_t needed = converged_once_ ? std::min(params_.rewarmup_samples, params_.warmup_samples)
                                          : params_.warmup_samples;
  const bool warming = !initialised_ || good_since_start_ < needed;
  if (warming) out.status |= status::warming_up;
  if (usable && !warming) out.status |= status::valid;
}

}  // namespace cubed::estimator
