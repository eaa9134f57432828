// The estimate stays valid and right through a real tap, with the dies sampling at the instants
// cubed's rate table allows (lsm9ds0/config_table.hpp: sensor 2's accelerometer and both gyros
// free-running, up to one of their periods before the edge), and no absurd number latches a
// filter invalid for good.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "estimator/estimator.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

// A finger's tap: a half-sine acceleration pulse of 20 ms that changes phi_dot by 1.2 rad/s
// (phi_ddot peaks at 94 rad/s², phi_dot rises 10–90 % in about 10 ms), then free rotation.
test::Motion tap(double t) {
  constexpr double t0 = 2.0, T = 0.02, delta = 1.2;
  constexpr double pi = std::numbers::pi;
  const double A = pi * delta / (2.0 * T);
  test::Motion m;
  m.theta = 0.01;
  if (t < t0) return m;
  const double tau = std::min(t - t0, T);
  m.phi_dot = A * T / pi * (1.0 - std::cos(pi * tau / T));
  m.phi = A * T / pi * (tau - T / pi * std::sin(pi * tau / T)) + (t - t0 - tau) * delta;
  m.phi_ddot = t - t0 < T ? A * std::sin(pi * tau / T) : 0.0;
  return m;
}

// The sample instants of the worst case: sensor 2's 400 Hz accelerometer and the 380 Hz gyros
// each almost one of their periods old (their newest conversion just before the previous one
// would have been replaced).
struct Skew {
  double accel2_s, gyro1_s, gyro2_s;
};

void set_ages(Input& in) {
  for (SensorInput& si : in.sensor) {
    si.gyro_age_s = 0.5 / 380.0;
    si.gyro_age_spread_s = 1.0 / 380.0;
  }
  in.sensor[1].accel_age_s = 0.5 / 400.0;
  in.sensor[1].accel_age_spread_s = 1.0 / 400.0;
}

struct TapRun {
  int longest_invalid_run = 0;
  double worst_phi_dot_error = 0;  // rad/s, from one sample after the pulse's start on
  double phi_dot_error_after = 0;  // rad/s, 50 ms after the pulse
  double worst_valid_phi_error = 0;       // rad, over the samples published valid after the start
  double worst_valid_phi_ddot_error = 0;  // rad/s², the same samples from one period after the pulse
};

TapRun run_tap(const Skew& skew) {
  const Params p;
  Estimator e(p, Calibration{});
  test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
  TapRun r;
  int run = 0;
  for (int k = 0; k < 460; ++k) {
    const double t = k * 0.005;
    Input in = imus.read(tap(t), k * test::period_ns);
    in.sensor[1].accel_mps2 = imus.read(tap(t - skew.accel2_s), 0).sensor[1].accel_mps2;
    in.sensor[0].gyro_rad_s = imus.read(tap(t - skew.gyro1_s), 0).sensor[0].gyro_rad_s;
    in.sensor[1].gyro_rad_s = imus.read(tap(t - skew.gyro2_s), 0).sensor[1].gyro_rad_s;
    if (skew.accel2_s > 0 || skew.gyro1_s > 0 || skew.gyro2_s > 0) set_ages(in);  // else simultaneous, known
    const Output out = e.update(in);
    if (k < 300) continue;  // warm-up and the bias's convergence at rest
    run = (out.status & status::valid) ? 0 : run + 1;
    r.longest_invalid_run = std::max(r.longest_invalid_run, run);
    const double error = std::fabs(out.phi_dot - tap(t).phi_dot);
    if (t >= 2.005) r.worst_phi_dot_error = std::max(r.worst_phi_dot_error, error);
    if (std::fabs(t - 2.07) < 1e-9) r.phi_dot_error_after = error;
    if (t >= 2.0 && (out.status & status::valid)) {
      r.worst_valid_phi_error = std::max(r.worst_valid_phi_error, std::fabs(out.phi - tap(t).phi));
      if (t >= 2.025) {
        r.worst_valid_phi_ddot_error = std::max(r.worst_valid_phi_ddot_error, std::fabs(out.phi_ddot - tap(t).phi_ddot));
      }
    }
  }
  std::printf("tap, skew accel2 %.2f ms gyros %.2f/%.2f ms: longest invalid run %d, worst phi_dot error "
              "%.3f rad/s, 50 ms after %.4f rad/s; valid samples: worst phi error %.2f mrad, phi_ddot after "
              "the pulse %.2f rad/s2\n",
              skew.accel2_s * 1e3, skew.gyro1_s * 1e3, skew.gyro2_s * 1e3, r.longest_invalid_run,
              r.worst_phi_dot_error, r.phi_dot_error_after, r.worst_valid_phi_error * 1e3, r.worst_valid_phi_ddot_error);
  return r;
}

