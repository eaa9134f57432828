// Bad samples are flagged and never published valid: single bit flips (the Pi's I²C
// clock-stretching bug, raspberrypi/linux#254), NaN, saturation, a sensor that failed, stale
// data, time going backwards, and the warm-up after a run of bad samples or a long gap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "estimator/estimator.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

using test::deg;

// LSM9DS0 at the commissioning report's full scales (docs/physics.md §6): ±2 g at 0.061 mg/LSB,
// ±245 dps at 8.75 mdps/LSB.
constexpr double accel_lsb_mps2 = 0.061e-3 * 9.80665;
constexpr double gyro_lsb_rad_s = 8.75e-3 * std::numbers::pi / 180.0;

// The value the driver would hand over if one bit of the 16-bit output register flipped.
double flip_bit(double si, double lsb, int bit) {
  const auto raw = static_cast<int16_t>(std::lround(si / lsb));
  const auto flipped = static_cast<int16_t>(static_cast<uint16_t>(raw) ^ (1u << bit));
  return flipped * lsb;
}

class Plausibility : public ::testing::Test {
 protected:
  Params p_;
  test::SyntheticImus imus_{p_, {p_.accel_noise_mps2, p_.gyro_noise_rad_s}};
  test::BalancingMotion motion_;
  int k_ = 0;

  Input next() {
    const Input in = imus_.read(motion_.at(k_ * 0.005), k_ * test::period_ns);
    ++k_;
    return in;
  }
  // Runs clean samples until the estimator is valid, and a while longer.
  void converge(Estimator& e, int samples = 400) {
    for (int i = 0; i < samples; ++i) e.update(next());
  }
  double true_phi() const { return motion_.at((k_ - 1) * 0.005).phi; }
};

TEST_F(Plausibility, CleanSamplesAreValid) {
  Estimator e(p_, Calibration{});
  converge(e);
  const Output out = e.update(next());
  EXPECT_EQ(out.status, status::valid | status::sensor1_ok | status::sensor2_ok);
  EXPECT_NEAR(out.gravity_ratio, 1.0, 0.01);
}

TEST_F(Plausibility, SingleAccelBitFlipIsFlaggedAndNotIngested) {
  for (int sensor = 0; sensor < 2; ++sensor) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int bit = 10; bit < 16; ++bit) {
        Estimator e(p_, Calibration{});
        converge(e);
        Input in = next();
        double& v = in.sensor[sensor].accel_mps2[axis];
        v = flip_bit(v, accel_lsb_mps2, bit);
        const Output bad = e.update(in);
        EXPECT_FALSE(bad.status & status::valid)
            << "sensor " << sensor << " axis " << axis << " bit " << bit;
        EXPECT_TRUE(bad.status & status::implausible);
        const Output after = e.update(next());
        EXPECT_TRUE(after.status & status::valid);
        EXPECT_NEAR(after.phi, true_phi(), 0.1 * deg) << "the flip leaked into the state";
      }
    }
  }
}

TEST_F(Plausibility, SingleGyroBitFlipIsFlagged) {
  for (int sensor = 0; sensor < 2; ++sensor) {
    for (int bit = 10; bit < 16; ++bit) {
      Estimator e(p_, Calibration{});
      converge(e);
      Input in = next();
      double& v = in.sensor[sensor].gyro_rad_s[2];
      v = flip_bit(v, gyro_lsb_rad_s, bit);
      const Output bad = e.update(in);
      EXPECT_FALSE(bad.status & status::valid) << "sensor " << sensor << " bit " << bit;
      EXPECT_TRUE(bad.status & status::implausible);
      EXPECT_TRUE(e.update(next()).status & status::valid);
    }
  }
}

TEST_F(Plausibility, BaselineModeFlagsGrossFlipsByTheGravityCheck) {
  Params p = p_;
  p.mode = Mode::baseline;
  Estimator e(p, Calibration{});
  converge(e, 20);
  Input in = next();
  in.sensor[0].accel_mps2[1] = flip_bit(in.sensor[0].accel_mps2[1], accel_lsb_mps2, 14);
  const Output out = e.update(in);
  EXPECT_FALSE(out.status & status::valid);
  EXPECT_TRUE(out.status & status::implausible);
  EXPECT_GT(std::fabs(out.gravity_ratio - 1.0), p.gravity_tolerance);
}

