// The sensor model against hand-computed register values, and its error and noise terms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/sensor_model.hpp"

namespace cubed::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kG = 9.80665;
constexpr double kTheta = 1.5 * kDeg;
using lsm9ds0::Die;

SensorModel ideal_model() { return SensorModel(SensorModelParams::ideal(), kG, kTheta); }

TEST(SensorModel, IdealAtRestReproducesTheFormulasExactly) {
  const SensorModel m = ideal_model();
  // φ = 30°, Θ = 1.5°, at rest. By hand: f_x = −g·sin30°·cos1.5° = −499.829 mg, f_y =
  // g·cos30°·cos1.5° = 865.728 mg, f_z = g·sin1.5° = 26.177 mg; the commissioning report's
  // chips invert x and y (docs/physics.md §1); at 0.061 mg/LSB: x = +8193.91 → 8194,
  // y = −14192.27 → −14192, z = 429.13 → 429.
  for (unsigned sensor : {0u, 1u}) {
    const auto a = m.convert(sensor, Die::accel, {30.0 * kDeg, 0.0, 0.0}, 1);
    EXPECT_EQ(a[0], 8194);
    EXPECT_EQ(a[1], -14192);
    EXPECT_EQ(a[2], 429);
    const auto g = m.convert(sensor, Die::gyro, {30.0 * kDeg, 0.0, 0.0}, 1);
    EXPECT_EQ(g[0], 0);
    EXPECT_EQ(g[1], 0);
    EXPECT_EQ(g[2], 0);
  }
  // On the face at −45°: both in-plane axes read −11587.94 → −11588.
  const auto a = m.convert(0, Die::accel, {-45.0 * kDeg, 0.0, 0.0}, 1);
  EXPECT_EQ(a[0], -11588);
  EXPECT_EQ(a[1], -11588);
}

TEST(SensorModel, IdealInMotionAddsTheRadiusTerms) {
  const SensorModel m = ideal_model();
  // φ = 10°, φ̇ = 2 rad/s, φ̈ = 10 rad/s²: r1 = 0.05 adds r·φ̈ = 0.5 m/s² to f_x and removes
  // r·φ̇² = 0.2 m/s² from f_y: x = 2009.88 → 2010, y = −15804.52 → −15805; r2 = 0.12:
  // x = 839.72 → 840, y = −15336.46 → −15336.
  const Kinematics k{10.0 * kDeg, 2.0, 10.0};
  const auto a1 = m.convert(0, Die::accel, k, 1);
  const auto a2 = m.convert(1, Die::accel, k, 1);
  EXPECT_EQ(a1[0], 2010);
  EXPECT_EQ(a1[1], -15805);
  EXPECT_EQ(a2[0], 840);
  EXPECT_EQ(a2[1], -15336);
  // Gyro: ω_z = −φ̇ = −114.592 dps → −13096.18 LSB at 8.75 mdps/LSB (z is not inverted).
  const auto g = m.convert(0, Die::gyro, k, 1);
  EXPECT_EQ(g[2], -13096);
}

TEST(SensorModel, TwoSensorDifferenceCancelsAllDynamicTerms) {
  // docs/physics.md §3: s1 − μ·s2 = (1 − μ)·g·(−sin φ cos Θ, cos φ cos Θ, sin Θ) in this frame, and
  // f_x1 − f_x2 = (r1 − r2)·φ̈, whatever the motion.
  const SensorModel m = ideal_model();
  const double r1 = m.params().chips[0].radius_m;
  const double r2 = m.params().chips[1].radius_m;
  const double mu = r1 / r2;
  for (const Kinematics k : {Kinematics{0.3, -2.0, 15.0}, Kinematics{-0.7, 4.0, -40.0}}) {
    const auto s1 = m.specific_force(0, k);
    const auto s2 = m.specific_force(1, k);
    EXPECT_NEAR(s1[0] - mu * s2[0], -(1 - mu) * kG * std::sin(k.phi) * std::cos(kTheta), 1e-12);
    EXPECT_NEAR(s1[1] - mu * s2[1], (1 - mu) * kG * std::cos(k.phi) * std::cos(kTheta), 1e-12);
    EXPECT_NEAR(s1[2] - mu * s2[2], (1 - mu) * kG * std::sin(kTheta), 1e-12);
    EXPECT_NEAR(s1[0] - s2[0], (r1 - r2) * k.phi_ddot, 1e-12);
  }
}

TEST(SensorModel, GyroSignIsRightHanded) {
  const SensorModel m = ideal_model();
  EXPECT_LT(m.angular_rate({0.0, 1.0, 0.0})[2], 0.0);
  EXPECT_LT(m.convert(1, Die::gyro, {0.0, 0.5, 0.0}, 1)[2], 0);  // φ̇ > 0 → ω_z < 0
  EXPECT_GT(m.convert(1, Die::gyro, {0.0, -0.5, 0.0}, 1)[2], 0);
}

