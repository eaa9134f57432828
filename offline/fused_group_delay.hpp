// How late, and how attenuated, each output of the fused filter follows the true signal: the
// frequency response of the steady-state (time-invariant) filter at the nominal period, both
// gyros and the accelerometer pair used every cycle, upright (phi = theta = 0).
// Steady state: iterate the Riccati recursion to convergence, K = P⁻Hᵀ(HP⁻Hᵀ+R)⁻¹. Then
// x⁺(k) = A·x⁺(k−1) + K·z(k), A = (I − KH)F. For a true sinusoid x_true·e^{jωkT} the estimate is
// X = (e^{jωT}I − A)⁻¹·e^{jωT}·K·H·x_true, and per output H_i(ω) = X_i / x_true,i.
// Group delay = −d arg H_i / dω (central difference). Offline only (it allocates).
#pragma once

#include "estimator/params.hpp"

namespace cubed::estimator {

struct Response {
  double gain = 0;            // |H(ω)|
  double phase_delay_s = 0;   // −arg H(ω) / ω
  double group_delay_s = 0;   // −d arg H / dω
};

struct FusedResponse {
  Response phi, phi_dot, phi_ddot, theta;
};

FusedResponse fused_response(const Params& params, double frequency_hz);

}  // namespace cubed::estimator