// Measured (the printed lines): with simultaneous dies, the mean ages the rate table gives, or a
// late gyro the tap stays valid throughout. With sensor 2's accelerometer and one gyro both at
// their oldest the pair is rejected for 4 samples in a row at the pulse's peak jerk (the timing
// model knows only the ages' mean and spread); asserted there is that this worst case never
// restarts the filter, which the old gates did for 15 samples. Whatever is published valid is
// right: phi within 2 mrad (before the filter widened for the pulse's end, 6–16 mrad off while
// valid) and phi_ddot within 1.1 rad/s² once the pulse is over (18–77 rad/s² before).
TEST(Tap, StaysValidAndTheRateFollowsTheGyrosWithinOneSample) {
  struct Case {
    Skew skew;
    int max_invalid_run;
  };
  const Params p;
  for (const Case& c : {Case{{0.0, 0.0, 0.0}, 0}, Case{{1.25e-3, 1.3e-3, 1.3e-3}, 0}, Case{{0.05e-3, 0.05e-3, 2.6e-3}, 0},
                        Case{{2.45e-3, 2.6e-3, 0.05e-3}, static_cast<int>(p.max_bad_samples)}}) {
    const TapRun r = run_tap(c.skew);
    EXPECT_LE(r.longest_invalid_run, c.max_invalid_run);
    // One sample of 5 ms into a 94 rad/s² pulse; the gyros' own lag (up to 2.6 ms) bounds it.
    EXPECT_LT(r.worst_phi_dot_error, 0.45);
    EXPECT_LT(r.phi_dot_error_after, 0.02);
    EXPECT_LT(r.worst_valid_phi_error, 3e-3) << "rad, published valid";
    EXPECT_LT(r.worst_valid_phi_ddot_error, 3.0) << "rad/s^2, published valid after the pulse";
  }
}

// A steady rotation seen by dies that sample at their expected ages: the timing model removes
// what the ages do to phi_acc (0.9 mrad per rad/s at 1.25 ms) and to the tangential difference
// (0.175 rad/s² per rad/s), so phi and phi_ddot carry no error that follows phi_dot.
TEST(SampleTiming, ASteadyRotationSeenByLateDiesLeavesNoBias) {
  double ignored[2] = {0, 0};
  for (bool modelled : {false, true}) {
    const Params p;
    Estimator e(p, Calibration{});
    test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
    auto motion = [](double t) { return test::Motion{-0.6 + 0.6 * t, 0.6, 0.0, 0.01}; };  // 0.6 rad/s for 2 s
    double phi_error = 0, phi_ddot_error = 0;
    int n = 0;
    for (int k = 0; k < 400; ++k) {
      const double t = k * 0.005;
      Input in = imus.read(motion(t), k * test::period_ns);
      in.sensor[1].accel_mps2 = imus.read(motion(t - 1.25e-3), 0).sensor[1].accel_mps2;
      for (SensorInput& si : in.sensor) si.gyro_rad_s = imus.read(motion(t - 1.3e-3), 0).sensor[0].gyro_rad_s;
      if (modelled) set_ages(in);
      const Output out = e.update(in);
      if (k < 100) continue;
      phi_error += out.phi - motion(t).phi;
      phi_ddot_error += out.phi_ddot;
      ++n;
    }
    phi_error /= n;
    phi_ddot_error /= n;
    std::printf("steady 0.6 rad/s, dies late by 1.25/1.3 ms, timing %s: mean phi error %.5f rad, phi_ddot %.4f rad/s2\n",
                modelled ? "modelled" : "ignored", phi_error, phi_ddot_error);
    if (modelled) {
      EXPECT_NEAR(phi_error, 0.0, 1e-4);
      EXPECT_NEAR(phi_ddot_error, 0.0, 0.015);
      EXPECT_LT(std::fabs(phi_error), 0.5 * std::fabs(ignored[0]));
      EXPECT_LT(std::fabs(phi_ddot_error), 0.5 * std::fabs(ignored[1]));
    } else {
      ignored[0] = phi_error;
      ignored[1] = phi_ddot_error;
    }
  }
}

