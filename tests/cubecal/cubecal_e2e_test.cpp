// End to end, as an operator would run it: cube-sim --config poses_sim.toml simulates the seven
// poses (−45 … 45°, docs/physics.md §7) of chips with known errors and mixed mountings and the
// cube lying on its two large faces (face:z-up, face:z-down), a rocked recording comes from the
// simulator library, and the cubecal binary fits them. The fitted file must load with the
// service's own config loader, recover the simulated errors, bring the angle error far under
// the commissioning report's 1° — also on poses the fit never saw — and, with the faces, give
// the estimator the true print tilt Θ (cube-replay on the poses); without the faces Θ is off by
// the z offsets.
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

#include <cubed/shm/layout.hpp>

#include "angle_error.hpp"
#include "command.hpp"
#include "config/config.hpp"
#include "estimator/two_accel_geometry.hpp"
#include "logfmt/state_log.hpp"
#include "raw_samples.hpp"
#include "rocking_log.hpp"
#include "sim/sim_config.hpp"

namespace {

using namespace cubed;
using test::CommandRun;
using test::read_text;
const auto run = test::run_command;
namespace fs = std::filesystem;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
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
    cube_sim_ = binary + "/sim/cube-sim";
    cubecal_ = binary + "/clients/cubecal/cubecal";
    cube_replay_ = binary + "/offline/cube-replay";
    dir_ = fs::temp_directory_path() / ("cubecal_e2e_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    cfg_ = config::load_config(config_path_);
    sim_ = sim::read_sim_config(cfg_);
    // One seed per pose: independent noise in each, as in separate recordings. No turn-on
    // bias in this config, so the truth stays the same constant offsets throughout.
    uint64_t seed = 1;
    for (int deg : kPoses) simulate(deg, seed++);
    for (int deg : kValidation) simulate(deg, seed++);
    for (const char* face : {"z-up", "z-down"}) simulate_face(face, seed++);
    rocking_ = cubecal::testing::write_rocking_log(cfg_, 10.0, 0.5, 20.0, 99, (dir_ / "motion.csv").string());
    std::string cmd = cubecal_ + " fit --config " + config_path_;
    for (int deg : kPoses) cmd += " --pose=" + std::to_string(deg) + ":" + pose_path(deg);
    cmd += " --motion " + (dir_ / "motion.csv").string();
    // Without the faces (as before the z calibration existed), then with them.
    fit_args_ = cmd.substr(cmd.find(" --pose")) + faces_args();
    fit_no_faces_ = run(cmd + " --out " + (dir_ / "cal_no_faces.toml").string());
    fit_ = run(cmd + faces_args() + " --out " + (dir_ / "cal.toml").string() + " --plot " + (dir_ / "fit.svg").string());
    if (fit_.status == 0) fitted_ = merged("cal.toml");
    if (fit_no_faces_.status == 0) fitted_no_faces_ = merged("cal_no_faces.toml");
  }
  // The config with the fitted sections pasted in, written for cube-replay and parsed by the
  // service's loader.
  static config::Config merged(const std::string& cal) {
    const std::string text = read_text(config_path_) + "\n" + read_text(dir_ / cal);
    std::ofstream(dir_ / ("merged_" + cal)) << text;
    return config::parse_config(text, "merged_" + cal);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string pose_path(int deg) { return (dir_ / ("pose_" + std::to_string(deg) + ".csv")).string(); }
  static std::string truth_path(int deg) { return (dir_ / ("truth_" + std::to_string(deg) + ".csv")).string(); }
  static std::string face_path(const std::string& face) { return (dir_ / ("face_" + face + ".csv")).string(); }
  static std::string faces_args() {
    return " --face=z-up:" + face_path("z-up") + " --face=z-down:" + face_path("z-down");
  }
  static void simulate(int deg, uint64_t seed) {
    const CommandRun r = run(cube_sim_ + " --config " + config_path_ + " --scenario static:" + std::to_string(deg) +
                      " --seed " + std::to_string(seed) + " --duration 50 --out " + pose_path(deg) + " --truth " +
                      truth_path(deg));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void simulate_face(const std::string& face, uint64_t seed) {
    const CommandRun r = run(cube_sim_ + " --config " + config_path_ + " --scenario face:" + face + " --seed " +
                             std::to_string(seed) + " --duration 50 --out " + face_path(face) + " --truth " +
                             (dir_ / ("truth_" + face + ".csv")).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  // Mean of a state log's theta column, over the valid rows for an estimate (a status column).
  static double mean_theta(const std::string& path, bool estimate) {
    std::ifstream in(path);
    logfmt::StateLogReader reader(in, path);
    logfmt::StateRow row;
    double sum = 0;
    std::size_t n = 0;
    while (reader.next(row)) {
      if (estimate && (static_cast<uint32_t>(reader.extra("status")) & shm::kValid) == 0) continue;
      sum += row.theta;
      ++n;
    }
    return n ? sum / static_cast<double>(n) : std::nan("");
  }
  // Θ as cubed would publish it with the calibration `cal` pasted in: cube-replay (fused mode,
  // the service's estimator path) over the pose's raw log, the mean of its valid theta.
  static double replayed_theta_deg(const std::string& cal, int deg) {
    const std::string est = (dir_ / ("est_" + cal + "_" + std::to_string(deg) + ".csv")).string();
    const CommandRun r = run(cube_replay_ + " --config " + (dir_ / ("merged_" + cal)).string() + " --in " +
                             pose_path(deg) + " --out " + est + " --mode fused");
    EXPECT_EQ(r.status, 0) << r.output;
    return mean_theta(est, true) * kRadToDeg;
  }

  static inline std::string config_path_, cube_sim_, cubecal_, cube_replay_, fit_args_;
  static inline fs::path dir_;
  static inline config::Config cfg_, fitted_, fitted_no_faces_;
  static inline sim::SimConfig sim_;
  static inline CommandRun fit_, fit_no_faces_;
  static inline cubecal::testing::RockingStats rocking_;
};

TEST_F(CubecalEndToEnd, FitSucceedsAndReportsEverySection) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  std::cout << fit_.output;  // the figures, for the CI log
  for (const char* section : {"Raw values per pose", "Fit per axis", "Accelerometer z from the faces",
                              "The faces read with the whole calibration", "Residual per pose",
                              "Gyro z from the motion", "Angle estimate", "Theta (print tilt)",
                              "calibrated, the z axes from the faces"}) {
    EXPECT_NE(fit_.output.find(section), std::string::npos) << section << "\n" << fit_.output;
  }
  EXPECT_EQ(fit_.output.find("UNCALIBRATED"), std::string::npos) << fit_.output;
  EXPECT_NE(read_text(dir_ / "cal.toml").find("fitted from the two face recordings"), std::string::npos);
  // The rocked recording is the gentle motion the docs ask for, not a fall.
  EXPECT_GT(rocking_.phi_max_deg - rocking_.phi_min_deg, 18.0);
  EXPECT_LT(rocking_.max_phi_dot_rad_s, 1.5);
}

// Bounds: each pose mean carries 2 mg/√10000 = 0.02 mg of noise, and the targets' cos Θ uses
// the calibrated Θ. So 5e-4 on the scale and 0.5 mg on the offset hold with margin; the
// simulated errors are 1–6 % and 20–40 mg, a hundred times larger.
TEST_F(CubecalEndToEnd, RecoversTheSimulatedAccelerometerErrorsAndSigns) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const double mg = sim_.sensors.standard_gravity_m_s2 / 1000.0;
  for (std::size_t s = 0; s < 2; ++s) {
    const sim::ChipModelParams& chip = sim_.sensors.chips[s];
    const estimator::TriadCalibration& accel = fitted_.calibration.sensor[s].accel;
    for (std::size_t a = 0; a < 2; ++a) {
      SCOPED_TRACE("sensor" + std::to_string(s + 1) + " axis " + "xy"[a]);
      const double scale = 1.0 / (1.0 + chip.accel_gain_error[a]);
      EXPECT_EQ(accel.axis[a].sign, chip.axis_sign[a]);
      EXPECT_NEAR(accel.axis[a].scale, scale, 5e-4);
      EXPECT_NEAR(accel.axis[a].offset, -chip.accel_offset_mg[a] * mg * scale, 0.5 * mg);
    }
    // z from the two faces: the same bounds (each face mean also carries 0.02 mg of noise).
    SCOPED_TRACE("sensor" + std::to_string(s + 1) + " axis z");
    const double scale_z = 1.0 / (1.0 + chip.accel_gain_error[2]);
    EXPECT_EQ(accel.axis[2].sign, chip.axis_sign[2]);
    EXPECT_NEAR(accel.axis[2].scale, scale_z, 5e-4);
    EXPECT_NEAR(accel.axis[2].offset, -chip.accel_offset_mg[2] * mg * scale_z, 0.5 * mg);
    // Without the faces z is not determined: the sign from the rotation rule, identity otherwise.
    const estimator::AxisCalibration& z = fitted_no_faces_.calibration.sensor[s].accel.axis[2];
    EXPECT_EQ(z.sign, chip.axis_sign[2]);
    EXPECT_EQ(z.scale, 1.0);
    EXPECT_EQ(z.offset, 0.0);
  }
}

// The faces read with the whole calibration: x and y must be 0 (the in-plane offsets, fitted
// from the poses alone, checked on recordings they never saw), z exactly ±g.
TEST_F(CubecalEndToEnd, TheFacesReadGravityAlongZOnlyAfterCalibration) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const double mg = sim_.sensors.standard_gravity_m_s2 / 1000.0;
  for (const char* face : {"z-up", "z-down"}) {
    const auto samples = cubecal::read_raw_samples(face_path(face));
    for (std::size_t s = 0; s < 2; ++s) {
      SCOPED_TRACE(std::string(face) + " sensor" + std::to_string(s + 1));
      estimator::Vec3 mean{};
      for (const estimator::Input& in : samples) {
        const estimator::Vec3 f = estimator::apply(fitted_.calibration.sensor[s].accel, in.sensor[s].accel_mps2);
        for (std::size_t a = 0; a < 3; ++a) mean[a] += f[a] / static_cast<double>(samples.size());
      }
      EXPECT_NEAR(mean[0], 0.0, 0.5 * mg);
      EXPECT_NEAR(mean[1], 0.0, 0.5 * mg);
      EXPECT_NEAR(mean[2], (std::string(face) == "z-up" ? 1 : -1) * cfg_.estimator.g_mps2, 0.1 * mg);
    }
  }
}

// The point of the face poses: Θ as the estimator computes it (theta_from_g of G = f1 − mu·f2,
// here from the calibration applied to every sample, and as cube-replay publishes it) within
// 0.2° of the simulator's true Θ on every pose, fitted or not. Without the faces the z offsets
// (+20 and −20 mg) read as tilt: several degrees off, so the check has something to catch.
TEST_F(CubecalEndToEnd, ThetaFromTheCalibratedEstimatorIsTheTruePrintTilt) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  ASSERT_EQ(fit_no_faces_.status, 0) << fit_no_faces_.output;
  const double mu = estimator::geometry::mu(cfg_.estimator.r1_m, cfg_.estimator.r2_m);
  std::vector<int> all(kPoses.begin(), kPoses.end());
  all.insert(all.end(), kValidation.begin(), kValidation.end());
  double worst_after = 0, worst_before = 0, worst_replay_after = 0, worst_replay_before = 0;
  for (int deg : all) {
    SCOPED_TRACE("pose " + std::to_string(deg) + " deg");
    const double truth_deg = mean_theta(truth_path(deg), false) * kRadToDeg;
    EXPECT_NEAR(truth_deg, sim_.plant.theta_deg, 1e-9);
    const auto samples = cubecal::read_raw_samples(pose_path(deg));
    auto theta_deg = [&](const estimator::Calibration& cal) {
      double sum = 0;
      for (const estimator::Input& in : samples) {
        const estimator::Vec3 f1 = estimator::apply(cal.sensor[0].accel, in.sensor[0].accel_mps2);
        const estimator::Vec3 f2 = estimator::apply(cal.sensor[1].accel, in.sensor[1].accel_mps2);
        sum += estimator::geometry::theta_from_g(estimator::geometry::gravity_difference(f1, f2, mu), mu);
      }
      return sum / static_cast<double>(samples.size()) * kRadToDeg;
    };
    const double after = theta_deg(fitted_.calibration) - truth_deg;
    const double before = theta_deg(fitted_no_faces_.calibration) - truth_deg;
    EXPECT_LT(std::fabs(after), 0.2);
    worst_after = std::max(worst_after, std::fabs(after));
    worst_before = std::max(worst_before, std::fabs(before));
    if (deg == -45 || deg == 0 || deg == 20) {  // the real estimator, on a fitted and an unseen pose
      const double replay_after = replayed_theta_deg("cal.toml", deg) - truth_deg;
      const double replay_before = replayed_theta_deg("cal_no_faces.toml", deg) - truth_deg;
      EXPECT_LT(std::fabs(replay_after), 0.2);
      worst_replay_after = std::max(worst_replay_after, std::fabs(replay_after));
      worst_replay_before = std::max(worst_replay_before, std::fabs(replay_before));
    }
  }
  std::cout << "theta error, largest over the poses (deg): without the faces " << worst_before << " (cube-replay "
            << worst_replay_before << "), with them " << worst_after << " (cube-replay " << worst_replay_after
            << ")\n";
  EXPECT_GT(worst_before, 1.0);
  EXPECT_GT(worst_replay_before, 1.0);
}

