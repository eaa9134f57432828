// The shipped gains are the LQR design for the simulator's plant, and they stabilise it with
// the one period of delay the command path has.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Eigenvalues>

#include "balancer_config.hpp"
#include "lqr_design.hpp"
#include "sim/plant_params.hpp"

namespace cubed::test {
namespace {

TEST(Gains, ShippedGainsAreTheLqrDesignAndStableWithOnePeriodOfDelay) {
  const sim::PlantParams p;
  const balancer::LinearPlant lin{p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m,
                                  (p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m) * p.gravity_m_s2,
                                  p.wheel_inertia_kg_m2, p.pivot_friction_nm_s, p.wheel_friction_nm_s};
  const double phi = M_PI / 180.0;
  const balancer::Weights w{{1 / (phi * phi), 1 / 0.25, 1e-4}, 25.0};
  const auto d = balancer::discretise(lin, 0.005);
  const auto k = balancer::lqr_gain(d, w);
  const auto cfg = balancer::load_balancer_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/balancer.toml");
  std::printf("LQR K = [%.6g, %.6g, %.6g]; delayed spectral radius %.5f\n", k(0), k(1), k(2),
              balancer::delayed_spectral_radius(d, k));
  EXPECT_NEAR(cfg.gains.k_phi, k(0), 1e-3 * std::abs(k(0)));
  EXPECT_NEAR(cfg.gains.k_phi_dot, k(1), 1e-3 * std::abs(k(1)));
  EXPECT_NEAR(cfg.gains.k_wheel, k(2), 1e-3 * std::abs(k(2)));
  const Eigen::RowVector3d shipped(cfg.gains.k_phi, cfg.gains.k_phi_dot, cfg.gains.k_wheel);
  EXPECT_LT(balancer::delayed_spectral_radius(d, shipped), 1.0);
  // Without feedback the upright cube is unstable: the check above can fail.
  EXPECT_GT(balancer::delayed_spectral_radius(d, Eigen::RowVector3d::Zero()), 1.0);
}

// The loop as the balancer runs it with `extra` more periods of delay on the torque.
double spectral_radius_with_delay(const balancer::Discrete& d, const Eigen::RowVector3d& k, int extra) {
  const int n = 3 + 1 + extra;  // x, then the torques in flight
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  m.topLeftCorner(3, 3) = d.a;
  m.block(0, n - 1, 3, 1) = d.b;  // the oldest torque acts now
  m.block(3, 0, 1, 3) = -k;       // the newest is commanded from x
  for (int i = 4; i < n; ++i) m(i, i - 1) = 1;
  return Eigen::EigenSolver<Eigen::MatrixXd>(m).eigenvalues().cwiseAbs().maxCoeff();
}

// The margins cube-balancer-lqr prints, checked against the poles by other routes: the gain
// range's edges are where a scaled K stops stabilising, and the delay margin (phase margin over
// the crossover frequency) falls between the whole periods of added delay the loop takes and
// the first it does not.
TEST(Gains, MarginsAgreeWithThePolesOfTheScaledAndTheDelayedLoop) {
  const sim::PlantParams p;
  const balancer::LinearPlant lin{p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m,
                                  (p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m) * p.gravity_m_s2,
                                  p.wheel_inertia_kg_m2, p.pivot_friction_nm_s, p.wheel_friction_nm_s};
  const double phi = M_PI / 180.0, dt = 0.005;
  const auto d = balancer::discretise(lin, dt);
  const auto k = balancer::lqr_gain(d, {{1 / (phi * phi), 1 / 0.25, 1e-4}, 25.0});
  const balancer::Margins m = balancer::margins(d, k, dt);
  std::printf("gain %.4g..%.4g, phase margin %.2f deg at %.4g rad/s, delay margin %.2f ms\n", m.gain_low, m.gain_high,
              m.phase_margin_deg, m.crossover_rad_s, m.delay_margin_s * 1e3);
  ASSERT_LT(m.gain_low, 1.0);
  ASSERT_GT(m.gain_high, 1.0);
  EXPECT_GT(balancer::delayed_spectral_radius(d, 1.01 * m.gain_high * k), 1.0);
  EXPECT_LT(balancer::delayed_spectral_radius(d, 0.99 * m.gain_high * k), 1.0);
  EXPECT_GT(balancer::delayed_spectral_radius(d, 0.99 * m.gain_low * k), 1.0);
  EXPECT_LT(balancer::delayed_spectral_radius(d, 1.01 * m.gain_low * k), 1.0);
  ASSERT_TRUE(m.crossover_found);
  EXPECT_GT(m.phase_margin_deg, 30.0);
  const int whole = static_cast<int>(m.delay_margin_s / dt);
  EXPECT_LT(spectral_radius_with_delay(d, k, whole), 1.0) << whole << " periods more";
  EXPECT_GT(spectral_radius_with_delay(d, k, whole + 1), 1.0) << whole + 1 << " periods more";
  EXPECT_DOUBLE_EQ(spectral_radius_with_delay(d, k, 0), balancer::delayed_spectral_radius(d, k));

  // From 1° the loop comes back without falling the other way, inside the motor's torque.
  const balancer::TiltResponse r = balancer::tilt_response(d, k, phi, dt, 5.0);
  EXPECT_GT(r.settle_s, 0.0);
  EXPECT_LT(r.settle_s, 1.0);
  EXPECT_LT(r.overshoot_rad, 0.1 * phi);
  EXPECT_LT(std::fabs(r.peak_torque_nm), p.motor_max_torque_nm);
  EXPECT_GT(r.peak_torque_nm, 0.0) << "J phi'' = m l g phi - T_M: a positive tilt is caught by a positive torque";
}

}  // namespace
}  // namespace cubed::test