TEST(SensorModel, ReportsChipsReadXAndYInverted) {
  SensorModelParams upright = SensorModelParams::ideal();
  for (ChipModelParams& chip : upright.chips) {
    chip.axis_sign = {1, 1, 1};
  }
  const SensorModel straight(upright, kG, kTheta);
  const SensorModel report = ideal_model();  // the commissioning report's mounting
  const Kinematics k{20.0 * kDeg, 1.0, 3.0};
  for (Die die : {Die::accel, Die::gyro}) {
    const auto s = straight.convert(0, die, k, 1);
    const auto i = report.convert(0, die, k, 1);
    EXPECT_EQ(i[0], -s[0]);
    EXPECT_EQ(i[1], -s[1]);
    EXPECT_EQ(i[2], s[2]);
  }
  // Upright, the unflipped chip's y reads +1 g·cos Θ.
  EXPECT_EQ(straight.convert(0, Die::accel, {0.0, 0.0, 0.0}, 1)[1], 16388);  // 999.657 mg / 0.061 = 16387.8
}

TEST(SensorModel, QuantisesAndSaturatesAtTheInt16Limits) {
  EXPECT_EQ(SensorModel::quantize(32766.4), 32766);
  EXPECT_EQ(SensorModel::quantize(32766.6), 32767);
  EXPECT_EQ(SensorModel::quantize(1e9), 32767);
  EXPECT_EQ(SensorModel::quantize(-32767.6), -32768);
  EXPECT_EQ(SensorModel::quantize(-1e9), -32768);
  EXPECT_EQ(SensorModel::quantize(-0.4), 0);
  EXPECT_EQ(SensorModel::quantize(2.5), 3);  // round half away from zero
  const SensorModel m = ideal_model();
  // 1000 rad/s² at r2 = 0.12 m is 12 g tangential: past ±2 g full scale.
  EXPECT_EQ(m.convert(1, Die::accel, {0.0, 0.0, 1000.0}, 1)[0], -32768);
  EXPECT_EQ(m.convert(1, Die::accel, {0.0, 0.0, -1000.0}, 1)[0], 32767);
  // 10 rad/s = 573 dps: past ±245 dps.
  EXPECT_EQ(m.convert(0, Die::gyro, {0.0, 10.0, 0.0}, 1)[2], -32768);
}

TEST(SensorModel, OffsetsGainErrorsAndNoiseHaveTheConfiguredSize) {
  SensorModelParams p = SensorModelParams::ideal();
  p.chips[0].accel_offset_mg = {30.0, 0.0, 0.0};
  p.chips[0].accel_gain_error = {0.0, 0.05, 0.0};
  p.chips[0].gyro_zero_rate_dps = {0.0, 0.0, 0.48};
  p.accel_noise_mg_rms = 2.0;
  p.gyro_noise_dps_rms = 0.2;
  const SensorModel m(p, kG, 0.0);
  const int n = 20000;
  double sum_x = 0, sum_xx = 0, sum_y = 0, sum_gz = 0, sum_gzz = 0;
  for (int i = 0; i < n; ++i) {
    const auto a = m.convert(0, Die::accel, {0.0, 0.0, 0.0}, static_cast<uint64_t>(i));
    const auto g = m.convert(0, Die::gyro, {0.0, 0.0, 0.0}, static_cast<uint64_t>(i));
    sum_x += a[0];
    sum_xx += double(a[0]) * a[0];
    sum_y += a[1];
    sum_gz += g[2];
    sum_gzz += double(g[2]) * g[2];
  }
  const double mean_x = sum_x / n;
  const double sd_x = std::sqrt(sum_xx / n - mean_x * mean_x);
  // x: −(30 mg)/0.061 = −491.8 LSB, noise 2 mg = 32.8 LSB.
  EXPECT_NEAR(mean_x, -491.8, 1.5);
  EXPECT_NEAR(sd_x, 32.8, 1.5);
  // y: −1.05·1000 mg/0.061 = −17213.1 LSB.
  EXPECT_NEAR(sum_y / n, -17213.1, 1.5);
  // Gyro z: the report's raw 55 (0.48 dps, docs/physics.md §7), noise 0.2 dps = 22.9 LSB.
  const double mean_gz = sum_gz / n;
  EXPECT_NEAR(mean_gz, 54.86, 0.8);
  EXPECT_NEAR(std::sqrt(sum_gzz / n - mean_gz * mean_gz), 22.9, 1.0);
}

TEST(SensorModel, SameSeedSameOutputOtherSeedOther) {
  SensorModelParams p;
  p.seed = 42;
  const SensorModel a(p, kG, kTheta);
  const SensorModel b(p, kG, kTheta);
  p.seed = 43;
  const SensorModel c(p, kG, kTheta);
  int differing = 0;
  for (uint64_t i = 0; i < 100; ++i) {
    const Kinematics k{0.1, 0.2, 0.3};
    EXPECT_EQ(a.convert(1, Die::accel, k, i), b.convert(1, Die::accel, k, i));
    EXPECT_EQ(a.convert(0, Die::gyro, k, i), b.convert(0, Die::gyro, k, i));
    differing += a.convert(1, Die::accel, k, i) != c.convert(1, Die::accel, k, i);
  }
  EXPECT_GT(differing, 90);
}

TEST(SensorModel, RejectsBadParametersNamingTheKey) {
  SensorModelParams p;
  p.chips[1].radius_m = 0.01;  // r2 < r1
  EXPECT_THROW(SensorModel(p, kG, kTheta), std::invalid_argument);
  p = SensorModelParams{};
  p.chips[0].axis_sign[1] = 0;
  try {
    SensorModel m(p, kG, kTheta);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.chip1.axis_sign[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cubed::sim
