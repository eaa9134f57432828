// The baseline mode reproduces the commissioning report's formulas (with the two corrected signs)
// exactly: it is compared with a direct transcription of docs/physics.md §8 written here.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <numeric>

#include "estimator/estimator.hpp"
#include "estimator/baseline_mode.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

struct Transcription {
  double r1, r2, g;
  std::deque<double> phi, phi_dot, phi_ddot, theta;

  static double mean_of_last_5(std::deque<double>& window, double value) {
    window.push_back(value);
    if (window.size() > 5) window.pop_front();
    return std::accumulate(window.begin(), window.end(), 0.0) / window.size();
  }

  BaselineMode::Result step(const Vec3& s1, const Vec3& s2, double omega_z) {
    const double mu = r1 / r2;
    const double phi_k = -std::atan((s1[0] - mu * s2[0]) / (s1[1] - mu * s2[1]));      // eq. 6
    const double theta_k = std::asin((s1[2] - mu * s2[2]) / ((1 - mu) * g));           // z only
    const double phi_ddot_k = (s2[0] + g * std::sin(phi_k) * std::cos(theta_k)) / r2;  // eq. 8, + sign
    return {mean_of_last_5(phi, phi_k), mean_of_last_5(phi_dot, -omega_z),
            mean_of_last_5(phi_ddot, phi_ddot_k), mean_of_last_5(theta, theta_k)};
  }
};

TEST(BaselineMode, MatchesTheTranscriptionSampleBySample) {
  const Params p;
  BaselineMode baseline(p);
  Transcription ref{p.r1_m, p.r2_m, p.g_mps2, {}, {}, {}, {}};
  test::SyntheticImus imus(p, {0.05, 0.01});
  const test::BalancingMotion motion(0.02);
  for (int k = 0; k < 200; ++k) {
    const Input in = imus.read(motion.at(k * 0.005), k * test::period_ns);
    const auto& s1 = in.sensor[0];
    const auto& s2 = in.sensor[1];
    const double omega_z = 0.5 * (s1.gyro_rad_s[2] + s2.gyro_rad_s[2]);
    const BaselineMode::Result got = baseline.update(s1.accel_mps2, s2.accel_mps2, -omega_z);
    const BaselineMode::Result want = ref.step(s1.accel_mps2, s2.accel_mps2, omega_z);
    ASSERT_NEAR(got.phi, want.phi, 1e-12) << "k " << k;
    ASSERT_NEAR(got.phi_dot, want.phi_dot, 1e-12) << "k " << k;
    ASSERT_NEAR(got.phi_ddot, want.phi_ddot, 1e-9) << "k " << k;
    ASSERT_NEAR(got.theta, want.theta, 1e-12) << "k " << k;
    EXPECT_EQ(baseline.full(), k >= 4);
  }
}

TEST(BaselineMode, EstimatorInBaselineModeUsesIt) {
  Params p;
  p.mode = Mode::baseline;
  Estimator estimator(p, Calibration{});
  Transcription ref{p.r1_m, p.r2_m, p.g_mps2, {}, {}, {}, {}};
  test::SyntheticImus imus(p, {0.02, 0.005}, {1, 1, 1}, 7);
  const test::BalancingMotion motion;
  for (int k = 0; k < 100; ++k) {
    const Input in = imus.read(motion.at(k * 0.005), k * test::period_ns);
    const Output out = estimator.update(in);
    const double omega_z = 0.5 * (in.sensor[0].gyro_rad_s[2] + in.sensor[1].gyro_rad_s[2]);
    const BaselineMode::Result want =
        ref.step(in.sensor[0].accel_mps2, in.sensor[1].accel_mps2, omega_z);
    ASSERT_NEAR(out.phi, want.phi, 1e-12);
    ASSERT_NEAR(out.phi_ddot, want.phi_ddot, 1e-9);
    ASSERT_NEAR(out.phi_dot, want.phi_dot, 1e-12);
    EXPECT_EQ(static_cast<bool>(out.status & status::valid), k >= 4) << "k " << k;
    EXPECT_EQ(static_cast<bool>(out.status & status::warming_up), k < 4) << "k " << k;
  }
}

}  // namespace
}  // namespace cubed::estimator
