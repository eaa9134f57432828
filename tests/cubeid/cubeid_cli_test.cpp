// The cubeid binary end to end: a simulated experiment written as the state-log format with
// the motor driver's columns, fitted from the command line; the table it writes, and its
// refusals with clear messages.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "command.hpp"
#include "config/config.hpp"
#include "id_experiment.hpp"
#include "logfmt/state_log.hpp"
#include "sim/sim_config.hpp"

namespace {

using namespace cubed;
using test::CommandRun;
using test::read_text;
const auto run = test::run_command;
namespace fs = std::filesystem;


class CubeidCli : public ::testing::Test {
 protected:
  void SetUp() override {
    source_ = std::getenv("CUBED_SOURCE_DIR");
    cubeid_ = std::string(std::getenv("CUBED_BINARY_DIR")) + "/clients/cubeid/cubeid";
    dir_ = fs::temp_directory_path() / ("cubeid_cli_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    cfg_ = config::load_config(source_ + "/config/sim.toml");
    sim_ = sim::read_sim_config(cfg_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // torque_scale 0 writes a log without any torque (a free fall only).
  std::string write_log(const std::string& name, double torque_scale) {
    const auto rows = cubeid::testing::run_experiment(sim_.plant, sim_.sensors, 5'000'000, 30.0, 3);
    const std::string path = (dir_ / name).string();
    std::ofstream out(path);
    static constexpr std::string_view kExtra[] = {"wheel_speed", "motor_torque_nm"};
    logfmt::StateLogWriter writer(out, kExtra);
    for (const auto& r : rows) {
      if (torque_scale == 0 && r.torque_nm != 0) continue;
      const double extra[] = {r.truth.wheel_speed, r.torque_nm};
      writer.write({r.truth.t_ns, r.truth.phi, r.truth.phi_dot, r.truth.phi_ddot, r.truth.theta}, extra);
    }
    return path;
  }

  std::string source_, cubeid_;
  fs::path dir_;
  config::Config cfg_;
  sim::SimConfig sim_;
};

TEST_F(CubeidCli, FitsATruthLogAndWritesTheModelTable) {
  const std::string log = write_log("run.csv", 1);
  const CommandRun r = run(cubeid_ + " fit --config " + source_ + "/config/sim.toml --in " + log +
                           " --out " + (dir_ / "model.toml").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Exact but for the trapezoid rule's error over 5 ms (tests/cubeid/cubeid_test.cpp).
  EXPECT_NE(r.output.find("J = Theta_K + m_w l^2 = 0.01425"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("C_K = -5"), std::string::npos) << r.output;
  // The table loads with the service's own loader, next to mode = "model".
  const config::Config fitted = config::parse_config(
      "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n[estimator]\nmode = \"model\"\n" +
          read_text(dir_ / "model.toml"),
      "model.toml");
  const sim::PlantParams& p = sim_.plant;
  EXPECT_NEAR(fitted.estimator.model.inertia_kg_m2,
              p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m, 1e-5);
  EXPECT_NEAR(fitted.estimator.model.mass_distance_kg_m,
              p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m, 1e-4);
  EXPECT_NEAR(fitted.estimator.model.pivot_friction_nm_s, p.pivot_friction_nm_s, 2e-5);
  EXPECT_NEAR(fitted.estimator.model.wheel_friction_nm_s, p.wheel_friction_nm_s, 1e-6);
}

// Without --out the table becomes the drop-in CONFIG.d/60-model.toml, which the service's loader
// reads with the main file; the mode stays the main file's until the operator switches it.
TEST_F(CubeidCli, WithoutOutWritesTheModelDropInBesideTheConfig) {
  const std::string log = write_log("run_dropin.csv", 1);
  const std::string main = (dir_ / "cubed.toml").string();
  fs::copy_file(source_ + "/config/sim.toml", main, fs::copy_options::overwrite_existing);
  const CommandRun r = run(cubeid_ + " fit --config " + main + " --in " + log + "");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string dropin = main + ".d/60-model.toml";
  EXPECT_NE(r.output.find("Wrote " + dropin), std::string::npos) << r.output;
  const config::Config loaded = config::load_config(main);
  ASSERT_EQ(loaded.files, (std::vector<std::string>{main, dropin}));
  const sim::PlantParams& p = sim_.plant;
  EXPECT_NEAR(loaded.estimator.model.inertia_kg_m2,
              p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m, 1e-5);
  EXPECT_EQ(loaded.estimator.mode, cfg_.estimator.mode);
  EXPECT_EQ(loaded.estimator.model.max_torque_nm, cfg_.estimator.model.max_torque_nm);  // the main file's
  // --no-write prints the fit and leaves the drop-in alone.
  fs::remove(dropin);
  const CommandRun dry = run(cubeid_ + " fit --config " + main + " --in " + log + " --no-write");
  ASSERT_EQ(dry.status, 0) << dry.output;
  EXPECT_FALSE(fs::exists(dropin));
}

TEST_F(CubeidCli, RefusesALogWithoutTorqueSteps) {
  const std::string log = write_log("fall.csv", 0);
  const CommandRun r = run(cubeid_ + " fit --config " + source_ + "/config/sim.toml --in " + log);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("torque steps"), std::string::npos) << r.output;
}

TEST_F(CubeidCli, RefusesALogWithoutTheMotorColumnsNamingTheColumn) {
  const std::string path = (dir_ / "no_torque.csv").string();
  std::ofstream(path) << "t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed\n1,0,0,0,0,0\n";
  const CommandRun r = run(cubeid_ + " fit --config " + source_ + "/config/sim.toml --in " + path);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("no_torque.csv: no drive columns (wheel_speed, motor_torque_nm)"), std::string::npos)
      << r.output;
}

// A recording as `cubestat --record` writes it (raw registers, estimate, status, seq, drive
// columns): fitted as it is, with the rows the service did not publish as valid, or whose
// motor report was stale, left out — here every 200th row is such a row and carries a garbage
// phi_dot that would ruin the fit if it were used (each ends a window).
TEST_F(CubeidCli, FitsACubestatRecordingAndLeavesOutInvalidAndStaleRows) {
  const auto rows = cubeid::testing::run_experiment(sim_.plant, sim_.sensors, 5'000'000, 30.0, 3);
  const std::string path = (dir_ / "recording.csv").string();
  {
    std::ofstream out(path);
    out << "t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz,phi,phi_dot,phi_ddot,theta,"
           "status,seq,wheel_speed,motor_torque_nm,brake,drive_fresh\n";
    uint64_t seq = 0;
    for (const auto& r : rows) {
      ++seq;
      const bool bad = seq % 200 == 0;
      const uint32_t status = (bad && seq % 400 == 0) ? 0x0006U : 0x1007U;  // not valid / valid, M
      const bool fresh = !(bad && seq % 400 == 200);
      out << r.truth.t_ns << ",0,0,0,0,0,0,0,0,0,0,0,0," << r.truth.phi << ',' << (bad ? 1e3 : r.truth.phi_dot) << ','
          << r.truth.phi_ddot << ',' << r.truth.theta << ',' << status << ',' << seq << ','
          << r.truth.wheel_speed << ',' << r.torque_nm << ",0," << (fresh ? 1 : 0) << '\n';
    }
  }
  const CommandRun r =
      run(cubeid_ + " fit --config " + source_ + "/config/sim.toml --in " + path + " --no-write");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("J = Theta_K + m_w l^2 = 0.01425"), std::string::npos) << r.output;
  // Each bad row ends a run of 199 good ones: 9 whole windows of 20 samples a second.
  EXPECT_NE(r.output.find("cubeid fit: 270 windows"), std::string::npos) << r.output;

  // A raw log without the estimate columns is refused, naming what is missing.
  const std::string raw_only = (dir_ / "raw.csv").string();
  std::ofstream(raw_only) << "t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz\n"
                             "1,0,0,0,0,0,0,0,0,0,0,0,0\n";
  const CommandRun refused = run(cubeid_ + " fit --config " + source_ + "/config/sim.toml --in " + raw_only);
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.output.find("raw.csv: a raw log without the estimate column 'phi'"), std::string::npos)
      << refused.output;
}

}  // namespace
