#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/param_check.hpp"

namespace cubed::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

void validate(const PlantParams& p) {
  for_each_plant_param(p, [](const char* key, double value, const config::NumberRange& range, const char* unit) {
    check_param(std::string("plant.") + key, value, range, unit);
  });
}

Plant::Plant(const PlantParams& params)
    : params_(params),
      inertia_body_(params.body_inertia_kg_m2 + params.wheel_mass_kg * params.wheel_distance_m * params.wheel_distance_m),
      gravity_gain_((params.body_mass_kg * params.body_com_distance_m + params.wheel_mass_kg * params.wheel_distance_m) *
                    params.gravity_m_s2),
      floor_angle_rad_(params.floor_angle_deg * kDegToRad) {
  validate(params);
}

double Plant::floor_torque(const PlantState& s) const noexcept {
  // One-sided spring-damper at each face: it pushes the body back, never pulls (lift-off).
  double torque = 0.0;
  if (s.phi > floor_angle_rad_) {
    torque = -params_.floor_stiffness_nm_per_rad * (s.phi - floor_angle_rad_) - params_.floor_damping_nm_s_per_rad * s.phi_dot;
    torque = std::min(torque, 0.0);
  } else if (s.phi < -floor_angle_rad_) {
    torque = params_.floor_stiffness_nm_per_rad * (-floor_angle_rad_ - s.phi) - params_.floor_damping_nm_s_per_rad * s.phi_dot;
    torque = std::max(torque, 0.0);
  }
  return torque;
}

Plant::Derivative Plant::derivative(const PlantState& s, const PlantInputs& in) const noexcept {
  const double motor = in.motor_enabled ? std::clamp(in.motor_torque_nm, -params_.motor_max_torque_nm, params_.motor_max_torque_nm)
                                        : 0.0;
  const double brake = in.brake ? -std::clamp(params_.brake_damping_nm_s * s.wheel_speed, -params_.brake_max_torque_nm,
                                              params_.brake_max_torque_nm)
                                : 0.0;
  // Every torque between wheel and body (see the header): + on the wheel, − on the body.
  const double internal = motor - params_.wheel_friction_nm_s * s.wheel_speed + brake;
  if (in.held) {
    // The hand holds the body; the wheel still spins against it.
    return {0.0, 0.0, internal / params_.wheel_inertia_kg_m2};
  }
  const double body_external =
      gravity_gain_ * std::sin(s.phi) - params_.pivot_friction_nm_s * s.phi_dot + floor_torque(s) + in.body_torque_nm;
  const double phi_ddot = (body_external - internal) / inertia_body_;
  const double wheel_ddot = internal / params_.wheel_inertia_kg_m2 - phi_ddot;
  return {s.phi_dot, phi_ddot, wheel_ddot};
}

double Plant::phi_ddot(const PlantState& s, const PlantInputs& inputs) const noexcept {
  return derivative(s, inputs).phi_ddot;
}

void Plant::step(const PlantInputs& in) noexcept {
  if (in.held) {
    state_.phi = in.held_phi;
    state_.phi_dot = in.held_phi_dot;
  }
  const double h = params_.substep_s;
  auto add = [](const PlantState& s, const Derivative& d, double dt) {
    return PlantState{s.phi + dt * d.phi_dot, s.phi_dot + dt * d.phi_ddot, s.wheel_speed + dt * d.wheel_ddot};
  };
  const Derivative k1 = derivative(state_, in);
  const Derivative k2 = derivative(add(state_, k1, h / 2), in);
  const Derivative k3 = derivative(add(state_, k2, h / 2), in);
  const Derivative k4 = derivative(add(state_, k3, h), in);
  state_.phi += h / 6 * (k1.phi_dot + 2 * k2.phi_dot + 2 * k3.phi_dot + k4.phi_dot);
  state_.phi_dot += h / 6 * (k1.phi_ddot + 2 * k2.phi_ddot + 2 * k3.phi_ddot + k4.phi_ddot);
  state_.wheel_speed += h / 6 * (k1.wheel_ddot + 2 * k2.wheel_ddot + 2 * k3.wheel_ddot + k4.wheel_ddot);
}

void Plant::apply_impulse(double angular_impulse_nms) noexcept {
  const double delta_phi_dot = angular_impulse_nms / inertia_body_;
  state_.phi_dot += delta_phi_dot;
  state_.wheel_speed -= delta_phi_dot;  // the wheel's absolute speed φ̇ + ψ̇ is unchanged
}

double Plant::angular_momentum(const PlantState& s) const noexcept {
  return inertia_body_ * s.phi_dot + params_.wheel_inertia_kg_m2 * (s.phi_dot + s.wheel_speed);
}

double Plant::energy(const PlantState& s) const noexcept {
  const double wheel_abs = s.phi_dot + s.wheel_speed;
  return 0.5 * inertia_body_ * s.phi_dot * s.phi_dot + 0.5 * params_.wheel_inertia_kg_m2 * wheel_abs * wheel_abs +
         gravity_gain_ * std::cos(s.phi);
}

}  // namespace cubed::sim
