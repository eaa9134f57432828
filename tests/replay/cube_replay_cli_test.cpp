// cube-sim --config and cube-replay as a user runs them (the built binaries).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <cubed/shm/layout.hpp>

#include "command.hpp"
#include "logfmt/state_log.hpp"

namespace {

namespace fs = std::filesystem;
const auto run = cubed::test::run_command;

class CubeReplayCli : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = std::getenv("CUBED_BINARY_DIR");
    config_ = std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/sim.toml";
    dir_ = fs::temp_directory_path() / ("cube_replay_cli_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string sim() const { return bin_ + "/sim/cube-sim"; }
  std::string replay() const { return bin_ + "/offline/cube-replay"; }
  std::string path(const char* name) const { return (dir_ / name).string(); }

  // 2 s of the balance scenario on sim.toml's chips (its [calibration] was fitted to them) into
  // raw.csv and truth.csv, replayed in `mode` into est.csv. A failed simulation is the result.
  cubed::test::CommandRun simulate_and_replay(const std::string& mode) {
    const cubed::test::CommandRun s = run(sim() + " --config " + config_ + " --scenario balance --duration 2 --out " +
                          path("raw.csv") + " --truth " + path("truth.csv"));
    if (s.status != 0) return s;
    return run(replay() + " --config " + config_ + " --in " + path("raw.csv") + " --out " + path("est.csv") +
               " --mode " + mode);
  }

  std::string bin_, config_;
  fs::path dir_;
};

TEST_F(CubeReplayCli, SimulatedLogReplaysRowForRowWithValidOutput) {
  const cubed::test::CommandRun r = simulate_and_replay("fused");
  ASSERT_EQ(r.status, 0) << r.output;

  std::ifstream est_in(path("est.csv")), truth_in(path("truth.csv"));
  cubed::logfmt::StateLogReader est(est_in, "est.csv"), truth(truth_in, "truth.csv");
  cubed::logfmt::StateRow e, t;
  std::size_t rows = 0, valid = 0;
  while (est.next(e)) {
    ASSERT_TRUE(truth.next(t));
    EXPECT_EQ(e.t_ns, t.t_ns);
    if (static_cast<uint32_t>(est.extra("status")) & cubed::shm::kValid) {
      ++valid;
      EXPECT_LT(std::fabs(e.phi - t.phi), 0.02) << "rad at row " << rows;
    }
    ++rows;
  }
  EXPECT_FALSE(truth.next(t));
  EXPECT_EQ(rows, 400u);
  EXPECT_GT(valid, 300u);
  EXPECT_NE(r.output.find("400 samples"), std::string::npos) << r.output;
}

// Valid rows of an estimate log.
std::size_t count_valid(const std::string& est_path) {
  std::ifstream in(est_path);
  cubed::logfmt::StateLogReader est(in, est_path);
  cubed::logfmt::StateRow e;
  std::size_t valid = 0;
  while (est.next(e)) valid += (static_cast<uint32_t>(est.extra("status")) & cubed::shm::kValid) != 0;
  return valid;
}

TEST_F(CubeReplayCli, ModelModeUsesTheDriveColumnsCubeSimWrites) {
  const cubed::test::CommandRun r = simulate_and_replay("model");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(count_valid(path("est.csv")), 300u);
  EXPECT_NE(r.output.find("400 with a valid drive input"), std::string::npos) << r.output;

  // The same log without its last four (drive) columns: the model mode has no inputs.
  {
    std::ifstream in(path("raw.csv"));
    std::ofstream out(path("raw_no_drive.csv"));
    std::string line;
    while (std::getline(in, line)) {
      for (int i = 0; i < 4; ++i) line.erase(line.rfind(','));
      out << line << '\n';
    }
  }
  const cubed::test::CommandRun bare = run(replay() + " --config " + config_ + " --in " + path("raw_no_drive.csv") + " --out " +
                           path("est_no_drive.csv") + " --mode model");
  ASSERT_EQ(bare.status, 0) << bare.output;
  EXPECT_EQ(count_valid(path("est_no_drive.csv")), 0u);
  EXPECT_NE(bare.output.find("no drive columns"), std::string::npos) << bare.output;
}

TEST_F(CubeReplayCli, MissingLogIsARuntimeErrorNamingTheFile) {
  const cubed::test::CommandRun r = run(replay() + " --config " + config_ + " --in " + path("absent.csv") + " --out " + path("est.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("absent.csv"), std::string::npos) << r.output;
}

TEST_F(CubeReplayCli, MalformedRowNamesLineAndColumn) {
  {
    std::ofstream raw(path("bad.csv"));
    raw << "t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz\n"
           "10005000000,0,-16393,0,0,0,0,0,-16393,0,0,0,0\n"
           "10010000000,0,-16393,0,0,0,0,0,99999,0,0,0,0\n";
  }
  const cubed::test::CommandRun r = run(replay() + " --config " + config_ + " --in " + path("bad.csv") + " --out " + path("est.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("bad.csv:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s2_ay"), std::string::npos) << r.output;
}

TEST_F(CubeReplayCli, UsageAndConfigurationErrorsExitWith2) {
  EXPECT_EQ(run(replay() + " --in x --out y").status, 2);  // no --config
  EXPECT_EQ(run(replay() + " --config " + config_ + " --in x --out y --mode kalman").status, 2);
  {
    std::ofstream bad(path("bad.toml"));
    bad << "[service]\nperiod_ms = 0\n";
  }
  const cubed::test::CommandRun r = run(replay() + " --config " + path("bad.toml") + " --in x --out y");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.toml"), std::string::npos) << r.output;
  const cubed::test::CommandRun help = run(replay() + " --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("--mode"), std::string::npos);
}

}  // namespace
