#include "sim/scenario.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "sim/balance_law.hpp"
#include "sim/counter_random.hpp"
#include "sim/face_pose.hpp"
#include "sim/motion_scenarios.hpp"

namespace cubed::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

class StaticPose final : public Scenario {
 public:
  StaticPose(std::string name, double phi) : name_(std::move(name)), phi_(phi) {}
  PlantState initial_state() const noexcept override { return {phi_, 0.0, 0.0}; }
  ScenarioCommand command(double, const PlantState&, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_enabled = false;
    c.inputs.held = true;
    c.inputs.held_phi = phi_;
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  std::string name_;
  double phi_;
};

class Fall final : public Scenario {
 public:
  Fall(std::string name, double phi0) : name_(std::move(name)), phi0_(phi0) {}
  PlantState initial_state() const noexcept override { return {phi0_, 0.0, 0.0}; }
  ScenarioCommand command(double, const PlantState&, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_enabled = false;
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  std::string name_;
  double phi0_;
};

class External final : public Scenario {
 public:
  External(std::string name, double phi0) : name_(std::move(name)), phi0_(phi0) {}
  PlantState initial_state() const noexcept override { return {phi0_, 0.0, 0.0}; }
  ScenarioCommand command(double, const PlantState&, const PlantInputs& external) noexcept override {
    return {external, 0.0};
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  std::string name_;
  double phi0_;
};

class Balance final : public Scenario {
 public:
  Balance(const Plant& plant, uint64_t seed) : law_(plant), seed_(seed), name_("balance") {}
  PlantState initial_state() const noexcept override { return {2.0 * kDegToRad, 0.0, 0.0}; }
  ScenarioCommand command(double t_s, const PlantState& s, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_torque_nm = law_.torque_nm(s);
    // One tap per interval, at the first sub-step past each multiple of it.
    const auto tap = static_cast<uint64_t>(std::floor(t_s / kTapInterval_s));
    if (tap > taps_done_) {
      taps_done_ = tap;
      c.impulse_nms = kTapSigma_nms * standard_normal(seed_, 0x7A9, tap);
    }
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  static constexpr double kTapInterval_s = 1.5;
  static constexpr double kTapSigma_nms = 0.01;  // ≈ 0.7 rad/s on Θ_K + m_w l² = 0.014 kg m²
  BalanceLaw law_;
  uint64_t seed_;
  uint64_t taps_done_ = 0;
  std::string name_;
};

// Jump-up (Gajamohan et al. 2012, §III): spin up, brake, catch.
class JumpUp final : public Scenario {
 public:
  explicit JumpUp(const Plant& plant) : law_(plant), name_("jumpup") {
    // Wheel speed whose momentum, handed to the whole cube (L conserved by the brake), lifts
    // the centre of mass from the face to upright: L²/(2·J_total) = a·(1 − cos φ_floor).
    const PlantParams& p = plant.params();
    const double j_total = plant.body_inertia_about_pivot() + p.wheel_inertia_kg_m2;
    const double rise_j = plant.gravity_torque_gain() * (1.0 - std::cos(p.floor_angle_deg * kDegToRad));
    floor_phi_ = -p.floor_angle_deg * kDegToRad;
    // The margin covers the gravity impulse while the brake slips (~15 ms) and friction; with
    // the default plant, margins 1.08–1.12 all end caught upright (measured with cube-sim).
    target_wheel_speed_ = kSpeedMargin * std::sqrt(2.0 * j_total * rise_j) / p.wheel_inertia_kg_m2;
  }
  PlantState initial_state() const noexcept override { return {floor_phi_, 0.0, 0.0}; }
  ScenarioCommand command(double t_s, const PlantState& s, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    switch (phase_) {
      case Phase::spin_up:
        // Proportional speed loop; the motor saturates for most of the spin-up.
        c.inputs.motor_torque_nm = kSpeedGain_nm_s * (target_wheel_speed_ - s.wheel_speed);
        if (t_s >= kSettle_s && std::abs(s.wheel_speed - target_wheel_speed_) < 0.005 * target_wheel_speed_) {
          phase_ = Phase::braking;
        }
        break;
      case Phase::braking:
        c.inputs.motor_enabled = false;
        c.inputs.brake = true;
        if (std::abs(s.phi) < kCatch_rad) {
          phase_ = Phase::balancing;
        }
        break;
      case Phase::balancing:
        c.inputs.motor_torque_nm = law_.torque_nm(s);
        break;
    }
    return c;
  }
  const std::string& name() const noexcept override { return name_; }

