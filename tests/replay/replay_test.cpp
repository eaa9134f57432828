// The replay path against the simulator's truth, against itself, and against decode +
// Estimator called by hand. The logs are made in-process by the simulator library, exactly as
// cube-sim makes them (sensor 1's accelerometer converts at the edges, every other die on its
// own clock with the datasheet-level noise), with config/sim.toml's chips and their errors, so
// the estimator runs with config/sim.toml's calibration, which was fitted to those chips. The
// model mode gets the motor driver's columns as cube-sim writes them (the interval's mean applied
// torque, the wheel speed at the edge, the brake) and config/sim.toml's [estimator.model], the
// simulated plant's values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <cubed/shm/layout.hpp>

#include "config/config.hpp"
#include "logfmt/format_error.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "lsm9ds0/config_table.hpp"
#include "lsm9ds0/decode.hpp"
#include "logfmt/drive_columns.hpp"
#include "offline/drive_input.hpp"
#include "offline/replay_log.hpp"
#include "offline/replay_sample.hpp"
#include "sim/cube_sim.hpp"
#include "sim/raw_sampler.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"

namespace cubed {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr int64_t kStartNs = 10'000'000'000;  // past 2^32 ns, like cube-sim
constexpr int64_t kPeriodNs = 5'000'000;

config::Config sim_config() {
  return config::load_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/sim.toml");
}

struct Logs {
  std::string raw, truth;
  std::string raw_with_drive;  // raw + the drive columns (logfmt/drive_columns.hpp), as cube-sim
  std::vector<logfmt::DriveRow> drive;
};

// Appends the drive columns to every line of a raw log (header included).
std::string with_drive_columns(const std::string& raw, const std::vector<logfmt::DriveRow>& drive) {
  std::istringstream in(raw);
  std::string out, line;
  std::getline(in, line);
  out += line;
  for (std::string_view c : logfmt::kDriveColumns) (out += ',') += c;
  out += '\n';
  for (const logfmt::DriveRow& d : drive) {
    EXPECT_TRUE(std::getline(in, line));
    out += line + logfmt::format_drive(d) + '\n';
  }
  return out;
}

Logs simulate(const std::string& scenario, double seconds) {
  const config::Config cfg = sim_config();
  // sim.toml's chips exactly (noise, clocks, radii, mounting, offsets, gain errors, its seed's
  // bias draws): its [calibration] was fitted to these chips.
  const sim::SimConfig simulated = sim::read_sim_config(cfg);
  const sim::SensorModelParams& sensors = simulated.sensors;
  const sim::Plant scratch(simulated.plant);
  sim::CubeSimulator sim(simulated.plant, sensors, sim::parse_scenario(scenario, scratch, sensors.seed));
  sim.anchor(kStartNs);
  std::ostringstream raw_out, truth_out;
  logfmt::RawLogWriter raw(raw_out);
  logfmt::StateLogWriter truth(truth_out);
  sim::RawSampler sampler(200.0, 190.0);  // CTRL_REG1_G: no 200 Hz
  std::vector<logfmt::DriveRow> drive;
  const auto edges = static_cast<int64_t>(seconds * 1e9 / kPeriodNs);
  for (int64_t k = 1; k <= edges; ++k) {
    const int64_t edge_ns = kStartNs + k * kPeriodNs;
    raw.write(sampler.sample(sim, edge_ns));
    const sim::Truth t = sim.truth_at(edge_ns);
    truth.write({t.t_ns, t.phi, t.phi_dot, t.phi_ddot, t.theta});
    const sim::DriveTotals interval = sim.take_drive_totals();
    drive.push_back({t.wheel_speed, interval.motor_torque_sum_nm / static_cast<double>(interval.substeps),
                     interval.braked_substeps > 0, true});
  }
  return {raw_out.str(), truth_out.str(), with_drive_columns(raw_out.str(), drive), drive};
}

std::string replay(const std::string& raw, estimator::Mode mode, replay::ReplaySummary* summary = nullptr) {
  config::Config cfg = sim_config();
  cfg.estimator.mode = mode;
  std::istringstream in(raw);
  std::ostringstream out;
  const replay::ReplaySummary s = replay::replay_log(in, "sim.raw.csv", out, cfg.estimator, cfg.calibration);
  if (summary) *summary = s;
  return out.str();
}

struct Errors {
  double phi_rms = 0, phi_max = 0, phi_dot_rms = 0, phi_ddot_rms = 0;
  std::size_t valid = 0, rows = 0;
};

// Over the samples the replay marked valid.
Errors compare(const std::string& estimate, const std::string& truth) {
  std::istringstream e_in(estimate), t_in(truth);
  logfmt::StateLogReader e(e_in, "est"), t(t_in, "truth");
  logfmt::StateRow er, tr;
  Errors x;
  double phi2 = 0, dot2 = 0, ddot2 = 0;
  while (e.next(er)) {
    EXPECT_TRUE(t.next(tr));
    EXPECT_EQ(er.t_ns, tr.t_ns);
    ++x.rows;
    if (!(static_cast<uint32_t>(e.extra("status")) & shm::kValid)) continue;
    ++x.valid;
    phi2 += (er.phi - tr.phi) * (er.phi - tr.phi);
    x.phi_max = std::max(x.phi_max, std::fabs(er.phi - tr.phi) * kDeg);
    dot2 += (er.phi_dot - tr.phi_dot) * (er.phi_dot - tr.phi_dot);
    ddot2 += (er.phi_ddot - tr.phi_ddot) * (er.phi_ddot - tr.phi_ddot);
  }
  const double n = static_cast<double>(std::max<std::size_t>(x.valid, 1));
  x.phi_rms = std::sqrt(phi2 / n) * kDeg;
  x.phi_dot_rms = std::sqrt(dot2 / n) * kDeg;
  x.phi_ddot_rms = std::sqrt(ddot2 / n);
  return x;
}

TEST(Replay, FusedModeReproducesTheSimulatorsTruth) {
  const Logs logs = simulate("balance", 4.0);
  const Errors x = compare(replay(logs.raw, estimator::Mode::fused), logs.truth);
  std::printf("fused, 4 s balance: %zu/%zu valid, phi rms %.3f max %.3f deg, phi_dot rms %.2f deg/s, phi_ddot rms %.2f rad/s^2\n",
              x.valid, x.rows, x.phi_rms, x.phi_max, x.phi_dot_rms, x.phi_ddot_rms);
  EXPECT_EQ(x.rows, 800u);
  // All but the warm-up (estimator.warmup_samples = 40) and the odd gated sample after a tap.
  EXPECT_GT(x.valid, 700u);
  // Bounds with margin over what the filter reaches now (0.26°, 1.0°, 2.4 °/s, 0.65 rad/s²), almost
  // all of it in the transients after the taps at 1.5 s and 3 s (make accuracy separates them);
  // a sign error, a lost calibration or a sample of delay breaks them.
  EXPECT_LT(x.phi_rms, 0.4) << "deg";
  EXPECT_LT(x.phi_max, 1.5) << "deg";
  EXPECT_LT(x.phi_dot_rms, 5.0) << "deg/s";
  EXPECT_LT(x.phi_ddot_rms, 1.5) << "rad/s^2";
}

TEST(Replay, BaselineModeStaysWithinTheReportsAccuracy) {
  const Logs logs = simulate("balance", 4.0);
  const Errors x = compare(replay(logs.raw, estimator::Mode::baseline), logs.truth);
  std::printf("baseline, 4 s balance: %zu/%zu valid, phi rms %.3f max %.3f deg\n", x.valid, x.rows, x.phi_rms, x.phi_max);
  EXPECT_GT(x.valid, 700u);
  EXPECT_LT(x.phi_max, 1.0) << "deg: docs/physics.md §7, angle error below 1° after calibration";
}

TEST(Replay, SameLogTwiceGivesByteIdenticalOutput) {
  const Logs logs = simulate("balance", 2.0);
  const std::string first = replay(logs.raw, estimator::Mode::fused);
  EXPECT_EQ(first, replay(logs.raw, estimator::Mode::fused));
  EXPECT_GT(first.size(), 400u * 20u);
}

class ReplayGlue : public ::testing::TestWithParam<estimator::Mode> {};

TEST_P(ReplayGlue, EqualsDecodeAndEstimatorByHand) {
  const Logs logs = simulate("balance", 2.0);
  config::Config cfg = sim_config();
  cfg.estimator.mode = GetParam();
  estimator::Estimator through_glue(cfg.estimator, cfg.calibration);
  estimator::Estimator by_hand(cfg.estimator, cfg.calibration);
  std::istringstream in(logs.raw_with_drive);
  logfmt::RawLogReader reader(in, "sim.raw.csv");
  logfmt::RawRow row;
  std::size_t rows = 0, valid = 0;
  while (reader.next(row)) {
    pipeline::RawRegisters raw;
    pipeline::RawFreshness flags;
    estimator::Input input;
    input.edge_time_ns = row.t_ns;
    for (int s = 0; s < 2; ++s) {
      const auto su = static_cast<std::size_t>(s);
      estimator::SensorInput& si = input.sensor[su];
      for (std::size_t a = 0; a < 3; ++a) {
        raw[s][a] = row.accel[su][a];
        raw[s][3 + a] = row.gyro[su][a];
        si.accel_mps2[a] = lsm9ds0::accel_mps2_from_raw(row.accel[su][a]);
        si.gyro_rad_s[a] = lsm9ds0::gyro_rad_s_from_raw(row.gyro[su][a]);
      }
      flags.accel_fresh[s] = si.accel_fresh = row.fresh[su][0];
      flags.gyro_fresh[s] = si.gyro_fresh = row.fresh[su][1];
      si.saturated = lsm9ds0::is_saturated(row.accel[su]) || lsm9ds0::is_saturated(row.gyro[su]);
      si.ok = true;
      // The dies' sample ages the driver knows from its rate table (config_table.hpp).
      const lsm9ds0::SampleTiming accel = lsm9ds0::sample_timing(static_cast<unsigned>(s), lsm9ds0::Die::accel);
      const lsm9ds0::SampleTiming gyro = lsm9ds0::sample_timing(static_cast<unsigned>(s), lsm9ds0::Die::gyro);
      si.accel_age_s = accel.age_s;
      si.accel_age_spread_s = accel.spread_s;
      si.gyro_age_s = gyro.age_s;
      si.gyro_age_spread_s = gyro.spread_s;
    }
    ASSERT_TRUE(row.drive.has_value());
    const estimator::DriveInput drive{true, logs.drive[rows].wheel_speed_rad_s, logs.drive[rows].motor_torque_nm};
    const replay::ReplayedSample glue = replay::replay_sample(through_glue, raw, flags, row.t_ns, replay::drive_from_row(row.drive));
    const estimator::Output hand = by_hand.update(input, drive);
    ASSERT_EQ(glue.estimate.phi, hand.phi) << "row " << rows;
    ASSERT_EQ(glue.estimate.phi_dot, hand.phi_dot);
    ASSERT_EQ(glue.estimate.phi_ddot, hand.phi_ddot);
    ASSERT_EQ(glue.estimate.theta, hand.theta);
    ASSERT_EQ(glue.estimate.status, hand.status);
    ASSERT_EQ((glue.status & shm::kValid) != 0, (hand.status & estimator::status::valid) != 0);
    valid += (glue.status & shm::kValid) != 0;
    ++rows;
  }
  EXPECT_EQ(rows, 400u);
  EXPECT_GT(valid, 300u);  // the comparison covered converged output, not only warm-up zeros
}

INSTANTIATE_TEST_SUITE_P(AllModes, ReplayGlue,
                         ::testing::Values(estimator::Mode::baseline, estimator::Mode::fused, estimator::Mode::model));

// --- The model mode and the drive columns.

TEST(ReplayDrive, RowToDriveInput) {
  EXPECT_FALSE(pipeline::drive_input(replay::drive_from_row(std::nullopt)).valid) << "no drive columns: no inputs";
  const estimator::DriveInput d = pipeline::drive_input(replay::drive_from_row(logfmt::DriveRow{12.5, -0.25, false, true}));
  EXPECT_TRUE(d.valid);
  EXPECT_EQ(d.wheel_speed_rad_s, 12.5);
  EXPECT_EQ(d.motor_torque_nm, -0.25);
  EXPECT_FALSE(pipeline::drive_input(replay::drive_from_row(logfmt::DriveRow{12.5, -0.25, false, false})).valid) << "not fresh";
  EXPECT_TRUE(pipeline::drive_input(replay::drive_from_row(logfmt::DriveRow{12.5, 0.0, true, true})).valid)
      << "brake: its torque is the model's disturbance";
}

TEST(ReplayDrive, ModelModeWithDriveColumnsIsValidAndPredictsPhiDdot) {
  const Logs logs = simulate("balance", 4.0);
  replay::ReplaySummary summary;
  const std::string model = replay(logs.raw_with_drive, estimator::Mode::model, &summary);
  EXPECT_TRUE(summary.had_drive);
  EXPECT_EQ(summary.drive_valid, 800u) << "balance never brakes";
  EXPECT_EQ(model, replay(logs.raw_with_drive, estimator::Mode::model)) << "deterministic";
  const Errors m = compare(model, logs.truth);
  const Errors f = compare(replay(logs.raw_with_drive, estimator::Mode::fused), logs.truth);
  std::printf("model, 4 s balance: %zu/%zu valid, phi rms %.3f deg, phi_dot rms %.2f deg/s, phi_ddot rms %.2f rad/s^2"
              " (fused %.2f)\n", m.valid, m.rows, m.phi_rms, m.phi_dot_rms, m.phi_ddot_rms, f.phi_ddot_rms);
  EXPECT_GT(m.valid, 700u);  // all but the warm-up and the odd gated sample after a tap
  // Bounds with margin over what it reaches now (0.05°, 0.28 °/s, 0.19 rad/s²; the fused mode
  // 0.12 rad/s², since it follows torque steps within a sample too). A wrong sign or a sample's
  // shift of T_M puts phi_ddot off by the torque's whole effect, several rad/s².
  EXPECT_LT(m.phi_rms, 0.4) << "deg";
  EXPECT_LT(m.phi_dot_rms, 5.0) << "deg/s";
  EXPECT_LT(m.phi_ddot_rms, 0.5) << "rad/s^2";
  EXPECT_LT(m.phi_ddot_rms, 3.0 * f.phi_ddot_rms) << "rad/s^2";
}

TEST(ReplayDrive, ModelModeWithoutDriveColumnsIsNeverValid) {
  const Logs logs = simulate("balance", 2.0);
  replay::ReplaySummary summary;
  const std::string model = replay(logs.raw, estimator::Mode::model, &summary);
  EXPECT_FALSE(summary.had_drive);
  EXPECT_EQ(summary.drive_valid, 0u);
  EXPECT_EQ(summary.valid, 0u) << "estimator.hpp: without the drive inputs the model mode is never valid";
  std::istringstream in(model);
  logfmt::StateLogReader reader(in, "est");
  logfmt::StateRow row;
  std::size_t rows = 0;
  while (reader.next(row)) {
    const auto status = static_cast<uint32_t>(reader.extra("status"));
    EXPECT_FALSE(status & shm::kValid) << "row " << rows;
    EXPECT_TRUE(status & shm::kStale) << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, 400u);
}

// Baseline and fused estimate exactly the same with or without the drive columns; the columns only
// add the status bits the loop publishes from the driver's report (M, and H under the brake).
TEST(ReplayDrive, BaselineAndFusedIgnoreTheDriveColumnsWhichOnlySetTheirStatusBits) {
  const Logs logs = simulate("jumpup", 3.0);  // torque steps and the brake
  constexpr uint32_t kDriveBits = shm::kDriveFresh | shm::kBrakeHolding;
  for (estimator::Mode mode : {estimator::Mode::baseline, estimator::Mode::fused}) {
    std::istringstream without_in(replay(logs.raw, mode)), with_in(replay(logs.raw_with_drive, mode));
    logfmt::StateLogReader without(without_in, "without"), with(with_in, "with");
    logfmt::StateRow a, b;
    std::size_t i = 0, braked = 0;
    while (without.next(a)) {
      ASSERT_TRUE(with.next(b));
      ASSERT_EQ(a.phi, b.phi) << "row " << i;
      ASSERT_EQ(a.phi_dot, b.phi_dot);
      ASSERT_EQ(a.phi_ddot, b.phi_ddot);
      ASSERT_EQ(a.theta, b.theta);
      const auto sa = static_cast<uint32_t>(without.extra("status"));
      const auto sb = static_cast<uint32_t>(with.extra("status"));
      ASSERT_EQ(sa & kDriveBits, 0u);
      ASSERT_EQ(sb & ~kDriveBits, sa) << "row " << i;
      ASSERT_TRUE(sb & shm::kDriveFresh) << "row " << i;
      ASSERT_EQ((sb & shm::kBrakeHolding) != 0, logs.drive[i].brake) << "row " << i;
      braked += logs.drive[i].brake;
      ++i;
    }
    EXPECT_FALSE(with.next(b));
    EXPECT_GT(braked, 5u);
  }
}

// Under the brake the model takes the brake's unmeasured torque as its disturbance, like a tap:
// it is not blinded by the brake, and is valid on about as many jump-up rows as the fused mode.
TEST(ReplayDrive, ModelModeFollowsTheBrakeAsTheFusedModeDoes) {
  const Logs logs = simulate("jumpup", 3.0);
  std::size_t braked = 0;
  for (const logfmt::DriveRow& d : logs.drive) braked += d.brake;
  ASSERT_GT(braked, 5u) << "the jump-up brakes for tens of ms";
  replay::ReplaySummary summary;
  const std::string model = replay(logs.raw_with_drive, estimator::Mode::model, &summary);
  EXPECT_EQ(summary.drive_valid, logs.drive.size()) << "every row's drive is fresh, braked ones too";
  const Errors m = compare(model, logs.truth);
  const Errors f = compare(replay(logs.raw_with_drive, estimator::Mode::fused), logs.truth);
  std::printf("jump-up, %zu rows braked: model %zu valid (phi rms %.3f deg), fused %zu valid (phi rms %.3f deg)\n",
              braked, m.valid, m.phi_rms, f.valid, f.phi_rms);
  EXPECT_GE(m.valid + 10, f.valid) << "the brake does not blind the model mode";
  EXPECT_LT(m.phi_rms, 2.0 * f.phi_rms + 0.05) << "deg, over its valid rows";
}

TEST(Replay, MalformedLogNamesFileLineAndColumn) {
  std::string raw = simulate("static:0", 0.05).raw;  // header + 10 rows
  const std::size_t third_line = raw.find('\n', raw.find('\n', raw.find('\n') + 1) + 1) + 1;
  raw.replace(raw.find(',', third_line) + 1, 1, "x");  // row 3, column s1_ax
  try {
    replay(raw, estimator::Mode::fused);
    FAIL() << "no error";
  } catch (const logfmt::FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sim.raw.csv:4"), std::string::npos) << what;
    EXPECT_NE(what.find("s1_ax"), std::string::npos) << what;
  }
}

TEST(Replay, LogWithoutFreshColumnsReplaysAsAllFresh) {
  std::istringstream in("t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz\n"
                        "10005000000,0,-16393,0,0,0,0,0,-16393,0,0,0,0\n");
  const config::Config cfg = sim_config();
  std::ostringstream out;
  const replay::ReplaySummary s = replay::replay_log(in, "old.csv", out, cfg.estimator, cfg.calibration);
  EXPECT_EQ(s.rows, 1u);
  EXPECT_FALSE(s.had_fresh_flags);
  std::istringstream est(out.str());
  logfmt::StateLogReader reader(est, "est");
  logfmt::StateRow row;
  ASSERT_TRUE(reader.next(row));
  // Upright in chip axes (y reads −1 g through the mounting sign): phi 0, not stale.
  EXPECT_NEAR(row.phi, 0.0, 1e-9);
  EXPECT_FALSE(static_cast<uint32_t>(reader.extra("status")) & shm::kStale);
}

}  // namespace
}  // namespace cubed
