// The static-pose fit of make accuracy (replay/pose_calibration.hpp) with and without the two
// face poses, on config/sim.toml's chips (their z offsets and turn-on biases included) simulated
// by the library exactly as cube-sim writes the logs: with the faces the estimator's theta is
// the plant's print tilt, without them it carries the z offsets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <cubed/shm/layout.hpp>

#include "config/config.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "replay/pose_calibration.hpp"
#include "replay/replay_log.hpp"
#include "sim/cube_sim.hpp"
#include "sim/raw_sampler.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"

namespace cubed {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr int64_t kStartNs = 10'000'000'000;
constexpr int64_t kPeriodNs = 5'000'000;

config::Config sim_config() {
  return config::load_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/sim.toml");
}

class PoseCalibration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("pose_calibration_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    for (int deg : {-45, -30, -15, 0, 15, 30, 45}) {
      poses_.push_back({simulate("static:" + std::to_string(deg)), deg / kDeg});
    }
    faces_ = {simulate("face:z-up"), simulate("face:z-down")};
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // 5 s at rest, as scripts/accuracy.sh records each pose; sim.toml's seed, so every log has
  // the same chips (the same turn-on biases), as on one cube.
  static std::string simulate(const std::string& scenario) {
    const config::Config cfg = sim_config();
    const sim::Plant scratch(sim::read_sim_config(cfg).plant);
    sim::CubeSimulator sim(sim::read_sim_config(cfg).plant, sim::read_sim_config(cfg).sensors, sim::parse_scenario(scenario, scratch, sim::read_sim_config(cfg).sensors.seed));
    sim.anchor(kStartNs);
    std::string name = scenario;
    for (char& c : name) c = c == ':' ? '_' : c;
    const std::string path = (dir_ / (name + ".raw.csv")).string();
    std::ofstream out(path, std::ios::binary);
    logfmt::RawLogWriter raw(out);
    sim::RawSampler sampler(200.0, 190.0);
    for (int64_t k = 1; k <= 1000; ++k) raw.write(sampler.sample(sim, kStartNs + k * kPeriodNs));
    return path;
  }

  // Mean valid theta of the estimator (fused mode) over a pose's log, minus the plant's Θ, deg.
  static double theta_error_deg(const std::string& raw_log, const estimator::Calibration& calibration) {
    const config::Config cfg = sim_config();
    std::ifstream in(raw_log, std::ios::binary);
    std::ostringstream est;
    (void)replay::replay_log(in, raw_log, est, cfg.estimator, calibration);
    std::istringstream est_in(est.str());
    logfmt::StateLogReader reader(est_in, "est");
    logfmt::StateRow row;
    double sum = 0;
    std::size_t n = 0;
    while (reader.next(row)) {
      if ((static_cast<uint32_t>(reader.extra("status")) & shm::kValid) == 0) continue;
      sum += row.theta;
      ++n;
    }
    EXPECT_GT(n, 900u);
    return sum / static_cast<double>(n) * kDeg - sim::read_sim_config(cfg).plant.theta_deg;
  }

  static inline fs::path dir_;
  static inline std::vector<replay::StaticPose> poses_;
  static inline replay::FacePoses faces_;
};

TEST_F(PoseCalibration, WithTheFacesTheEstimatorsThetaIsThePrintTilt) {
  const config::Config cfg = sim_config();
  const estimator::Calibration with = replay::fit_static_poses(poses_, faces_, cfg.calibration, cfg.estimator.g_mps2);
  // Without the faces z keeps what the starting calibration has: here z uncalibrated (scale 1,
  // offset 0), as before the face poses existed (sim.toml's own calibration has z fitted).
  estimator::Calibration z_uncalibrated = cfg.calibration;
  for (auto& sensor : z_uncalibrated.sensor) sensor.accel.axis[2] = {sensor.accel.axis[2].sign, 1.0, 0.0};
  const estimator::Calibration without = replay::fit_static_poses(poses_, z_uncalibrated, cfg.estimator.g_mps2);
  for (std::size_t s = 0; s < 2; ++s) {
    SCOPED_TRACE("sensor" + std::to_string(s + 1));
    const sim::ChipModelParams& chip = sim::read_sim_config(cfg).sensors.chips[s];
    const estimator::AxisCalibration& z = with.sensor[s].accel.axis[2];
    EXPECT_EQ(z.sign, chip.axis_sign[2]);
    EXPECT_NEAR(z.scale, 1.0 / (1.0 + chip.accel_gain_error[2]), 1e-3);
    // The offset is the chip's constant one plus its turn-on bias (sim.toml: 5 mg sigma).
    EXPECT_NEAR(z.offset * 1000.0 / 9.80665, -chip.accel_offset_mg[2] * z.scale, 25.0);
    // x and y are the same fit either way.
    for (std::size_t a = 0; a < 2; ++a) EXPECT_EQ(with.sensor[s].accel.axis[a].offset, without.sensor[s].accel.axis[a].offset);
    EXPECT_EQ(without.sensor[s].accel.axis[2].offset, 0.0);
  }
  for (const replay::StaticPose& pose : {poses_[0], poses_[3], poses_[5]}) {
    SCOPED_TRACE(pose.raw_log);
    const double after = theta_error_deg(pose.raw_log, with);
    const double before = theta_error_deg(pose.raw_log, without);
    std::printf("theta error on %s: %.3f deg without the faces, %.4f deg with them\n",
                fs::path(pose.raw_log).filename().c_str(), before, after);
    EXPECT_LT(std::fabs(after), 0.2);
    EXPECT_GT(std::fabs(before), 1.0);
  }
}

TEST_F(PoseCalibration, RefusesSwappedOrRepeatedFacesNamingTheLogs) {
  const config::Config cfg = sim_config();
  const replay::FacePoses swapped{faces_.z_down_log, faces_.z_up_log};
  try {
    (void)replay::fit_static_poses(poses_, swapped, cfg.calibration, cfg.estimator.g_mps2);
    ADD_FAILURE() << "swapped faces accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensor1 accel z: " + faces_.z_down_log), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("faces swapped?"), std::string::npos) << e.what();
  }
  const replay::FacePoses twice{faces_.z_up_log, faces_.z_up_log};
  try {
    (void)replay::fit_static_poses(poses_, twice, cfg.calibration, cfg.estimator.g_mps2);
    ADD_FAILURE() << "the same face twice accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not the two opposite faces"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cubed
