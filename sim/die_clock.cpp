#include "sim/die_clock.hpp"

#include <cmath>

namespace cubed::sim {

DieClock::DieClock(double frequency_error, double phase_fraction, bool locked) noexcept
    : frequency_error_(locked ? 0.0 : frequency_error), phase_fraction_(locked ? 0.0 : phase_fraction), locked_(locked) {}

void DieClock::restart(int64_t t_ns, double odr_hz) noexcept {
  index_base_ = newest_;
  odr_hz_ = odr_hz;
  if (odr_hz <= 0.0) {
    return;
  }
  // The first ODR a die is configured for counts as running since t = 0, so what the die
  // converts does not depend on when the simulator is first asked; later changes restart it.
  if (!started_) {
    started_ = true;
    t_ns = 0;
  }
  if (locked_) {
    // Integer period, so the conversions are exactly k·period: the loop's timerfd edges.
    locked_period_ns_ = std::llround(1e9 / odr_hz);
    period_ns_ = static_cast<double>(locked_period_ns_);
    const int64_t k = (t_ns + locked_period_ns_ - 1) / locked_period_ns_;  // next grid point ≥ t
    epoch_ns_ = (t_ns <= 0 ? 0 : k) * locked_period_ns_;
    return;
  }
  period_ns_ = 1e9 / (odr_hz * (1.0 + frequency_error_));
  epoch_ns_ = t_ns + static_cast<int64_t>(std::floor(phase_fraction_ * period_ns_));
}

uint64_t DieClock::newest_index(int64_t t_ns, double odr_hz) noexcept {
  if (odr_hz != odr_hz_) {
    restart(t_ns, odr_hz);
  }
  if (odr_hz_ <= 0.0 || t_ns < epoch_ns_) {
    return newest_;
  }
  const int64_t since = t_ns - epoch_ns_;
  uint64_t j = 0;
  if (locked_) {
    j = static_cast<uint64_t>(since / locked_period_ns_);
  } else {
    j = static_cast<uint64_t>(std::floor(static_cast<double>(since) / period_ns_));
    // Guard the float division: the conversion found is the newest one not after t.
    while (j > 0 && conversion_time_ns(index_base_ + j + 1) > t_ns) {
      --j;
    }
    while (conversion_time_ns(index_base_ + j + 2) <= t_ns) {
      ++j;
    }
  }
  newest_ = index_base_ + j + 1;
  return newest_;
}

int64_t DieClock::conversion_time_ns(uint64_t sample_index) const noexcept {
  const uint64_t j = sample_index > index_base_ ? sample_index - index_base_ - 1 : 0;
  if (locked_) {
    return epoch_ns_ + static_cast<int64_t>(j) * locked_period_ns_;
  }
  return epoch_ns_ + static_cast<int64_t>(std::floor(static_cast<double>(j) * period_ns_));
}

}  // namespace cubed::sim
