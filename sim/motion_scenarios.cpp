#include "sim/motion_scenarios.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "sim/balance_law.hpp"
#include "sim/counter_random.hpp"

namespace cubed::sim {
namespace {

constexpr double kPi = std::numbers::pi;

class Taps final : public Scenario {
 public:
  Taps(const Plant& plant, uint64_t seed)
      : law_(plant), inertia_(plant.body_inertia_about_pivot()), seed_(seed) {}
  PlantState initial_state() const noexcept override { return {1.0 * kPi / 180.0, 0.0, 0.0}; }
  ScenarioCommand command(double t_s, const PlantState& s, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_torque_nm = law_.torque_nm(s);
    // A torque on the body, not an impulse: the plant's phi_ddot, and so what the simulated
    // accelerometers read, carries the pulse.
    const auto tap = static_cast<uint64_t>(std::floor(t_s / kInterval_s));
    if (tap == 0) return c;  // settle first
    const double tau = t_s - static_cast<double>(tap) * kInterval_s;
    if (tau < kPulse_s) {
      const double size = kMin_rad_s + (kMax_rad_s - kMin_rad_s) * uniform01(seed_, 0x7A95, tap);
      const double sign = uniform01(seed_, 0x7A96, tap) < 0.5 ? -1.0 : 1.0;
      // A half-sine of area size·J: peak π/2 · size / pulse.
      c.inputs.body_torque_nm = sign * size * inertia_ * kPi / (2.0 * kPulse_s) * std::sin(kPi * tau / kPulse_s);
    }
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  static constexpr double kInterval_s = 1.5;
  static constexpr double kPulse_s = 0.02;
  static constexpr double kMin_rad_s = 1.0, kMax_rad_s = 1.5;
  BalanceLaw law_;
  double inertia_;
  uint64_t seed_;
  std::string name_ = "taps";
};

class Rock final : public Scenario {
 public:
  explicit Rock(const Plant& plant) : substep_s_(plant.params().substep_s) {}
  PlantState initial_state() const noexcept override {
    double phi = 0, phi_dot = 0, phi_ddot = 0;
    motion(0.0, phi, phi_dot, phi_ddot);
    return {phi, phi_dot, 0.0};
  }
  ScenarioCommand command(double t_s, const PlantState&, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_enabled = false;
    c.inputs.held = true;
    // Plant::step puts the body where the hand is and records it at the sub-step's end.
    motion(t_s + substep_s_, c.inputs.held_phi, c.inputs.held_phi_dot, c.inputs.held_phi_ddot);
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  static void motion(double t, double& phi, double& phi_dot, double& phi_ddot) noexcept {
    struct Component {
      double amplitude_deg, hz, phase_rad;
    };
    static constexpr Component kComponents[] = {{12.0, 0.5, 0.0}, {7.0, 1.7, 1.0}, {1.0, 4.0, 2.0}};
    phi = phi_dot = phi_ddot = 0.0;
    for (const Component& k : kComponents) {
      const double a = k.amplitude_deg * kPi / 180.0, w = 2.0 * kPi * k.hz, arg = w * t + k.phase_rad;
      phi += a * std::sin(arg);
      phi_dot += a * w * std::cos(arg);
      phi_ddot -= a * w * w * std::sin(arg);
    }
  }
  double substep_s_;
  std::string name_ = "rock";
};

}  // namespace

std::unique_ptr<Scenario> make_taps(const Plant& plant, uint64_t seed) { return std::make_unique<Taps>(plant, seed); }
std::unique_ptr<Scenario> make_rock(const Plant& plant) { return std::make_unique<Rock>(plant); }

}  // namespace cubed::sim
