#include "sim/balance_law.hpp"

namespace cubed::sim {

BalanceLaw::BalanceLaw(const Plant& plant, double p) noexcept {
  const double j = plant.body_inertia_about_pivot();
  const double a = plant.gravity_torque_gain();
  const double tw = plant.params().wheel_inertia_kg_m2;
  // Match coefficients of the characteristic polynomial (header) with (s + p)³·Θ_w·J.
  k_wheel_ = p * p * p * tw * j / a;
  k_phi_ = a + 3 * p * p * j;
  k_phi_dot_ = (3 * p * tw * j + k_wheel_ * (j + tw)) / tw;
}

}  // namespace cubed::sim
