// The commissioning report's own method, kept as the baseline the fused filter is measured
// against (docs/physics.md §8), with the two sign errors of docs/physics.md §2 and §4 corrected:
//   phi      = −atan(G_x / G_y)                          report eq. 6, the ratio form as written
//   theta    = asin(G_z / ((1 − mu)·g))                  z alone, as the report does
//   phi_dot  = −omega_z                                  the report has +omega_z: wrong sign (§4)
//   phi_ddot = (f2_x + g·sin(phi)·cos(theta)) / r2       report eq. 8 has −: wrong sign (§3)
// each then smoothed by the mean of the last n = 5 values (docs/physics.md §7).
// eq. 8 uses sensor 2: at the larger radius the same accelerometer noise is divided by the
// larger r, so its phi_ddot is the less noisy of the two. The per-sample phi (not its average)
// enters eq. 8, so gravity cancels sample by sample.
#pragma once

#include "estimator/moving_average.hpp"
#include "estimator/params.hpp"
#include "estimator/types.hpp"

namespace cubed::estimator {

class BaselineMode {
 public:
  static constexpr std::size_t window = 5;  // docs/physics.md §7, §8

  struct Result {
    double phi, phi_dot, phi_ddot, theta;
  };

  explicit BaselineMode(const Params& params) noexcept;

  // f1, f2: calibrated specific forces (cube frame); phi_dot_gyro = −omega_z.
  Result update(const Vec3& f1, const Vec3& f2, double phi_dot_gyro) noexcept;
  // This one sample's values (eqs. 6, 8), without entering them into the averages.
  Result peek(const Vec3& f1, const Vec3& f2, double phi_dot_gyro) const noexcept;
  // Enters one sample's values (from peek) into the averages; returns the averages.
  Result push(const Result& sample) noexcept;
  void reset() noexcept;
  bool full() const noexcept { return phi_.full(); }

 private:
  double r2_m_, g_mps2_, mu_;
  MovingAverage<window> phi_, phi_dot_, phi_ddot_, theta_;
};

}  // namespace cubed::estimator
