// End to end, as an operator would run it: cube-sim --config poses_sim.toml simulates the seven
// poses (−45 … 45°, seed §2.1) of chips with known errors and mixed mountings, a rocked
// recording comes from the simulator library, and the cubecal binary fits them. The fitted
// file must load with the service's own config loader, recover the simulated errors, and
// bring the angle error far under the seed's 1° — also on poses the fit never saw.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "angle_error.hpp"
#include "command.hpp"
#include "config/config.hpp"
#include "estimator/two_accel_geometry.hpp"
#include "raw_samples.hpp"
#include "rocking_log.hpp"

namespace {

using namespace cubed;
using test::CommandRun;
using test::read_text;
const auto run = test::run_command;
namespace fs = std::filesystem;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::array<int, 7> kPoses = {-45, -30, -15, 0, 15, 30, 45};
constexpr std::array<int, 3> kValidation = {-40, -20, 20};

// ctest sets both (cmake/cubed_test.cmake); say so when run by hand without them.
std::string env(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr) throw std::runtime_error(std::string(name) + " is not set: run the test through ctest");
  return v;
}


class CubecalEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string source = env("CUBED_SOURCE_DIR");
    const std::string binary = env("CUBED_BINARY_DIR");
    config_path_ = source + "/tests/cubecal/poses_sim.toml";
    cube_sim_ = binary + "/service/sim/cube-sim";
    cubecal_ = binary + "/clients/cubecal/cubecal";
    dir_ = fs::temp_directory_path() / ("cubecal_e2e_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    cfg_ = config::load_config(config_path_);
    // One seed per pose: independent noise in each, as in separate recordings. No turn-on
    // bias in this config, so the truth stays the same constant offsets throughout.
    uint64_t seed = 1;
    for (int deg : kPoses) simulate(deg, seed++);
    for (int deg : kValidation) simulate(deg, seed++);
    rocking_ = cubecal::testing::write_rocking_log(cfg_, 10.0, 0.5, 20.0, 99, (dir_ / "motion.csv").string());
    std::string cmd = cubecal_ + " fit --config " + config_path_;
    for (int deg : kPoses) cmd += " --pose=" + std::to_string(deg) + ":" + pose_path(deg);
    cmd += " --motion " + (dir_ / "motion.csv").string() + " --out " + (dir_ / "cal.toml").string() + " --plot " +
           (dir_ / "fit.svg").string();
    fit_ = run(cmd);
    if (fit_.status == 0) {
      fitted_ = config::parse_config(read_text(config_path_) + "\n" + read_text(dir_ / "cal.toml"), "merged.toml");
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string pose_path(int deg) { return (dir_ / ("pose_" + std::to_string(deg) + ".csv")).string(); }
  static void simulate(int deg, uint64_t seed) {
    const CommandRun r = run(cube_sim_ + " --config " + config_path_ + " --scenario static:" + std::to_string(deg) +
                      " --seed " + std::to_string(seed) + " --duration 50 --out " + pose_path(deg) + " --truth " +
                      (dir_ / "truth.csv").string());
    ASSERT_EQ(r.status, 0) << r.output;
  }

  static inline std::string config_path_, cube_sim_, cubecal_;
  static inline fs::path dir_;
  static inline config::Config cfg_, fitted_;
  static inline CommandRun fit_;
  static inline cubecal::testing::RockingStats rocking_;
};

TEST_F(CubecalEndToEnd, FitSucceedsAndReportsEverySection) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  std::cout << fit_.output;  // the figures, for the CI log
  for (const char* section : {"Raw values per pose", "Fit per axis", "Residual per pose", "Gyro z from the motion",
                              "Angle estimate", "z axes not determined"}) {
    EXPECT_NE(fit_.output.find(section), std::string::npos) << section << "\n" << fit_.output;
  }
  // The rocked recording is the gentle motion the docs ask for, not a fall.
  EXPECT_GT(rocking_.phi_max_deg - rocking_.phi_min_deg, 18.0);
  EXPECT_LT(rocking_.max_phi_dot_rad_s, 1.5);
}

// Bounds: each pose mean carries 2 mg/√10000 = 0.02 mg of noise, and the targets use a Θ read
// from the uncorrected z axis (≈ 2° against the true 1.5°: cos differs by 2.7e-4). So 5e-4 on
// the scale and 0.5 mg on the offset hold with margin; the simulated errors are 3–6 % and
// 25–40 mg, a hundred times larger.
TEST_F(CubecalEndToEnd, RecoversTheSimulatedAccelerometerErrorsAndSigns) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const double mg = cfg_.sensors.standard_gravity_m_s2 / 1000.0;
  for (std::size_t s = 0; s < 2; ++s) {
    const sim::ChipModelParams& chip = cfg_.sensors.chips[s];
    const estimator::TriadCalibration& accel = fitted_.calibration.sensor[s].accel;
    for (std::size_t a = 0; a < 2; ++a) {
      SCOPED_TRACE("sensor" + std::to_string(s + 1) + " axis " + "xy"[a]);
      const double scale = 1.0 / (1.0 + chip.accel_gain_error[a]);
      EXPECT_EQ(accel.axis[a].sign, chip.axis_sign[a]);
      EXPECT_NEAR(accel.axis[a].scale, scale, 5e-4);
      EXPECT_NEAR(accel.axis[a].offset, -chip.accel_offset_mg[a] * mg * scale, 0.5 * mg);
    }
    // z: not determined by in-plane poses; sign from the rotation rule, identity otherwise.
    EXPECT_EQ(accel.axis[2].sign, chip.axis_sign[2]);
    EXPECT_EQ(accel.axis[2].scale, 1.0);
    EXPECT_EQ(accel.axis[2].offset, 0.0);
  }
}

