// A die's free-running sample clock. Each LSM9DS0 die converts on its own internal oscillator
// (the two chips, and the gyro and accelerometer within one chip, run on independent internal
// clocks: docs/estimator.md "Sample timing"), so its conversions are at epoch + j·T_die with
// T_die = 1/(ODR·(1 + frequency_error)), not at the loop's edges. The one exception is the die
// whose data-ready line *is* the loop's edge (sensor 1's accelerometer): it is "locked" and
// converts at exact integer multiples of 1/ODR from t = 0.
//
// The first non-zero ODR a die is asked about counts as configured at t = 0 (the conversions
// then do not depend on when, or how often, the simulator is asked); a later ODR change
// restarts the clock's phase at that time (as a CTRL_REG1 write does). sample_index counts
// conversions since t = 0 (0 = none yet) and keeps counting across ODR changes.
#pragma once

#include <cstdint>

namespace cubed::sim {

class DieClock {
 public:
  // frequency_error: fractional (0.002 = the oscillator runs 0.2 % fast). phase_fraction in
  // [0, 1): where in its period the clock starts after power-up. Ignored when locked.
  DieClock(double frequency_error, double phase_fraction, bool locked) noexcept;

  // Updates the clock for the ODR the die is configured for at t_ns (ns since the scenario's
  // t = 0; 0 Hz = powered down, the output holds) and returns the newest sample index.
  uint64_t newest_index(int64_t t_ns, double odr_hz) noexcept;

  // When conversion `sample_index` happened (valid for indices of the current ODR setting).
  int64_t conversion_time_ns(uint64_t sample_index) const noexcept;

  double period_ns() const noexcept { return period_ns_; }
  bool locked() const noexcept { return locked_; }

 private:
  void restart(int64_t t_ns, double odr_hz) noexcept;

  double frequency_error_;
  double phase_fraction_;
  bool locked_;
  double odr_hz_ = 0.0;
  double period_ns_ = 0.0;
  int64_t locked_period_ns_ = 0;
  int64_t epoch_ns_ = 0;        // time of the first conversion at this ODR
  uint64_t index_base_ = 0;     // conversions before this ODR setting
  uint64_t newest_ = 0;
  bool started_ = false;
};

}  // namespace cubed::sim