TEST_F(CubecalEndToEnd, WithoutTheFacesTheReportSaysThetaIsUncalibratedAndHowToFixIt) {
  ASSERT_EQ(fit_no_faces_.status, 0) << fit_no_faces_.output;
  for (const char* text : {"Accelerometer z: NOT calibrated", "UNCALIBRATED", "cubecal record --face z-up",
                           "cubecal record --face z-down", "--face=z-up:", "z axes not determined"}) {
    EXPECT_NE(fit_no_faces_.output.find(text), std::string::npos) << text << "\n" << fit_no_faces_.output;
  }
  EXPECT_NE(read_text(dir_ / "cal_no_faces.toml").find("theta stays uncalibrated"), std::string::npos);
}

TEST_F(CubecalEndToEnd, RefusesOneFaceOnlyNamingTheFile) {
  std::string cmd = cubecal_ + " fit --config " + config_path_;
  for (int deg : kPoses) cmd += " --pose=" + std::to_string(deg) + ":" + pose_path(deg);
  const CommandRun r = run(cmd + " --face=z-up:" + face_path("z-up") + " --out " + (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("only the z-up face is given (" + face_path("z-up") + ")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--face z-down"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "never.toml"));
}

TEST_F(CubecalEndToEnd, RefusesAFaceRecordingOfACubeNotLyingOnAFace) {
  std::string cmd = cubecal_ + " fit --config " + config_path_;
  for (int deg : kPoses) cmd += " --pose=" + std::to_string(deg) + ":" + pose_path(deg);
  // A pose about the pivot handed over as the z-down face.
  const CommandRun r = run(cmd + " --face=z-up:" + face_path("z-up") + " --face=z-down:" + pose_path(15) + " --out " +
                           (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find(pose_path(15) + ": sensor1 accel reads"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not lying on a large face"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "never.toml"));
}

TEST_F(CubecalEndToEnd, RefusesSwappedFacesNamingTheFilesAndTheSensor) {
  std::string cmd = cubecal_ + " fit --config " + config_path_;
  for (int deg : kPoses) cmd += " --pose=" + std::to_string(deg) + ":" + pose_path(deg);
  const CommandRun r = run(cmd + " --face=z-up:" + face_path("z-down") + " --face=z-down:" + face_path("z-up") +
                           " --out " + (dir_ / "never.toml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("sensor1 accel z: the faces give sign -1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(face_path("z-down") + " as z-up"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("swapped"), std::string::npos) << r.output;
}

// Gyro offsets: 0.2 dps noise over 70,000 samples is 1e-3 dps; the z scale from 20 s of
// rocking has a standard error of ~0.2 % (the report prints it), the bound is 1 %.
TEST_F(CubecalEndToEnd, RecoversTheGyroOffsetsAndTheZSignAndScaleFromMotion) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  constexpr double kDps = std::numbers::pi / 180.0;
  for (std::size_t s = 0; s < 2; ++s) {
    SCOPED_TRACE("sensor" + std::to_string(s + 1));
    const sim::ChipModelParams& chip = sim_.sensors.chips[s];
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

// The commissioning report reached "below 1°" (docs/physics.md §7). Here the mean error per
// pose must be below 0.02°, on the fitted poses and on three the fit never saw; without the fit
// (datasheet, signs only) the simulated errors give several degrees, so the check has something
// to catch.
TEST_F(CubecalEndToEnd, AngleErrorAfterCalibrationIsFarBelowTheReports) {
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
    // The n = 5 moving average lowers the spread (docs/physics.md §7) by about √5 for white noise.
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
  EXPECT_NE(svg.find("Raw mean per pose and fitted line"), std::string::npos);
  EXPECT_NE(svg.find("Angle error per pose"), std::string::npos);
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

// Without --out the fit writes its drop-in beside the config (the operator's /etc/cubed/cubed.toml
// then /etc/cubed/cubed.toml.d/50-calibration.toml), and the service's loader reads the main
// file with it: the same calibration as the --out file pasted in. A second fit replaces it.
TEST_F(CubecalEndToEnd, WithoutOutTheFitWritesTheDropInThatTheLoaderReads) {
  ASSERT_EQ(fit_.status, 0) << fit_.output;
  const fs::path etc = dir_ / "etc";
  fs::create_directories(etc);
  const std::string main = (etc / "cubed.toml").string();
  fs::copy_file(config_path_, main, fs::copy_options::overwrite_existing);
  const std::string dropin = main + ".d/50-calibration.toml";
  for (int round = 0; round < 2; ++round) {
    const CommandRun r = run(cubecal_ + " fit --config " + main + fit_args_);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("Wrote " + dropin + ": `sudo systemctl restart cubed` applies it"), std::string::npos)
        << r.output;
  }
  EXPECT_EQ(fs::status(dropin).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
  std::size_t entries = 0;  // the drop-in only: no temporary left behind
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(main + ".d")) ++entries;
  EXPECT_EQ(entries, 1U);
  const config::Config loaded = config::load_config(main);
  ASSERT_EQ(loaded.files, (std::vector<std::string>{main, dropin}));
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t a = 0; a < 3; ++a) {
      const auto& got = loaded.calibration.sensor[s];
      const auto& want = fitted_.calibration.sensor[s];
      EXPECT_DOUBLE_EQ(got.accel.axis[a].scale, want.accel.axis[a].scale);
      EXPECT_DOUBLE_EQ(got.accel.axis[a].offset, want.accel.axis[a].offset);
      EXPECT_DOUBLE_EQ(got.gyro.axis[a].scale, want.gyro.axis[a].scale);
      EXPECT_DOUBLE_EQ(got.gyro.axis[a].offset, want.gyro.axis[a].offset);
    }
  EXPECT_NE(read_text(dropin).find("A drop-in of " + main), std::string::npos);
}

}  // namespace