// A torque step: phi_ddot jumps from 0 to 40 rad/s² and stays (phi_dot reaches 4 rad/s, within
// the gyro's ±245 dps). Real motion must not be mistaken for corruption, also when sensor 2's
// gyro die samples 2.5 ms behind sensor 1's (independent clocks, docs/estimator.md); without
// the skew the estimate must follow the motion.
Output run_torque_step(const Params& p, double gyro2_skew_s, int samples_after_step) {
  Estimator e(p, Calibration{});
  test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
  auto motion = [](double t) {
    const double t_step = 3.0, a = 40.0, dt = std::max(0.0, t - t_step);
    return test::Motion{0.5 * a * dt * dt, a * dt, t >= t_step ? a : 0.0, 0.0};
  };
  Output out;
  // 3 s at rest first: the gyro bias has converged, as in operation.
  const int end_k = 600 + samples_after_step;
  for (int k = 0; k < end_k; ++k) {
    const double t = k * 0.005;
    Input in = imus.read(motion(t), k * test::period_ns);
    in.sensor[1].gyro_rad_s = imus.read(motion(t - gyro2_skew_s), 0).sensor[1].gyro_rad_s;
    out = e.update(in);
    if (k < 600) continue;
    EXPECT_FALSE(out.status & status::implausible) << "k " << k << " t " << t;
    EXPECT_TRUE(out.status & status::valid) << "k " << k;
  }
  const test::Motion end = motion((end_k - 1) * 0.005);
  std::printf("torque step, skew %.4f s: errors phi %.5f rad, phi_dot %.4f rad/s, "
              "phi_ddot %.3f rad/s2\n",
              gyro2_skew_s, out.phi - end.phi, out.phi_dot - end.phi_dot,
              out.phi_ddot - end.phi_ddot);
  out.phi -= end.phi;  // the errors
  out.phi_dot -= end.phi_dot;
  out.phi_ddot -= end.phi_ddot;
  return out;
}

TEST_F(Plausibility, TorqueStepIsFollowed) {
  const Output error = run_torque_step(p_, 0.0, 60);
  EXPECT_NEAR(error.phi_ddot, 0.0, 1.0);
  EXPECT_NEAR(error.phi_dot, 0.0, 0.01);
  EXPECT_NEAR(error.phi, 0.0, 0.3 * deg);
}

// Over 0.1 s: a skew sustained for long biases the mean of the two gyros (phi_dot·skew) and the
// filter drifts from phi_acc until it is rejected; per-die timestamps would be the cure.
TEST_F(Plausibility, TorqueStepWithClockSkewIsNotFlagged) { run_torque_step(p_, 0.0025, 20); }

TEST_F(Plausibility, NonFiniteValueIsFlagged) {
  for (Mode mode : {Mode::fused, Mode::baseline}) {
    Params p = p_;
    p.mode = mode;
    Estimator e(p, Calibration{});
    converge(e);
    Input in = next();
    in.sensor[1].gyro_rad_s[0] = std::nan("");
    const Output out = e.update(in);
    EXPECT_FALSE(out.status & status::valid);
    EXPECT_TRUE(out.status & status::implausible);
    EXPECT_FALSE(out.status & status::sensor2_ok);
    EXPECT_TRUE(out.status & status::sensor1_ok);
    EXPECT_TRUE(std::isfinite(out.phi));
    EXPECT_TRUE(e.update(next()).status & status::valid);
  }
}

TEST_F(Plausibility, SaturatedOrFailedSensorIsNotValid) {
  Estimator e(p_, Calibration{});
  converge(e);
  Input in = next();
  in.sensor[0].saturated = true;
  Output out = e.update(in);
  EXPECT_FALSE(out.status & status::valid);
  EXPECT_TRUE(out.status & status::saturated);
  EXPECT_FALSE(out.status & status::sensor1_ok);

  in = next();
  in.sensor[1].ok = false;
  out = e.update(in);
  EXPECT_FALSE(out.status & status::valid);
  EXPECT_FALSE(out.status & status::sensor2_ok);
  EXPECT_TRUE(std::isnan(out.gravity_ratio));
  EXPECT_TRUE(e.update(next()).status & status::valid);
}

