// Physical parameters of the simulated cube face on its edge with a reaction wheel and brake.
// Field names (snake_case, unit suffix) are the TOML keys of the [sim.plant] table
// (sim/sim_config.cpp).
// Orders of magnitude: Gajamohan et al., "The Cubli", IROS 2012 (1-D prototype, 15 cm side:
// wheel ~0.2 kg, wheel inertia ~0.6e-3 kg m², friction coefficients ~1e-3 and ~5e-5 N m s),
// scaled to this cube's heavier body (total ~1.5 kg).
#pragma once

#include "config/number_range.hpp"

namespace cubed::sim {

struct PlantParams {
  // m_K: mass of the body without the wheel. kg, (0, 10], default 1.3.
  double body_mass_kg = 1.3;
  // l_K: pivot to the body's centre of mass. m, (0, 0.5], default 0.106 (= 0.15/√2, cube centre).
  double body_com_distance_m = 0.106;
  // Θ_K^(A): body inertia about the pivot axis, without the wheel. kg m², (0, 1], default 0.012
  // (a uniform 1.3 kg square plate of side 0.15 m would give 2/3·m·a² = 0.0195; mass is
  // concentrated nearer the pivot in the Cubli's frame).
  double body_inertia_kg_m2 = 0.012;
  // m_w: wheel mass. kg, (0, 2], default 0.2.
  double wheel_mass_kg = 0.2;
  // l: pivot to the wheel axis. m, (0, 0.5], default 0.106.
  double wheel_distance_m = 0.106;
  // Θ_w: wheel inertia about its own axis. kg m², (0, 0.1], default 6e-4.
  double wheel_inertia_kg_m2 = 6e-4;
  // C_b: viscous friction of the pivot (body against floor). N m s/rad, [0, 0.1], default 1e-3.
  double pivot_friction_nm_s = 1e-3;
  // C_w: viscous friction of the wheel bearing (wheel against body). N m s/rad, [0, 0.01],
  // default 5e-5.
  double wheel_friction_nm_s = 5e-5;
  // Motor torque saturation |T_M|. N m, (0, 5], default 0.4.
  double motor_max_torque_nm = 0.4;
  // Brake: torque on the wheel relative to the body, −clamp(brake_damping·ψ̇, ±brake_max).
  // N m, (0, 50], default 8 (stops a 200 rad/s wheel in ~15 ms).
  double brake_max_torque_nm = 8.0;
  // N m s/rad, (0, 2], default 0.5: the slope near ψ̇ = 0 (time constant Θ_w/0.5 ≈ 1.2 ms,
  // resolved by the sub-step; this replaces an infinitely stiff stick model).
  double brake_damping_nm_s = 0.5;
  // The faces the cube rests on: φ = ±floor_angle. deg, (0, 90], default 45.
  double floor_angle_deg = 45.0;
  // Floor contact: a stiff, damped one-sided spring (pushes only, so the cube can lift off).
  // N m/rad, (0, 1e5], default 2000 (rest penetration ≈ 0.03° under the full weight).
  double floor_stiffness_nm_per_rad = 2000.0;
  // N m s/rad, [0, 100], default 8 (≈ 0.75 of critical: the cube lands without bouncing).
  double floor_damping_nm_s_per_rad = 8.0;
  // g. m/s², [0, 20], default 9.80665 (standard gravity; set the local value if known;
  // 0 only in tests that isolate the internal torques).
  double gravity_m_s2 = 9.80665;
  // Θ: constant print tilt of the face towards the sensors' +z (docs/physics.md §1). deg,
  // [−10, 10], default 1.5. Enters only the sensor model; the motion stays in the plane.
  double theta_deg = 1.5;
  // Fixed RK4 integration step. s, [1e-5, 1e-3], default 2.5e-4 (4 kHz: 20 steps per 5 ms
  // loop period; the floor's 370 rad/s and the brake's 870 1/s stay well inside RK4's range).
  double substep_s = 2.5e-4;
};

// Every [sim.plant] key, declared once: visit(key, field, range, unit) for each, in the shipped
// file's order. The loader (sim_config.cpp) reads by this list and validate() checks by it.
template <typename P, typename Visit>
void for_each_plant_param(P& p, Visit&& visit) {
  using R = config::NumberRange;
  visit("body_mass_kg", p.body_mass_kg, R{0, 10, true}, "kg");
  visit("body_com_distance_m", p.body_com_distance_m, R{0, 0.5, true}, "metres");
  visit("body_inertia_kg_m2", p.body_inertia_kg_m2, R{0, 1, true}, "kg m^2");
  visit("wheel_mass_kg", p.wheel_mass_kg, R{0, 2, true}, "kg");
  visit("wheel_distance_m", p.wheel_distance_m, R{0, 0.5, true}, "metres");
  visit("wheel_inertia_kg_m2", p.wheel_inertia_kg_m2, R{0, 0.1, true}, "kg m^2");
  visit("pivot_friction_nm_s", p.pivot_friction_nm_s, R{0, 0.1}, "N m s/rad");
  visit("wheel_friction_nm_s", p.wheel_friction_nm_s, R{0, 0.01}, "N m s/rad");
  visit("motor_max_torque_nm", p.motor_max_torque_nm, R{0, 5, true}, "N m");
  visit("brake_max_torque_nm", p.brake_max_torque_nm, R{0, 50, true}, "N m");
  visit("brake_damping_nm_s", p.brake_damping_nm_s, R{0, 2, true}, "N m s/rad");
  visit("floor_angle_deg", p.floor_angle_deg, R{0, 90, true}, "degrees");
  visit("floor_stiffness_nm_per_rad", p.floor_stiffness_nm_per_rad, R{0, 1e5, true}, "N m/rad");
  visit("floor_damping_nm_s_per_rad", p.floor_damping_nm_s_per_rad, R{0, 100}, "N m s/rad");
  visit("gravity_m_s2", p.gravity_m_s2, R{0, 20}, "m/s^2");
  visit("theta_deg", p.theta_deg, R{-10, 10}, "degrees");
  visit("substep_s", p.substep_s, R{1e-5, 1e-3}, "seconds");
}

// Throws std::invalid_argument naming the key ("sim.plant.KEY") and its allowed range.
void validate(const PlantParams& params);

}  // namespace cubed::sim