// Gyro offsets: 0.2 dps noise over 70,000 samples is 1e-3 dps; the z scale from 20 s of
// rocking has a standard error of ~0.2 % (the report prints it), the bound is 1 %.
TEST_F(CubecalEndToEnd, RecoversTheGyroOffsetsAndTheZSignAndScaleFromMotion) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  constexpr double kDps = std::numbers::pi / 180.0;
  for (std::size_t s = 0; s < 2; ++s) {
    SCOPED_TRACE("sensor" + std::to_string(s + 1));
    const sim::ChipModelParams& chip = cfg_.sensors.chips[s];
    const estimator::TriadCalibration& gyro = fitted_.calibration.sensor[s].gyro;
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_EQ(gyro.axis[a].sign, chip.axis_sign[a]);
      EXPECT_NEAR(gyro.axis[a].offset, -chip.gyro_zero_rate_dps[a] * kDps, 0.01 * kDps);
    }
    const double scale_z = 1.0 / (1.0 + chip.gyro_gain_error[2]);
    EXPECT_EQ(gyro.axis[2].sign, chip.axis_sign[2]);
    EXPECT_NEAR(gyro.axis[2].scale, scale_z, 0.01);
    EXPECT_NEAR(gyro.axis[2].offset, -scale_z * chip.gyro_zero_rate_dps[2] * kDps, 0.01 * kDps);
  }
}

// The seed reached "below 1°" (§2.4). Here the mean error per pose must be below 0.02°, on the
// fitted poses and on three the fit never saw; without the fit (datasheet, signs only) the
// simulated errors give several degrees, so the check has something to catch.
TEST_F(CubecalEndToEnd, AngleErrorAfterCalibrationIsFarBelowTheSeeds) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const double mu = estimator::geometry::mu(cfg_.estimator.r1_m, cfg_.estimator.r2_m);
  const estimator::Calibration before = cubecal::signs_only(fitted_.calibration);
  double worst_before = 0;
  std::vector<int> all(kPoses.begin(), kPoses.end());
  all.insert(all.end(), kValidation.begin(), kValidation.end());
  for (int deg : all) {
    SCOPED_TRACE("pose " + std::to_string(deg) + " deg");
    const auto samples = cubecal::read_raw_samples(pose_path(deg));
    const cubecal::AngleError after = cubecal::angle_error(samples, fitted_.calibration, mu, deg * kDegToRad);
    const cubecal::AngleError raw = cubecal::angle_error(samples, before, mu, deg * kDegToRad);
    EXPECT_LT(std::fabs(after.mean_deg), 0.02);
    // The n = 5 moving average lowers the spread (seed §2.5) by about √5 for white noise.
    EXPECT_LT(after.ma5_stddev_deg, 0.6 * after.stddev_deg);
    EXPECT_NEAR(after.ma5_mean_deg, after.mean_deg, 0.01);
    worst_before = std::max(worst_before, std::fabs(raw.mean_deg));
  }
  EXPECT_GT(worst_before, 1.0);
}

TEST_F(CubecalEndToEnd, WritesThePlotWithBothFigures) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const std::string svg = read_text(dir_ / "fit.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("fig. 2.2"), std::string::npos);
  EXPECT_NE(svg.find("fig. 2.4"), std::string::npos);
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(circles, 4 * kPoses.size() + 3 * kPoses.size());  // 4 axes' means + 3 error series
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST_F(CubecalEndToEnd, RefusesTwoPosesWithAClearMessage) {
  const CommandRun r = run(cubecal_ + " fit --config " + config_path_ + " --pose=-45:" + pose_path(-45) +
                    " --pose=45:" + pose_path(45) + " --pose=45:" + pose_path(45) + " --out " +
                    (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("2 distinct pose angle(s)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "never.toml"));
}

TEST_F(CubecalEndToEnd, RefusesAMotionRecordingThatHardlyMoves) {
  const CommandRun r = run(cubecal_ + " fit --config " + config_path_ + " --pose=-45:" + pose_path(-45) + " --pose=0:" +
                    pose_path(0) + " --pose=45:" + pose_path(45) + " --motion " + pose_path(15) + " --out " +
                    (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("the cube moved only"), std::string::npos) << r.output;
}

TEST_F(CubecalEndToEnd, RefusesAMalformedPoseArgument) {
  const CommandRun r = run(cubecal_ + " fit --config " + config_path_ + " --pose=abc:" + pose_path(0) + " --out " +
                    (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("expected an angle in degrees"), std::string::npos) << r.output;
}

}  // namespace