 private:
  enum class Phase { spin_up, braking, balancing };
  static constexpr double kSpeedMargin = 1.10;
  static constexpr double kSpeedGain_nm_s = 0.05;
  static constexpr double kSettle_s = 0.5;                               // rest on the face first
  static constexpr double kCatch_rad = 8.0 * std::numbers::pi / 180.0;  // hand over to the law
  // (at 8° the cube still rises at ~1.6 rad/s: the law's φ̇ term brakes it)
  BalanceLaw law_;
  std::string name_;
  double floor_phi_ = 0.0;
  double target_wheel_speed_ = 0.0;
  Phase phase_ = Phase::spin_up;
};

// "NAME" or "NAME:NUMBER" → the number in degrees, or fallback when absent.
double angle_argument(std::string_view spec, std::string_view arg, bool has_arg, double fallback_deg) {
  if (!has_arg) {
    return fallback_deg;
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), value);
  if (ec != std::errc{} || end != arg.data() + arg.size() || !std::isfinite(value) || std::abs(value) > 90.0) {
    throw std::invalid_argument("scenario '" + std::string(spec) + "': expected an angle in degrees in [-90, 90] after ':', got '" +
                                std::string(arg) + "'");
  }
  return value;
}

}  // namespace

const char* scenario_help() noexcept {
  return "static:DEG    held still at DEG degrees (default 0), motor off\n"
         "balance      near upright, stabilised by the built-in law, tapped every 1.5 s\n"
         "fall:DEG     released at DEG degrees (default 0.5) with no input, falls onto a face\n"
         "jumpup       from the face at -45 deg: wheel spin-up, brake, caught upright\n"
         "taps         balancing, tapped every 1.5 s (20 ms pulses, 1-1.5 rad/s)\n"
         "rock         rocked by hand about upright, up to +-20 deg at 0.5-4 Hz\n"
         "external:DEG at rest at DEG degrees (default -45), inputs from the actuator calls\n"
         "face:z-up    lying still on a large face, z up (face:z-down: turned over); calibrates z\n";
}

std::unique_ptr<Scenario> parse_scenario(std::string_view spec, const Plant& plant, uint64_t seed) {
  const std::size_t colon = spec.find(':');
  const std::string_view name = spec.substr(0, colon);
  const std::string_view arg = colon == std::string_view::npos ? std::string_view{} : spec.substr(colon + 1);
  const bool has_arg = colon != std::string_view::npos;
  auto no_argument = [&] {
    if (has_arg) {
      throw std::invalid_argument("scenario '" + std::string(spec) + "': '" + std::string(name) + "' takes no argument");
    }
  };
  if (name == "static") {
    return std::make_unique<StaticPose>(std::string(spec), angle_argument(spec, arg, has_arg, 0.0) * kDegToRad);
  }
  if (name == "fall") {
    return std::make_unique<Fall>(std::string(spec), angle_argument(spec, arg, has_arg, 0.5) * kDegToRad);
  }
  if (name == "external") {
    return std::make_unique<External>(std::string(spec), angle_argument(spec, arg, has_arg, -45.0) * kDegToRad);
  }
  if (name == "balance") {
    no_argument();
    return std::make_unique<Balance>(plant, seed);
  }
  if (name == "jumpup") {
    no_argument();
    return std::make_unique<JumpUp>(plant);
  }
  if (name == "taps") {
    no_argument();
    return make_taps(plant, seed);
  }
  if (name == "rock") {
    no_argument();
    return make_rock(plant);
  }
  if (name == "face") {
    return make_face_pose(spec, arg, has_arg);
  }
  throw std::invalid_argument("unknown scenario '" + std::string(spec) +
                              "': expected static[:DEG], balance, taps, rock, fall[:DEG], jumpup, external[:DEG] or "
                              "face:z-up|z-down");
}

}  // namespace cubed::sim
