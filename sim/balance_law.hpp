// The simulator's built-in stabilising torque law, so scenarios can show realistic balancing
// motion without the external controller. Linear state feedback on (φ, φ̇, ψ̇):
//   T_M = k_phi·φ + k_phi_dot·φ̇ + k_wheel·ψ̇
// with gains from pole placement on the plant linearised about upright (friction neglected):
//   Θ_w·J·s³ + (Θ_w·k_phi_dot − k_wheel·(J + Θ_w))·s² + Θ_w·(k_phi − a)·s + k_wheel·a = 0,
// J = Θ_K + m_w l², a = (m_K l_K + m_w l)·g, placed as a triple pole at −p: (s + p)³.
// The k_wheel term bleeds off wheel speed (without it the wheel would run away).
#pragma once

#include "sim/plant.hpp"

namespace cubed::sim {

class BalanceLaw {
 public:
  // pole_rad_s: p, the closed loop's triple real pole. Default 8 rad/s keeps the torque for a
  // 2° disturbance (~0.15 N m) well under the default motor limit.
  explicit BalanceLaw(const Plant& plant, double pole_rad_s = 8.0) noexcept;

  double torque_nm(const PlantState& s) const noexcept {
    return k_phi_ * s.phi + k_phi_dot_ * s.phi_dot + k_wheel_ * s.wheel_speed;
  }

  double k_phi() const noexcept { return k_phi_; }
  double k_phi_dot() const noexcept { return k_phi_dot_; }
  double k_wheel() const noexcept { return k_wheel_; }

 private:
  double k_phi_;
  double k_phi_dot_;
  double k_wheel_;
};

}  // namespace cubed::sim