// Model mode: a corrupt drive report (1e200 N m, 1e200 rad/s) is clamped to the motor's limits;
// the filter may reject the next samples but is valid again soon, never latched invalid.
TEST(NumericalSafety, AnAbsurdDriveInputDoesNotLatchTheModelModeInvalid) {
  Params p;
  p.mode = Mode::model;
  Estimator e(p, Calibration{});
  test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
  const test::Motion rest{0.0, 0.0, 0.0, 0.01};
  const DriveInput good{true, 0.0, 0.0};
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(std::isfinite(e.update(imus.read(rest, k * test::period_ns), good).phi));
  ASSERT_TRUE(e.update(imus.read(rest, 300 * test::period_ns), good).status & status::valid);
  const Output hit = e.update(imus.read(rest, 301 * test::period_ns), DriveInput{true, 1e200, 1e200});
  EXPECT_TRUE(std::isfinite(hit.phi) && std::isfinite(hit.phi_dot) && std::isfinite(hit.phi_ddot));
  bool valid_again = false;
  for (int k = 302; k < 400 && !valid_again; ++k) {
    const Output out = e.update(imus.read(rest, k * test::period_ns), good);
    EXPECT_TRUE(std::isfinite(out.phi) && std::isfinite(out.phi_dot));
    valid_again = (out.status & status::valid) != 0;
  }
  EXPECT_TRUE(valid_again);
}

// Both gyros agreeing on a finite but absurd rate overflow the filter's covariance: the filter
// restarts instead of carrying infinities for good, and is valid again after its re-warm-up.
TEST(NumericalSafety, ANonFiniteCovarianceRestartsTheFilter) {
  for (Mode mode : {Mode::fused, Mode::model}) {
    Params p;
    p.mode = mode;
    Estimator e(p, Calibration{});
    test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
    const test::Motion rest{0.0, 0.0, 0.0, 0.01};
    const DriveInput drive{true, 0.0, 0.0};
    int k = 0;
    for (; k < 300; ++k) e.update(imus.read(rest, k * test::period_ns), drive);
    Input in = imus.read(rest, k++ * test::period_ns);
    in.sensor[0].gyro_rad_s[2] = in.sensor[1].gyro_rad_s[2] = 1e300;
    const Output hit = e.update(in, drive);
    EXPECT_FALSE(hit.status & status::valid);
    bool valid_again = false;
    for (int i = 0; i < 200 && !valid_again; ++i, ++k) {
      const Output out = e.update(imus.read(rest, k * test::period_ns), drive);
      valid_again = (out.status & status::valid) != 0;
      if (valid_again) {
        EXPECT_NEAR(out.phi, 0.0, 0.01);
        EXPECT_TRUE(std::isfinite(out.phi_dot) && std::isfinite(out.phi_ddot));
      }
    }
    EXPECT_TRUE(valid_again) << "mode " << static_cast<int>(mode);
  }
}

// Lying on a large face, G has no x-y component: phi is undefined. No mode publishes an angle as
// valid then, and the baseline mode's averages take no NaN (they would keep it for good).
TEST(NumericalSafety, NoAngleIsValidWhenGravityHasNoInPlaneComponent) {
  for (Mode mode : {Mode::fused, Mode::baseline, Mode::model}) {
    Params p;
    p.mode = mode;
    Estimator e(p, Calibration{});
    test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
    const DriveInput drive{true, 0.0, 0.0};
    int k = 0;
    for (; k < 300; ++k) e.update(imus.read(test::Motion{0.0, 0.0, 0.0, 0.01}, k * test::period_ns), drive);
    for (int i = 0; i < 50; ++i, ++k) {
      Input in = imus.read(test::Motion{}, k * test::period_ns);
      for (SensorInput& si : in.sensor) si.accel_mps2 = {0.0, 0.0, p.g_mps2};  // z up
      const Output out = e.update(in, drive);
      EXPECT_FALSE(out.status & status::valid) << "mode " << static_cast<int>(mode);
      EXPECT_TRUE(std::isfinite(out.phi) && std::isfinite(out.phi_dot)) << "mode " << static_cast<int>(mode);
    }
    // Stood up again: valid again, with finite numbers.
    bool valid_again = false;
    for (int i = 0; i < 200 && !valid_again; ++i, ++k) {
      const Output out = e.update(imus.read(test::Motion{0.0, 0.0, 0.0, 0.01}, k * test::period_ns), drive);
      valid_again = (out.status & status::valid) != 0 && std::isfinite(out.phi);
    }
    EXPECT_TRUE(valid_again) << "mode " << static_cast<int>(mode);
  }
}

}  // namespace
}  // namespace cubed::estimator