// The jump-up's rise passes the gyros' ±245 dps (~6 rad/s against 4.28 rad/s) while the
// accelerometers read well: a saturated gyro costs only itself. With both saturated the fused
// filter carries phi_dot on G and the tangential difference, flagged saturated, and valid as
// long as its own phi_dot uncertainty stays within max_phi_dot_sigma_rad_s; the baseline mode,
// whose phi_dot is the gyro's, has none then.
TEST_F(Plausibility, SaturatedGyrosLeaveTheAccelerometersInUse) {
  for (Mode mode : {Mode::fused, Mode::baseline}) {
    Params p = p_;
    p.mode = mode;
    Estimator e(p, Calibration{});
    converge(e);
    int valid = 0;
    double worst_phi = 0;
    for (int k = 0; k < 20; ++k) {
      Input in = next();
      for (auto& s : in.sensor) s.gyro_saturated = s.saturated = true;
      const Output out = e.update(in);
      EXPECT_TRUE(out.status & status::saturated);
      EXPECT_TRUE(out.status & status::sensor1_ok) << "its accelerometer is still good";
      if (out.status & status::valid) {
        ++valid;
        worst_phi = std::max(worst_phi, std::fabs(out.phi - true_phi()));
      }
    }
    if (mode == Mode::fused) {
      EXPECT_EQ(valid, 20) << "fused: phi_dot from the accelerometers stays within its bound";
      EXPECT_LT(worst_phi, 0.1 * deg);
    } else {
      EXPECT_EQ(valid, 0) << "baseline: no gyro, no phi_dot";
    }
    bool back = false;  // the baseline mode refills its n = 5 window after a bad run
    for (int k = 0; k < 10 && !back; ++k) back = e.update(next()).status & status::valid;
    EXPECT_TRUE(back) << "and back with the gyros";
  }
}

// Two chips' gyro sensitivities differ by a few % until a motion calibration fits them; at the
// rates of a jump-up's catch (2 rad/s) that alone is more than the noise gate. A rigid body
// spinning steadily must not be flagged for it.
int flagged_while_spinning(double gyro_scale_tolerance) {
  Params p;
  p.gyro_scale_tolerance = gyro_scale_tolerance;
  Estimator e(p, Calibration{});
  test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s}, {1, 1, 1}, 3);
  test::Motion m;
  m.phi_dot = 2.0;  // rad/s, steady: gravity's pull ignored, the test is about the gyros
  int flagged = 0;
  for (int k = 0; k < 200; ++k) {
    m.phi = -0.5 + m.phi_dot * k * 0.005;
    Input in = imus.read(m, k * test::period_ns);
    in.sensor[0].gyro_rad_s[2] *= 1.02;  // the simulator's default chips: +2 % and -2 % on z
    in.sensor[1].gyro_rad_s[2] *= 0.98;
    const Output out = e.update(in);
    if (k >= 100 && (out.status & status::implausible)) ++flagged;
  }
  return flagged;
}

TEST(GyroCrossCheck, ToleratesTheChipsSensitivityMismatch) {
  EXPECT_EQ(flagged_while_spinning(Params{}.gyro_scale_tolerance), 0);
  EXPECT_GT(flagged_while_spinning(0.0), 50) << "without the tolerance the noise gate alone flags it";
}

// Saturated accelerometers take the whole sensor out: neither G nor the tangential difference
// exists without both.
TEST_F(Plausibility, SaturatedAccelerometerTakesItsSensorOut) {
  Estimator e(p_, Calibration{});
  converge(e);
  Input in = next();
  in.sensor[1].accel_saturated = in.sensor[1].saturated = true;
  const Output out = e.update(in);
  EXPECT_FALSE(out.status & status::valid);
  EXPECT_FALSE(out.status & status::sensor2_ok);
  EXPECT_TRUE(out.status & status::saturated);
}

TEST_F(Plausibility, StaleAccelerometerIsPredictedThrough) {
  Estimator e(p_, Calibration{});
  converge(e);
  Input in = next();
  in.sensor[1].accel_fresh = false;
  const Output out = e.update(in);
  EXPECT_TRUE(out.status & status::stale);
  EXPECT_TRUE(out.status & status::valid);  // not bad, just not new: the gyro still updates
  EXPECT_NEAR(out.phi, true_phi(), 0.1 * deg);
}

TEST_F(Plausibility, TimeGoingBackwardsIsFlagged) {
  Estimator e(p_, Calibration{});
  converge(e);
  Input in = next();
  in.edge_time_ns -= 2 * test::period_ns;
  const Output out = e.update(in);
  EXPECT_TRUE(out.status & status::implausible);
  EXPECT_FALSE(out.status & status::valid);
}

