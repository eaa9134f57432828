// Scenarios end where they should: poses held, falls land on a face, balance stays up, the
// jump-up is caught.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/cube_sim.hpp"
#include "sim/scenario.hpp"

namespace cubed::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int64_t kPeriodNs = 5'000'000;

struct Trace {
  double phi_min = 1e9, phi_max = -1e9, wheel_max = 0.0;
  Truth last;
};

Trace trace(const char* spec, double seconds, uint64_t seed = 1) {
  PlantParams plant;
  const Plant scratch(plant);
  CubeSimulator sim(plant, SensorModelParams::ideal(), parse_scenario(spec, scratch, seed));
  sim.anchor(0);
  Trace r;
  for (int64_t k = 1; k * kPeriodNs <= static_cast<int64_t>(seconds * 1e9); ++k) {
    r.last = sim.truth_at(k * kPeriodNs);
    r.phi_min = std::min(r.phi_min, r.last.phi);
    r.phi_max = std::max(r.phi_max, r.last.phi);
    r.wheel_max = std::max(r.wheel_max, std::abs(r.last.wheel_speed));
  }
  return r;
}

TEST(Scenario, StaticPosesAreHeldAtTheReportsAngles) {
  for (int deg : {-45, -30, -15, 0, 15, 30, 45}) {
    const std::string spec = "static:" + std::to_string(deg);
    const Trace r = trace(spec.c_str(), 1.0);
    EXPECT_DOUBLE_EQ(r.phi_min, deg * kDeg) << spec;
    EXPECT_DOUBLE_EQ(r.phi_max, deg * kDeg) << spec;
    EXPECT_EQ(r.last.phi_dot, 0.0);
  }
}

TEST(Scenario, FallLandsOnTheFaceItLeansTowards) {
  EXPECT_NEAR(trace("fall", 3.0).last.phi, 45.0 * kDeg, 0.1 * kDeg);
  EXPECT_NEAR(trace("fall:-1", 3.0).last.phi, -45.0 * kDeg, 0.1 * kDeg);
}

TEST(Scenario, BalanceStaysNearUprightAndKeepsMoving) {
  const Trace r = trace("balance", 20.0, 5);
  EXPECT_LT(std::max(std::abs(r.phi_min), std::abs(r.phi_max)), 5.0 * kDeg);
  EXPECT_GT(r.phi_max - r.phi_min, 0.2 * kDeg) << "the taps must move it";
  EXPECT_GT(r.wheel_max, 1.0);
}

TEST(Scenario, JumpUpSpinsBrakesAndIsCaughtUpright) {
  const Trace r = trace("jumpup", 5.0);
  EXPECT_NEAR(r.phi_min, -45.0 * kDeg, 0.2 * kDeg);
  EXPECT_GT(r.wheel_max, 150.0) << "the wheel was spun up";
  EXPECT_LT(std::abs(r.last.phi), 1.0 * kDeg);
  EXPECT_LT(std::abs(r.last.phi_dot), 0.05);
  EXPECT_LT(r.phi_max, 10.0 * kDeg) << "caught, not thrown over";
}

TEST(Scenario, ExternalScenarioFollowsTheActuatorCalls) {
  PlantParams plant;
  const Plant scratch(plant);
  CubeSimulator sim(plant, SensorModelParams::ideal(), parse_scenario("external:0", scratch, 1));
  sim.anchor(0);
  sim.set_motor_torque(0.2);
  const Truth t = sim.truth_at(100 * kPeriodNs);
  EXPECT_GT(t.wheel_speed, 10.0);
  EXPECT_LT(t.phi, 0.0);  // the reaction tips the body the other way
  sim.set_motor_enabled(false);
  sim.set_brake(true);
  const Truth braked = sim.truth_at(200 * kPeriodNs);
  EXPECT_LT(std::abs(braked.wheel_speed), 0.5);
}

