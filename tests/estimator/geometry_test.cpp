// The two-accelerometer equations against cases worked by hand (numbers in the comments).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "estimator/two_accel_geometry.hpp"

namespace cubed::estimator {
namespace {

namespace geo = geometry;
constexpr double g = 9.80665;
constexpr double r1 = 0.05, r2 = 0.12;
constexpr double mu = r1 / r2;  // 5/12 = 0.41667, (1 − mu)·g = 5.72055 m/s²
constexpr double deg = std::numbers::pi / 180.0;

TEST(Geometry, UprightAtRest) {
  // f = (0, g, 0) at both radii → G = (0, (7/12)·g, 0) = (0, 5.72055, 0).
  const Vec3 G = geo::gravity_difference({0, g, 0}, {0, g, 0}, mu);
  EXPECT_NEAR(G[1], 5.7205458, 1e-6);
  EXPECT_DOUBLE_EQ(geo::phi_from_g(G, mu), 0.0);
  EXPECT_DOUBLE_EQ(geo::theta_from_g(G, mu), 0.0);
  EXPECT_NEAR(geo::gravity_ratio(G, mu, g), 1.0, 1e-12);
}

TEST(Geometry, StaticThirtyDegrees) {
  // phi = 30°: f = (−g·sin30°, g·cos30°, 0) = (−4.903325, 8.492808, 0) at any radius.
  const Vec3 f{-4.903325, 8.492808, 0};
  const Vec3 G = geo::gravity_difference(f, f, mu);
  EXPECT_NEAR(G[0], -4.903325 * 7.0 / 12.0, 1e-9);  // −2.860273
  EXPECT_NEAR(geo::phi_from_g(G, mu), 30.0 * deg, 1e-6);
  EXPECT_NEAR(geo::gravity_ratio(G, mu, g), 1.0, 1e-6);
}

TEST(Geometry, FullQuadrantNearAndPastNinetyDegrees) {
  // phi = 90°: f = (−g, 0, 0);
  // phi = 100°: f = (−g·sin100°, g·cos100°) = (−9.657665, −1.702907).
  const Vec3 G90 = geo::gravity_difference({-g, 0, 0}, {-g, 0, 0}, mu);
  EXPECT_NEAR(geo::phi_from_g(G90, mu), 90.0 * deg, 1e-12);
  const Vec3 f100{-9.657665, -1.702907, 0};
  const Vec3 G100 = geo::gravity_difference(f100, f100, mu);
  EXPECT_NEAR(geo::phi_from_g(G100, mu), 100.0 * deg, 1e-5);
  // The report's ratio form −atan(G_x/G_y) (docs/physics.md §3) folds 100° onto −80°.
  EXPECT_NEAR(-std::atan(G100[0] / G100[1]), -80.0 * deg, 1e-5);
  // And −90°: f = (g, 0, 0).
  EXPECT_NEAR(geo::phi_from_g(geo::gravity_difference({g, 0, 0}, {g, 0, 0}, mu), mu), -90.0 * deg,
              1e-12);
}

TEST(Geometry, SensorOneFartherOutMuAboveOne) {
  // Swap the radii: mu = 0.12/0.05 = 2.4, G = (1 − 2.4)·g·(...) points the other way.
  // phi = 30°, static: f as in StaticThirtyDegrees → G = −1.4·f = (6.864655, −11.889931, 0).
  const double mu_big = 2.4;
  const Vec3 f{-4.903325, 8.492808, 0};
  const Vec3 G = geo::gravity_difference(f, f, mu_big);
  EXPECT_NEAR(G[1], -11.889931, 1e-5);
  EXPECT_NEAR(geo::phi_from_g(G, mu_big), 30.0 * deg, 1e-6);
  // Without the sign s the angle would be off by 180°: atan2(−G_x, G_y) = −150°.
  EXPECT_NEAR(std::atan2(-G[0], G[1]), -150.0 * deg, 1e-6);
  EXPECT_NEAR(geo::gravity_ratio(G, mu_big, g), 1.0, 1e-6);
  EXPECT_NEAR(geo::phi_ddot_tangential(1.0, 0.3, 0.12, 0.05), 0.7 / 0.07, 1e-12);
}

TEST(Geometry, ThetaFromAllThreeAxes) {
  // phi = 10°, theta = 2°: f = (−g·sin10°·cos2°, g·cos10°·cos2°, g·sin2°)
  //                          = (−1.701870, 9.651782, 0.342247).
  const Vec3 f{-1.7018695, 9.6517818, 0.3422471};
  const Vec3 G = geo::gravity_difference(f, f, mu);
  EXPECT_NEAR(geo::theta_from_g(G, mu), 2.0 * deg, 1e-6);
  EXPECT_NEAR(geo::phi_from_g(G, mu), 10.0 * deg, 1e-6);
  // theta tilts G out of the xy plane: |G| stays (1 − mu)·g.
  EXPECT_NEAR(geo::gravity_ratio(G, mu, g), 1.0, 1e-6);
  // Negative theta and mu > 1: G = −1.4·f with f_z = −0.342247 → theta = −2°.
  const Vec3 fn{-1.7018695, 9.6517818, -0.3422471};
  EXPECT_NEAR(geo::theta_from_g(geo::gravity_difference(fn, fn, 2.4), 2.4), -2.0 * deg, 1e-6);
}

TEST(Geometry, DynamicTermsCancel) {
  // phi = 5°, phi_dot = 8 rad/s, phi_ddot = 150 rad/s²:
  //   sensor 1 (r = 0.05): f = (7.5 − 0.854706, 9.769331 − 3.2, 0)   = (6.645294, 6.569333, 0)
  //   sensor 2 (r = 0.12): f = (18.0 − 0.854706, 9.769331 − 7.68, 0) = (17.145294, 2.089333, 0)
  // Each sensor alone would read phi as −atan(f_x/f_y) ≈ −45° and −83°; G cancels the motion.
  const Vec3 f1{6.6452941, 6.5693327, 0}, f2{17.1452941, 2.0893327, 0};
  const Vec3 G = geo::gravity_difference(f1, f2, mu);
  EXPECT_NEAR(geo::phi_from_g(G, mu), 5.0 * deg, 1e-6);
  EXPECT_NEAR(geo::gravity_ratio(G, mu, g), 1.0, 1e-6);
  // f1_x − f2_x = (r1 − r2)·phi_ddot = −0.07·150 = −10.5.
  EXPECT_NEAR(geo::phi_ddot_tangential(f1[0], f2[0], r1, r2), 150.0, 1e-5);
}

TEST(Geometry, PlausibilityBounds) {
  EXPECT_TRUE(geo::gravity_plausible(1.0, 0.1));
  EXPECT_TRUE(geo::gravity_plausible(1.09, 0.1));
  EXPECT_FALSE(geo::gravity_plausible(1.11, 0.1));
  EXPECT_FALSE(geo::gravity_plausible(0.85, 0.1));
  EXPECT_FALSE(geo::gravity_plausible(std::nan(""), 0.1));
}

}  // namespace
}  // namespace cubed::estimator
