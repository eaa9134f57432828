// The measurement step, the same in every mode: one cycle's Input calibrated and checked into a
// Measurement the modes ingest (estimator.hpp: calibration → plausibility → mode → status).
//   - per sensor: usable at all (ok, finite, accelerometer not saturated), the gyro dropped alone
//     when only it saturated;
//   - the accelerometer pair: G and its plausibility (docs/physics.md §3), phi_acc, theta_acc and
//     the tangential phi_ddot;
//   - the gyros: phi_dot = −omega_z (docs/physics.md §4), the mean of the fresh ones,
//     cross-checked against each other;
//   - the radial axes against the gyro rate.
// Each check allows for the motion the last estimate had (Motion), widened by what this cycle's
// tangential difference and gyros show beyond it: a tap is in the measurements before the
// estimate knows it. No state: everything it needs from the past comes in as arguments.
#pragma once

#include "estimator/calibration.hpp"
#include "estimator/fused.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator {

// Magnitudes the plausibility checks allow for.
struct Motion {
  double phi_dot = 0, phi_ddot = 0, phi_dddot = 0;
};

struct Measurement {
  bool bad = false;             // some part of this sample must not be used: predict only
  bool accel_suspect = false;   // the pair failed a check the gyros may yet explain (a tap)
  bool gyro_saturated = false;  // a gyro was dropped for saturation (no rate from it)
  double accel_skew_s = 0;      // how far apart the two accelerometers' samples may be
  FusedMeasurement fused;       // what a Kalman mode may ingest
  Vec3 f1{}, f2{};              // calibrated specific forces (baseline mode)
};

class MeasurementStep {
 public:
  MeasurementStep(const Params& params, const Calibration& calibration) noexcept;

  // `last`: the last estimate's motion; `gyro_bias_rad_s`: its gyro bias (the radial check
  // compares with the bias-corrected rate). Sets out's sensor, saturation, stale and
  // implausible bits and its diagnostics (gravity_ratio, phi_acc, phi_ddot_tan, phi_dot_gyro).
  Measurement measure(const Input& in, const Motion& last, double gyro_bias_rad_s, Output& out) const noexcept;

 private:
  void accel_pair(const Input& in, const Vec3 (&f)[2], const bool (&usable)[2], Motion& motion, Measurement& m,
                  Output& out) const noexcept;
  void gyros(const Input& in, const Vec3 (&w)[2], const bool (&gyro_usable)[2], Motion& motion, Measurement& m,
             Output& out) const noexcept;
  void radial(const Vec3 (&f)[2], const bool (&usable)[2], const Motion& motion, double gyro_bias_rad_s,
              Measurement& m, Output& out) const noexcept;

  Params params_;
  Calibration calibration_;
  double mu_;
};

}  // namespace cubed::estimator
