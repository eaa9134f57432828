// The face scenarios (face:z-up, face:z-down): the cube lying still on a large face reads the
// cube-frame specific force (0, 0, ±g) through each chip's mounting and errors, the gyros read
// their rest offsets, and the truth keeps the plant's print tilt for the calibration to find.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/cube_sim.hpp"
#include "sim/scenario.hpp"
#include "sim/sensor_model.hpp"

namespace cubed::sim {
namespace {

using lsm9ds0::Die;
constexpr double kG = 9.80665;
constexpr int64_t kPeriodNs = 5'000'000;

TEST(FacePose, SensorModelReadsGravityAlongTheGivenUpDirection) {
  const SensorModel up(SensorModelParams::ideal(), kG, 1.5 * std::numbers::pi / 180.0,
                       std::array<double, 3>{0.0, 0.0, 1.0});
  // Whatever the kinematics say, lying on the face only gravity is seen: (0, 0, +g) at both radii.
  for (unsigned s : {0u, 1u}) {
    const auto f = up.specific_force(s, {0.3, 2.0, 10.0});
    EXPECT_EQ(f[0], 0.0);
    EXPECT_EQ(f[1], 0.0);
    EXPECT_EQ(f[2], kG);
  }
  // 1000 mg / 0.061 mg/LSB = 16393.4; the report's mounting keeps z (sign +1, docs/physics.md §1).
  EXPECT_EQ(up.convert(0, Die::accel, {}, 1), (std::array<int16_t, 3>{0, 0, 16393}));
}

// Means over 2 s of the simulator's registers, LSB.
struct Means {
  std::array<std::array<double, 3>, 2> accel{}, gyro{};
  Truth last;
};

Means run(const char* spec, const SensorModelParams& sensors) {
  const PlantParams plant;
  const Plant scratch(plant);
  CubeSimulator sim(plant, sensors, parse_scenario(spec, scratch, 1));
  sim.anchor(0);
  Means m;
  constexpr int kEdges = 400;
  for (int k = 1; k <= kEdges; ++k) {
    const int64_t t = k * kPeriodNs;
    for (unsigned s = 0; s < 2; ++s) {
      const lsm9ds0::DieReading a = sim.latest(s, Die::accel, t, 200.0);
      const lsm9ds0::DieReading g = sim.latest(s, Die::gyro, t, 190.0);
      for (unsigned i = 0; i < 3; ++i) {
        m.accel[s][i] += a.xyz[i] / double{kEdges};
        m.gyro[s][i] += g.xyz[i] / double{kEdges};
      }
    }
    m.last = sim.truth_at(t);
  }
  return m;
}

TEST(FacePose, ChipsReadPlusAndMinusGOnZThroughTheirMountingAndErrors) {
  SensorModelParams p = SensorModelParams::ideal();
  p.chips[0].axis_sign = {-1, -1, 1};
  p.chips[0].accel_offset_mg = {10.0, -5.0, 20.0};
  p.chips[0].accel_gain_error = {0.0, 0.0, 0.02};
  p.chips[1].axis_sign = {-1, 1, -1};
  p.chips[1].accel_offset_mg = {0.0, 0.0, -20.0};
  p.chips[1].gyro_zero_rate_dps = {0.0, 0.0, 0.5};
  const double lsb = 0.061;
  for (const double up : {1.0, -1.0}) {
    const char* spec = up > 0 ? "face:z-up" : "face:z-down";
    SCOPED_TRACE(spec);
    const Means m = run(spec, p);
    // chip = sign·(f·(1 + gain) + offset): chip 1 z = +(±1000·1.02 + 20) mg, chip 2 z = −(±1000 − 20) mg.
    EXPECT_NEAR(m.accel[0][2], (up * 1000.0 * 1.02 + 20.0) / lsb, 0.5);
    EXPECT_NEAR(m.accel[1][2], -(up * 1000.0 - 20.0) / lsb, 0.5);
    // x and y see only their offsets: no gravity in the plane.
    EXPECT_NEAR(m.accel[0][0], -10.0 / lsb, 0.5);
    EXPECT_NEAR(m.accel[0][1], 5.0 / lsb, 0.5);
    EXPECT_NEAR(m.accel[1][0], 0.0, 0.5);
    EXPECT_NEAR(m.accel[1][1], 0.0, 0.5);
    // At rest: the gyros read their zero-rate offsets only (0.5 dps / 8.75 mdps, chip 2 z sign −1).
    EXPECT_NEAR(m.gyro[0][2], 0.0, 0.5);
    EXPECT_NEAR(m.gyro[1][2], -0.5 / 8.75e-3, 0.5);
    // The truth: held, and the plant's Θ, which the calibration must find.
    EXPECT_EQ(m.last.phi, 0.0);
    EXPECT_EQ(m.last.phi_dot, 0.0);
    EXPECT_DOUBLE_EQ(m.last.theta, PlantParams{}.theta_deg * std::numbers::pi / 180.0);
  }
}

TEST(FacePose, OtherScenariosKeepTheInPlaneModel) {
  const PlantParams plant;
  const Plant scratch(plant);
  EXPECT_FALSE(parse_scenario("static:0", scratch, 1)->cube_frame_up().has_value());
  const auto up = parse_scenario("face:z-up", scratch, 1)->cube_frame_up();
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ((*up)[2], 1.0);
  EXPECT_EQ((*parse_scenario("face:z-down", scratch, 1)->cube_frame_up())[2], -1.0);
}

TEST(FacePose, BadFaceSpecsAreRejectedByName) {
  const Plant plant{PlantParams{}};
  for (const char* bad : {"face", "face:", "face:x-up", "face:z-up:1"}) {
    try {
      parse_scenario(bad, plant, 1);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("face:z-up"), std::string::npos) << e.what();
    }
  }
  EXPECT_NE(std::string(scenario_help()).find("face:z-up"), std::string::npos);
}

}  // namespace
}  // namespace cubed::sim