TEST(Scenario, BadSpecsAreRejectedByName) {
  const Plant plant{PlantParams{}};
  for (const char* bad : {"wobble", "static:abc", "static:100", "balance:3", "fall:"}) {
    try {
      parse_scenario(bad, plant, 1);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

// taps: every 1.5 s a 20 ms torque pulse whose impulse is 1–1.5 rad/s of phi_dot (what a
// finger does); the built-in law's saturated motor takes back up to 0.4 N m / J · 20 ms ≈ 0.56
// rad/s of it, and keeps the cube up between taps. The truth's phi_ddot (what the simulated
// accelerometers read) carries the pulse.
TEST(Scenario, TapsAreTwentyMillisecondTorquePulsesThatTheAccelerometersSee) {
  PlantParams plant;
  const Plant scratch(plant);
  CubeSimulator sim(plant, SensorModelParams::ideal(), parse_scenario("taps", scratch, 3));
  sim.anchor(0);
  constexpr int64_t kStepNs = 1'000'000;  // 1 ms, finer than the loop, to see the pulse
  int taps = 0;
  for (int tap = 1; tap <= 5; ++tap) {
    const int64_t start = static_cast<int64_t>(tap * 1.5e9);
    const Truth before = sim.truth_at(start);
    double peak_phi_ddot = 0;
    for (int64_t t = start + kStepNs; t <= start + 20 * kStepNs; t += kStepNs) {
      peak_phi_ddot = std::max(peak_phi_ddot, std::fabs(sim.truth_at(t).phi_ddot));
    }
    const Truth after = sim.truth_at(start + 21 * kStepNs);
    // The law's own torque changes phi_dot by well under 0.1 rad/s in 21 ms.
    const double step = std::fabs(after.phi_dot - before.phi_dot);
    EXPECT_GT(step, 1.0 - 0.6) << "tap " << tap;
    EXPECT_LT(step, 1.6) << "tap " << tap;
    // The half-sine's peak, π/2 · (1…1.5 rad/s) / 20 ms = 79…118 rad/s², less the motor's 28.
    EXPECT_GT(peak_phi_ddot, 50.0) << "tap " << tap;
    EXPECT_LT(peak_phi_ddot, 150.0) << "tap " << tap;
    EXPECT_LT(std::fabs(after.phi), 10 * kDeg) << "tap " << tap;
    ++taps;
  }
  EXPECT_EQ(taps, 5);
}

// rock: the hand's motion is consistent (phi_dot is the slope of phi, phi_ddot that of phi_dot)
// and spans about ±20°.
TEST(Scenario, RockIsAConsistentHandMotionOfAboutTwentyDegrees) {
  PlantParams plant;
  const Plant scratch(plant);
  CubeSimulator sim(plant, SensorModelParams::ideal(), parse_scenario("rock", scratch, 1));
  sim.anchor(0);
  double phi_max = 0, phi_dot_max = 0;
  Truth prev = sim.truth_at(kPeriodNs);
  for (int64_t k = 2; k * kPeriodNs <= 10'000'000'000; ++k) {
    const Truth now = sim.truth_at(k * kPeriodNs);
    const double dt = 5e-3;
    EXPECT_NEAR((now.phi - prev.phi) / dt, 0.5 * (now.phi_dot + prev.phi_dot), 0.01) << "k " << k;
    EXPECT_NEAR((now.phi_dot - prev.phi_dot) / dt, 0.5 * (now.phi_ddot + prev.phi_ddot), 0.5) << "k " << k;
    phi_max = std::max(phi_max, std::fabs(now.phi));
    phi_dot_max = std::max(phi_dot_max, std::fabs(now.phi_dot));
    prev = now;
  }
  EXPECT_GT(phi_max, 17 * kDeg);
  EXPECT_LT(phi_max, 21 * kDeg);
  EXPECT_GT(phi_dot_max, 2.0);
}

}  // namespace
}  // namespace cubed::sim
