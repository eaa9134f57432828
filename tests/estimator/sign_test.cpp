// The signs from physics, not from the commissioning report (docs/physics.md §2, §4): a rigid
// body built from rotation matrices (axes in the world, gravity pointing down, finite
// differences for acceleration and for Ω = Rᵀ·dR/dt) shows that phi_dot > 0 reads omega_z < 0
// and that tilting toward +x reads f_x < 0 — and that the estimator, fed from that body, gets
// phi_dot's sign right where the report's +omega_z does not.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>

#include "estimator/estimator.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

using test::deg;
constexpr double g = 9.80665;

// World: Y up (gravity −Y), pivot at the origin. Cube axes as columns in world coordinates:
// y radial (up when phi = 0), x the direction a point moves when phi grows, z = x × y.
Eigen::Matrix3d cube_axes(double phi) {
  Eigen::Matrix3d R;
  R.col(1) << -std::sin(phi), std::cos(phi), 0;   // y: radial
  R.col(0) << -std::cos(phi), -std::sin(phi), 0;  // x = d(y)/d(phi)
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

using Trajectory = std::function<double(double)>;  // phi(t)
constexpr double h = 1e-4;                         // s, finite-difference step

Vec3 rigid_body_specific_force(const Trajectory& phi, double t, double r) {
  auto position = [&](double tt) -> Eigen::Vector3d { return r * cube_axes(phi(tt)).col(1); };
  const Eigen::Vector3d a = (position(t + h) - 2 * position(t) + position(t - h)) / (h * h);
  const Eigen::Vector3d f_world = a - Eigen::Vector3d(0, -g, 0);  // f = a − g⃗
  const Eigen::Vector3d f = cube_axes(phi(t)).transpose() * f_world;
  return {f.x(), f.y(), f.z()};
}

Vec3 rigid_body_rate(const Trajectory& phi, double t) {
  const Eigen::Matrix3d dR = (cube_axes(phi(t + h)) - cube_axes(phi(t - h))) / (2 * h);
  const Eigen::Matrix3d W = cube_axes(phi(t)).transpose() * dR;  // skew: body angular rate
  return {W(2, 1), W(0, 2), W(1, 0)};
}

TEST(Signs, CubeFrameIsRightHandedAndXPointsTheWayPhiGrows) {
  const Eigen::Matrix3d R = cube_axes(0.2);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d moved = cube_axes(0.2 + 1e-6).col(1) - R.col(1);
  EXPECT_GT(moved.dot(R.col(0)), 0.0);
}

TEST(Signs, TiltingTowardPlusXReadsNegativeFx) {
  const Vec3 f = rigid_body_specific_force([](double) { return 10 * deg; }, 0.0, 0.1);
  EXPECT_LT(f[0], 0.0);
  EXPECT_NEAR(f[0], -g * std::sin(10 * deg), 1e-4);
  EXPECT_NEAR(f[1], g * std::cos(10 * deg), 1e-4);
}

TEST(Signs, PositivePhiDotReadsNegativeOmegaZ) {
  const Vec3 w = rigid_body_rate([](double t) { return 0.5 * t; }, 0.3);
  EXPECT_NEAR(w[2], -0.5, 1e-6);
  EXPECT_NEAR(w[0], 0.0, 1e-9);
  EXPECT_NEAR(w[1], 0.0, 1e-9);
}

TEST(Signs, RigidBodyAgreesWithTheTeamFormulas) {
  const Trajectory phi = [](double t) { return 0.3 * std::sin(4 * t); };
  const double t = 0.37;
  test::Motion m{phi(t), 1.2 * std::cos(4 * t), -4.8 * std::sin(4 * t), 0};
  for (double r : {0.05, 0.12}) {
    const Vec3 body = rigid_body_specific_force(phi, t, r);
    const Vec3 model = test::specific_force(m, r, g);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(body[i], model[i], 1e-4) << "axis " << i;
  }
}

// The estimator fed from the rigid body: phi_dot has the sign (and size) of the truth.
void expect_phi_dot_sign_right(Mode mode) {
  Params p;
  p.mode = mode;
  Estimator estimator(p, Calibration{});
  const Trajectory phi = [](double t) { return 5 * deg * std::sin(2 * std::numbers::pi * t); };
  double report_convention_dot = 0, estimate_dot = 0, truth_energy = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = k * 0.005;
    Input in;
    in.edge_time_ns = k * test::period_ns;
    const double r[2] = {p.r1_m, p.r2_m};
    for (int s = 0; s < 2; ++s) {
      in.sensor[s].accel_mps2 = rigid_body_specific_force(phi, t, r[s]);
      in.sensor[s].gyro_rad_s = rigid_body_rate(phi, t);
      in.sensor[s].accel_fresh = in.sensor[s].gyro_fresh = in.sensor[s].ok = true;
    }
    const Output out = estimator.update(in);
    const double truth = (phi(t + h) - phi(t - h)) / (2 * h);
    if (k < 100 || !(out.status & status::valid)) continue;
    estimate_dot += out.phi_dot * truth;
    report_convention_dot += in.sensor[0].gyro_rad_s[2] * truth;  // the report's phi_dot = +omega_z
    truth_energy += truth * truth;
    if (mode == Mode::fused) {
      EXPECT_NEAR(out.phi_dot, truth, 0.01) << "k " << k;
    }
  }
  ASSERT_GT(truth_energy, 0.0);
  EXPECT_NEAR(estimate_dot / truth_energy, 1.0, 0.1);       // in phase, right size
  EXPECT_NEAR(report_convention_dot / truth_energy, -1.0, 1e-3);  // +omega_z is anti-phase
}

TEST(Signs, FusedEstimatorGetsPhiDotSignRight) { expect_phi_dot_sign_right(Mode::fused); }
TEST(Signs, BaselineModeWithCorrectedSignGetsPhiDotRight) { expect_phi_dot_sign_right(Mode::baseline); }

}  // namespace
}  // namespace cubed::estimator
