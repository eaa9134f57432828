// The fused mode: a Kalman filter on a constant-jerk (white-snap) kinematic model,
// state x = [phi, phi_dot, phi_ddot, phi_dddot, gyro_bias], plus theta as a separate random walk
// (it is decoupled: phi from atan2 over x, y does not depend on theta's cos factor,
// docs/physics.md §3).
// Measurements each cycle, all from the two-accelerometer geometry (two_accel_geometry.hpp):
//   phi_acc       = phi + noise             (from G: accurate, noisy; docs/physics.md §3)
//   phi_ddot_tan  = phi_ddot + noise        ((f1_x − f2_x)/(r1 − r2), gravity cancels exactly)
//   phi_dot_gyro  = phi_dot + gyro_bias + noise   (−omega_z, docs/physics.md §4; low noise, biased)
//   theta_acc     = theta + noise
// phi_acc and phi_ddot_tan come from the same x-axis readings, so their noise is strongly
// correlated (ρ ≈ 0.9 at the default radii): they are updated jointly with the covariance
// derived in accel_noise(). phi_acc, theta_acc and a lone gyro are gated on their distance from
// the prediction (in standard deviations); if any fails, none is applied and the filter only
// predicts (a corrupt sample: the Pi's I²C clock-stretching bug, raspberrypi/linux#254).
// Fixed-size Eigen: nothing here allocates.
// Why white snap rather than white jerk: a white-jerk prior says phi_ddot has power up to
// Nyquist (PSD ∝ 1/f²), so the filter must pass the tangential difference's white noise there;
// on the synthetic balancing motion (tests/estimator) the best white-jerk tuning within 5 ms of
// delay left ≈ 0.095 rad/s² RMS on phi_ddot, the white-snap one (PSD ∝ 1/f⁴) ≈ 0.085, and it
// tracks motion up to constant jerk without lag.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "estimator/filter_core.hpp"
#include "estimator/params.hpp"
#include "estimator/sample_timing.hpp"

namespace cubed::estimator {

namespace fused {

inline constexpr int state_size = 5;
using State = Eigen::Matrix<double, state_size, 1>;
using Covariance = Eigen::Matrix<double, state_size, state_size>;
enum Index : int { phi = 0, phi_dot = 1, phi_ddot = 2, phi_dddot = 3, gyro_bias = 4 };

// x(k+1) = F·x(k): phi_dddot (jerk) held constant over dt.
Covariance transition(double dt_s) noexcept;
// Discrete white-snap noise (continuous PSD q on the jerk's derivative, exactly integrated over
// dt: Q_ij = q·dt^(a+b+1)/(a!·b!·(a+b+1)), a = 3 − i, b = 3 − j) plus the gyro bias random walk.
Covariance process_noise(const Params& params, double dt_s) noexcept;
// Covariance of [phi_acc, phi_ddot_tan] for i.i.d. accelerometer noise σ on each axis: var
// σ²(1+mu²)/|G_xy|², 2σ²/(r1−r2)², covariance −s·cos(phi)·σ²(1+mu)/(|G_xy|·(r1−r2)).
Eigen::Matrix2d accel_noise(const Params& params, double phi, double theta) noexcept;
// Variance of theta_acc: the G_z noise over |G|.
double theta_noise(const Params& params) noexcept;

}  // namespace fused

struct FusedMeasurement {
  bool has_accel = false;  // both accelerometers fresh, usable and passing the Estimator's checks
  double phi_acc = 0, phi_ddot_tan = 0, theta_acc = 0;
  int gyro_count = 0;      // usable fresh gyros averaged into phi_dot_gyro (0, 1 or 2)
  double phi_dot_gyro = 0;
  timing::Ages ages;       // when the dies converted (sample_timing.hpp)
  bool accel_failed_checks = false;  // the pair failed the Estimator's |G| or radial check
};

// When a filter may excuse a rejected accelerometer pair (KalmanRun::excuse).
enum class Excuse {
  none,         // never: the pair's failure makes the sample bad
  on_surprise,  // if the two gyros report motion the prediction did not foresee (a tap begins)
  continuing,   // the tap of the last samples is still on: two agreeing gyros suffice
};

// What a filter's correct() did with each part of a measurement. The Estimator judges the
// sample from it: a rejected accelerometer pair is a fault unless the gyros explain it.
struct CorrectResult {
  bool accel_rejected = false;  // phi_acc or theta_acc outside the gate: the pair not applied
  bool gyro_rejected = false;   // a lone gyro outside its gate: nothing applied
  bool gyro_surprise = false;   // two (cross-checked) gyros agree on a rate outside the gate:
                                // real motion the process model did not foresee (a tap)
  bool accel_surprise = false;  // the pair was applied, its phi_ddot_tan far outside the gate:
                                // a torque pulse begins or ends (the filter widened to follow it)
  bool excused = false;         // the pair was rejected but the surprise excused it: gyros applied
};

class FusedFilter : public FilterCore<fused::state_size> {
 public:
  explicit FusedFilter(const Params& params) noexcept;

  // Start from one plausible measurement; keeps the last gyro bias estimate (a stored bias,
  // not one re-learned at every start).
  void initialise(const FusedMeasurement& m) noexcept;
  void predict(double dt_s) noexcept;
  // Applies m when every part passes its gate. A lone gyro that fails: nothing applied. An
  // accelerometer pair that fails (its gate or m.accel_failed_checks): not applied, the two
  // cross-checked gyros still are (a lone one is not); excused as `excuse` says.
  CorrectResult correct(const FusedMeasurement& m, Excuse excuse) noexcept;
  // reset(), healthy(), theta(): filter_core.hpp.

  const fused::State& state() const noexcept { return x_; }
  const fused::Covariance& covariance() const noexcept { return P_; }

 private:
  Params params_;
  double gate2_;            // innovation_gate_sigma²
  double nominal_dt_s_;
  fused::Covariance F_nominal_, Q_nominal_;  // precomputed for the usual period
  timing::Geometry geometry_;
};

}  // namespace cubed::estimator
