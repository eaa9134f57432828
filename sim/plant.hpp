// Rigid-body model of one cube face balancing on its edge, driven by a reaction wheel with a
// motor and a brake (the commissioning report's body equation, docs/physics.md §5; Gajamohan et
// al., "The Cubli", IROS 2012, eq. 1–2).
//
// Coordinates: φ (body against the world, 0 = upright, grows towards the cube frame's +x) and
// ψ, the wheel's angle *relative to the body* (what the motor driver measures, the report's φ̇_w).
// Lagrange with T = ½(Θ_K + m_w l²)φ̇² + ½Θ_w(φ̇ + ψ̇)² and V = (m_K l_K + m_w l)·g·cos φ:
//   (Θ_K + m_w l²)·φ̈ = (m_K l_K + m_w l)·g·sin φ − C_b·φ̇ + T_floor − T_int       (body)
//   Θ_w·(φ̈ + ψ̈)     = T_int,  T_int = T_M − C_w·ψ̇ + T_brake                     (wheel)
// T_int is every torque between wheel and body: the motor's T_M accelerates the wheel (+ψ) and
// reacts on the body with −T_M, exactly the report's "− T_M". The bearing friction −C_w·ψ̇ on the
// wheel reacts on the body as +C_w·ψ̇ (Cubli eq. 1); the report's "− C_K·φ̇_w" has the opposite
// sign for a wheel-bearing friction, so we read the report's term as the pivot friction C_b·φ̇
// and model both frictions explicitly. The brake is an internal torque: it conserves the
// angular momentum about the pivot, L = (Θ_K + m_w l²)·φ̇ + Θ_w·(φ̇ + ψ̇), and hands the
// wheel's momentum to the body (the jump-up). Only gravity, pivot friction and the floor
// change L.
#pragma once

#include <cstdint>

#include "sim/plant_params.hpp"

namespace cubed::sim {

struct PlantState {
  double phi = 0.0;          // rad
  double phi_dot = 0.0;      // rad/s
  double wheel_speed = 0.0;  // ψ̇, rad/s, wheel relative to the body
};

struct PlantInputs {
  double motor_torque_nm = 0.0;  // T_M on the wheel (+ accelerates ψ̇), clamped to the motor's max
  bool motor_enabled = true;     // false: driver off, T_M = 0 whatever is commanded
  bool brake = false;            // brake engaged: stops the wheel relative to the body
  bool held = false;             // a hand holds the body at held_phi (static poses, rocking)
  double held_phi = 0.0;         // rad
  double held_phi_dot = 0.0;     // rad/s, the hand's motion (0 for a static pose)
  double held_phi_ddot = 0.0;    // rad/s², reported to the sensors (the hand supplies the torque)
  double body_torque_nm = 0.0;   // an external torque on the body about the pivot (a finger's tap)
};

class Plant {
 public:
  explicit Plant(const PlantParams& params);  // validates, throws std::invalid_argument

  // Advances by one fixed RK4 sub-step (params.substep_s) with constant inputs.
  void step(const PlantInputs& inputs) noexcept;

  // φ̈ the equations give for this state and these inputs.
  double phi_ddot(const PlantState& s, const PlantInputs& inputs) const noexcept;

  // A disturbance: an angular impulse about the pivot applied to the body (a tap). The wheel's
  // absolute speed does not change in the instant, so ψ̇ changes by −Δφ̇. N m s.
  void apply_impulse(double angular_impulse_nms) noexcept;

  // L about the pivot (see above). N m s.
  double angular_momentum(const PlantState& s) const noexcept;
  // Kinetic + potential energy, V = (m_K l_K + m_w l)·g·cos φ (zero with the face horizontal). J.
  double energy(const PlantState& s) const noexcept;

  const PlantState& state() const noexcept { return state_; }
  void set_state(const PlantState& s) noexcept { state_ = s; }
  const PlantParams& params() const noexcept { return params_; }
  double substep_s() const noexcept { return params_.substep_s; }
  // Θ_K + m_w l² and (m_K l_K + m_w l)·g, the linear model's coefficients.
  double body_inertia_about_pivot() const noexcept { return inertia_body_; }
  double gravity_torque_gain() const noexcept { return gravity_gain_; }

 private:
  struct Derivative {
    double phi_dot, phi_ddot, wheel_ddot;
  };
  Derivative derivative(const PlantState& s, const PlantInputs& in) const noexcept;
  double floor_torque(const PlantState& s) const noexcept;

  PlantParams params_;
  double inertia_body_;  // Θ_K + m_w l²
  double gravity_gain_;  // (m_K l_K + m_w l)·g
  double floor_angle_rad_;
  PlantState state_;
};

}  // namespace cubed::sim
