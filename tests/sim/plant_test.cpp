// The rigid-body plant: equilibria, the direction of falling, energy and momentum, the floor,
// the brake's momentum transfer, and RK4's fourth-order convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/plant.hpp"

namespace cubed::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void run(Plant& plant, double seconds, const PlantInputs& in = {}) {
  const auto steps = static_cast<long>(std::llround(seconds / plant.substep_s()));
  for (long i = 0; i < steps; ++i) {
    plant.step(in);
  }
}

PlantParams frictionless() {
  PlantParams p;
  p.pivot_friction_nm_s = 0;
  p.wheel_friction_nm_s = 0;
  return p;
}

TEST(Plant, UprightWithZeroInputIsAnEquilibrium) {
  Plant plant{PlantParams{}};
  plant.set_state({0.0, 0.0, 0.0});
  run(plant, 10.0);
  EXPECT_EQ(plant.state().phi, 0.0);
  EXPECT_EQ(plant.state().phi_dot, 0.0);
  EXPECT_EQ(plant.state().wheel_speed, 0.0);
}

TEST(Plant, FallsTheWayItLeansAndConservesEnergyWithoutFriction) {
  for (const double sign : {1.0, -1.0}) {
    Plant plant{frictionless()};
    plant.set_state({sign * 1.0 * kDeg, 0.0, 0.0});
    const double e0 = plant.energy(plant.state());
    while (std::abs(plant.state().phi) < 30.0 * kDeg) {
      plant.step({});
    }
    EXPECT_GT(sign * plant.state().phi_dot, 1.0) << "leaning " << sign;
    // Without friction and before the floor, the energy is conserved up to RK4's error.
    EXPECT_NEAR(plant.energy(plant.state()), e0, 1e-9 * std::abs(e0));
    // The free wheel keeps its absolute speed, so relative to the body it turns backwards.
    EXPECT_NEAR(plant.state().wheel_speed, -plant.state().phi_dot, 1e-12);
  }
}

TEST(Plant, ComesToRestOnAFaceAtFortyFiveDegrees) {
  for (const double sign : {1.0, -1.0}) {
    Plant plant{PlantParams{}};
    plant.set_state({sign * 0.5 * kDeg, 0.0, 0.0});
    run(plant, 3.0);
    EXPECT_NEAR(plant.state().phi, sign * 45.0 * kDeg, 0.1 * kDeg);
    EXPECT_NEAR(plant.state().phi_dot, 0.0, 1e-6);
    // Resting: the floor holds the full gravity torque.
    EXPECT_NEAR(plant.phi_ddot(plant.state(), {}), 0.0, 1e-6);
  }
}

TEST(Plant, MotorTorqueReactsOnTheBodyWithOppositeSign) {
  Plant plant{PlantParams{}};
  plant.set_state({0.0, 0.0, 0.0});
  PlantInputs in;
  in.motor_torque_nm = 0.1;
  EXPECT_LT(plant.phi_ddot(plant.state(), in), 0.0);  // the report's "− T_M" (docs/physics.md §5)
  run(plant, 0.01, in);
  EXPECT_GT(plant.state().wheel_speed, 0.0);
  EXPECT_LT(plant.state().phi_dot, 0.0);
  // A disabled motor gives nothing, however much is commanded.
  in.motor_enabled = false;
  EXPECT_EQ(plant.phi_ddot({0.0, 0.0, 0.0}, in), 0.0);
}

TEST(Plant, BrakeTransfersWheelMomentumToTheBodyConservingIt) {
  PlantParams p = frictionless();
  p.gravity_m_s2 = 0.0;  // only internal torques: L must be conserved exactly
  Plant plant{p};
  plant.set_state({0.0, 0.0, 200.0});
  const double l0 = plant.angular_momentum(plant.state());
  PlantInputs brake;
  brake.brake = true;
  run(plant, 0.1, brake);
  EXPECT_NEAR(plant.state().wheel_speed, 0.0, 1e-6);
  EXPECT_NEAR(plant.angular_momentum(plant.state()), l0, 1e-12);
  const double j_total = plant.body_inertia_about_pivot() + p.wheel_inertia_kg_m2;
  EXPECT_NEAR(plant.state().phi_dot, l0 / j_total, 1e-9);
}

TEST(Plant, BrakingASpinningWheelMakesTheBodyJumpOffTheFloor) {
  Plant plant{PlantParams{}};
  plant.set_state({-45.0 * kDeg, 0.0, 0.0});
  run(plant, 0.5);  // settle on the face
  const double phi_rest = plant.state().phi;
  PlantState spinning = plant.state();
  spinning.wheel_speed = 220.0;
  plant.set_state(spinning);
  const double l_before = plant.angular_momentum(plant.state());
  PlantInputs brake;
  brake.brake = true;
  // The brake stops the wheel in ~20 ms; L changes only by the external (gravity, floor)
  // impulse over that short time, so most of the wheel's momentum is now the body's.
  run(plant, 0.02, brake);
  EXPECT_LT(std::abs(plant.state().wheel_speed), 1.0);
  const double l_after = plant.angular_momentum(plant.state());
  EXPECT_GT(l_after, 0.8 * l_before);
  EXPECT_LT(l_after, l_before);  // gravity pulls back towards the face during the slip
  double phi_max = plant.state().phi;
  for (int i = 0; i < 4000; ++i) {
    plant.step(brake);
    phi_max = std::max(phi_max, plant.state().phi);
  }
  EXPECT_GT(phi_max, phi_rest + 30.0 * kDeg) << "the body must lift off the face";
}

TEST(Plant, ImpulseChangesAngularMomentumByItself) {
  Plant plant{PlantParams{}};
  plant.set_state({0.1, 0.2, 30.0});
  const double l0 = plant.angular_momentum(plant.state());
  const double wheel_abs = plant.state().phi_dot + plant.state().wheel_speed;
  plant.apply_impulse(0.01);
  EXPECT_NEAR(plant.angular_momentum(plant.state()) - l0, 0.01, 1e-15);
  EXPECT_NEAR(plant.state().phi_dot + plant.state().wheel_speed, wheel_abs, 1e-12);
}

TEST(Plant, Rk4ConvergesAtFourthOrder) {
  auto final_phi = [](double h) {
    PlantParams p;
    p.substep_s = h;
    Plant plant{p};
    plant.set_state({0.1, 0.0, 0.0});
    PlantInputs in;
    in.motor_torque_nm = 0.05;  // exercise the wheel coupling too
    run(plant, 0.16, in);       // stays clear of the floor (reaches ~40°)
    EXPECT_LT(plant.state().phi, 44.0 * kDeg);
    return plant.state().phi;
  };
  const double reference = final_phi(1e-5);
  const double e1 = std::abs(final_phi(1e-3) - reference);
  const double e2 = std::abs(final_phi(5e-4) - reference);
  const double e3 = std::abs(final_phi(2.5e-4) - reference);
  ASSERT_GT(e3, 0.0);
  // Halving h divides a fourth-order method's error by 2⁴ = 16.
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  EXPECT_GT(e2 / e3, 12.0);
  EXPECT_LT(e2 / e3, 20.0);
}

TEST(Plant, RejectsBadParametersNamingTheField) {
  PlantParams p;
  p.wheel_inertia_kg_m2 = -1.0;
  try {
    Plant plant{p};
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wheel_inertia_kg_m2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cubed::sim
