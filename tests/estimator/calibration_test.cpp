// Calibration: the per-axis map, its checks, and the commissioning report's inverted chips
// (docs/physics.md §1) undone by it.
#include <gtest/gtest.h>

#include <stdexcept>

#include "estimator/calibration.hpp"
#include "estimator/estimator.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

TEST(Calibration, IdentityByDefault) {
  const Calibration c;
  const Vec3 chip{1.5, -2.25, 9.0};
  EXPECT_EQ(estimator::apply(c.sensor[0].accel, chip), chip);
  EXPECT_EQ(estimator::apply(c.sensor[1].gyro, chip), chip);
  EXPECT_TRUE(check(c).empty());
}

TEST(Calibration, AppliesSignScaleOffsetPerAxis) {
  TriadCalibration t;
  t.axis[0] = {-1.0, 1.02, 0.1};
  t.axis[1] = {-1.0, 0.98, -0.2};
  t.axis[2] = {1.0, 1.0, 0.05};
  // x: −1·1.02·2 + 0.1 = −1.94; y: −1·0.98·(−9.8) − 0.2 = 9.404; z: 0.3 + 0.05 = 0.35
  const Vec3 cube = estimator::apply(t, {2.0, -9.8, 0.3});
  EXPECT_DOUBLE_EQ(cube[0], -1.94);
  EXPECT_DOUBLE_EQ(cube[1], 9.404);
  EXPECT_DOUBLE_EQ(cube[2], 0.35);
}

TEST(Calibration, CheckNamesTheBadField) {
  Calibration c;
  c.sensor[1].gyro.axis[2].sign = 0.5;
  EXPECT_EQ(check(c), "sensor[1].gyro.axis[2].sign: expected +1 or -1, got 0.500000");
  c = Calibration{};
  c.sensor[0].accel.axis[1].scale = 0.0;
  EXPECT_NE(check(c).find("sensor[0].accel.axis[1].scale"), std::string::npos);
  c = Calibration{};
  c.sensor[0].accel.axis[0].offset = std::nan("");
  EXPECT_NE(check(c).find("sensor[0].accel.axis[0].offset"), std::string::npos);
  EXPECT_THROW(Estimator(Params{}, c), std::invalid_argument);
}

TEST(Calibration, EstimatorRejectsBadParamsByKey) {
  Params p;
  p.r2_m = p.r1_m;
  try {
    Estimator e(p, Calibration{});
    FAIL() << "accepted r1_m == r2_m";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("geometry.r1_m"), std::string::npos) << e.what();
  }
  p = Params{};
  p.gravity_tolerance = -1;
  EXPECT_THROW(Estimator(p, Calibration{}), std::invalid_argument);
}

// The report's chips read x and y inverted (a 180° turn about z): with sign −1 on x and y the
// estimator reads phi right; without it the same chips read phi 180° off.
TEST(Calibration, UndoesTheReportsInvertedChips) {
  const Params p;
  Calibration inverted;
  for (auto& sensor : inverted.sensor) {
    for (int axis : {0, 1}) {
      sensor.accel.axis[axis].sign = -1;
      sensor.gyro.axis[axis].sign = -1;
    }
  }
  test::SyntheticImus chips(p, {}, {-1, -1, 1});
  Estimator calibrated(p, inverted), uncalibrated(p, Calibration{});
  const test::Motion m{12 * test::deg, 0.0, 0.0, 0.0};
  Output a, b;
  for (int k = 0; k < 50; ++k) {
    const Input in = chips.read(m, k * test::period_ns);
    a = calibrated.update(in);
    b = uncalibrated.update(in);
  }
  EXPECT_TRUE(a.status & status::valid);
  EXPECT_NEAR(a.phi, 12 * test::deg, 1e-6);
  EXPECT_NEAR(std::fabs(std::remainder(b.phi_acc - 12 * test::deg, 2 * std::numbers::pi)),
              std::numbers::pi, 1e-6);
}

}  // namespace
}  // namespace cubed::estimator