TEST_F(Plausibility, FirstStartNeedsTheFullWarmUp) {
  Estimator e(p_, Calibration{});
  for (uint32_t i = 0; i + 1 < p_.warmup_samples; ++i) {
    const Output out = e.update(next());
    ASSERT_FALSE(out.status & status::valid) << "sample " << i;
    ASSERT_TRUE(out.status & status::warming_up);
  }
  EXPECT_TRUE(e.update(next()).status & status::valid);
}

TEST_F(Plausibility, RunOfBadSamplesRestartsWithWarmUp) {
  Estimator e(p_, Calibration{});
  converge(e);
  for (uint32_t i = 0; i <= p_.max_bad_samples; ++i) {
    Input in = next();
    in.sensor[0].ok = false;
    EXPECT_FALSE(e.update(in).status & status::valid);
  }
  // Good data again: not valid until rewarmup_samples good samples have passed (the learnt
  // gyro bias survives a restart; only the very first start needs all warmup_samples).
  ASSERT_LT(p_.rewarmup_samples, p_.warmup_samples);
  for (uint32_t i = 0; i + 1 < p_.rewarmup_samples; ++i) {
    const Output out = e.update(next());
    ASSERT_FALSE(out.status & status::valid) << "sample " << i;
    ASSERT_TRUE(out.status & status::warming_up);
  }
  const Output out = e.update(next());
  EXPECT_TRUE(out.status & status::valid);
  EXPECT_FALSE(out.status & status::warming_up);
}

// Keep a learnt gyro bias rather than re-learning it at every start.
TEST_F(Plausibility, RestartKeepsTheLearntGyroBias) {
  Estimator e(p_, Calibration{});
  auto biased = [&] {
    Input in = next();
    for (auto& sensor : in.sensor) sensor.gyro_rad_s[2] += 0.01;  // rad/s residual bias
    return in;
  };
  Output out;
  for (int i = 0; i < 600; ++i) out = e.update(biased());
  EXPECT_NEAR(out.gyro_bias_rad_s, -0.01, 0.001);  // of phi_dot = −omega_z
  for (uint32_t i = 0; i <= p_.max_bad_samples; ++i) {
    Input in = biased();
    in.sensor[1].ok = false;
    e.update(in);
  }
  do {
    out = e.update(biased());
  } while (!(out.status & status::valid));
  EXPECT_NEAR(out.gyro_bias_rad_s, -0.01, 0.001);
  EXPECT_NEAR(out.phi_dot, motion_.at((k_ - 1) * 0.005).phi_dot, 0.005);
}

TEST(FusedRestart, KeepsTheBiasVariance) {
  const Params p;
  FusedFilter f(p);
  FusedMeasurement m;
  m.has_accel = true;
  m.gyro_count = 2;
  f.initialise(m);
  const double initial = f.covariance()(fused::gyro_bias, fused::gyro_bias);
  EXPECT_DOUBLE_EQ(initial, p.initial_gyro_bias_sigma_rad_s * p.initial_gyro_bias_sigma_rad_s);
  for (int k = 0; k < 2000; ++k) {
    f.predict(p.nominal_period_s);
    const CorrectResult r = f.correct(m, Excuse::none);
    ASSERT_FALSE(r.accel_rejected || r.gyro_rejected);
  }
  const double learnt = f.covariance()(fused::gyro_bias, fused::gyro_bias);
  EXPECT_LT(learnt, initial / 100);
  f.initialise(m);
  EXPECT_DOUBLE_EQ(f.covariance()(fused::gyro_bias, fused::gyro_bias), learnt);
}

TEST_F(Plausibility, LongGapRestarts) {
  Estimator e(p_, Calibration{});
  converge(e);
  k_ += 20;  // 100 ms without an edge (> max_gap_s = 50 ms)
  const Output out = e.update(next());
  EXPECT_TRUE(out.status & status::warming_up);
  EXPECT_FALSE(out.status & status::valid);
}

TEST_F(Plausibility, ShortGapIsBridged) {
  Estimator e(p_, Calibration{});
  converge(e);
  k_ += 2;  // two lost edges: dt = 15 ms
  const Output out = e.update(next());
  EXPECT_TRUE(out.status & status::valid);
  EXPECT_NEAR(out.phi, true_phi(), 0.1 * deg);
}

}  // namespace
}  // namespace cubed::estimator
