// cube-sim end to end: it writes both logs in the team's formats, the raw values are plausible
// register values for the scenario, the motor driver's drive columns are what the scenario
// applied, and the same seed gives the same files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "sim/plant_params.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int run_cube_sim(const std::string& args) {
  const std::string cmd = std::string(CUBE_SIM_EXE) + " " + args + " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

TEST(CubeSimCli, WritesRawAndTruthLogsThatReadBack) {
  const fs::path dir = fs::temp_directory_path() / ("cube_sim_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string raw = (dir / "raw.csv").string();
  const std::string truth = (dir / "truth.csv").string();
  ASSERT_EQ(run_cube_sim("--scenario static:15 --duration 2 --out " + raw + " --truth " + truth + " --seed 4"), 0);

  std::ifstream raw_in(raw);
  cubed::logfmt::RawLogReader raw_reader(raw_in, raw);
  cubed::logfmt::RawRow row;
  long rows = 0;
  int64_t previous_t = 0;
  double sum_s1_ax = 0;
  while (raw_reader.next(row)) {
    ++rows;
    if (rows > 1) {
      EXPECT_EQ(row.t_ns - previous_t, 5'000'000);
    }
    previous_t = row.t_ns;
    EXPECT_TRUE(row.has_fresh);
    EXPECT_TRUE(row.fresh[0][0]) << "sensor 1's accelerometer converts at every edge";
    sum_s1_ax += row.accel[0][0];
    // Held by hand with the motor off: the driver reports nothing applied, every period.
    ASSERT_TRUE(row.drive.has_value());
    EXPECT_EQ(row.drive->motor_torque_nm, 0.0);
    EXPECT_EQ(row.drive->wheel_speed_rad_s, 0.0);
    EXPECT_FALSE(row.drive->brake);
    EXPECT_TRUE(row.drive->fresh);
  }
  EXPECT_EQ(rows, 400);
  // At +15°: chip x = +g·sin15°·cos1.5° ≈ 258.7 mg ≈ 4240 LSB before the chip's errors.
  EXPECT_NEAR(sum_s1_ax / rows, 4240, 400);

  std::ifstream truth_in(truth);
  cubed::logfmt::StateLogReader truth_reader(truth_in, truth);
  cubed::logfmt::StateRow t;
  long truth_rows = 0;
  while (truth_reader.next(t)) {
    ++truth_rows;
    EXPECT_NEAR(t.phi, 15.0 * std::numbers::pi / 180.0, 1e-12);
    EXPECT_EQ(truth_reader.extra("wheel_speed"), 0.0);
    EXPECT_EQ(truth_reader.extra("motor_torque_nm"), 0.0);
    EXPECT_EQ(truth_reader.extra("brake"), 0.0);
  }
  EXPECT_EQ(truth_rows, 400);

  // Determinism: same seed, same bytes; another seed, other noise.
  const std::string raw2 = (dir / "raw2.csv").string();
  ASSERT_EQ(run_cube_sim("--scenario static:15 --duration 2 --out " + raw2 + " --truth " + truth + " --seed 4"), 0);
  EXPECT_EQ(slurp(raw), slurp(raw2));
  ASSERT_EQ(run_cube_sim("--scenario static:15 --duration 2 --out " + raw2 + " --truth " + truth + " --seed 5"), 0);
  EXPECT_NE(slurp(raw), slurp(raw2));
  fs::remove_all(dir);
}

// What the drive columns of a moving scenario hold, raw log and truth row by row.
struct DriveSeen {
  long rows = 0, braked = 0, torque_nonzero = 0;
  double max_abs_torque_nm = 0, max_abs_wheel_rad_s = 0;
};

DriveSeen read_drive(const std::string& raw, const std::string& truth) {
  std::ifstream raw_in(raw), truth_in(truth);
  cubed::logfmt::RawLogReader raw_reader(raw_in, raw);
  cubed::logfmt::StateLogReader truth_reader(truth_in, truth);
  cubed::logfmt::RawRow row;
  cubed::logfmt::StateRow t;
  DriveSeen seen;
  while (raw_reader.next(row)) {
    EXPECT_TRUE(truth_reader.next(t));
    EXPECT_EQ(t.t_ns, row.t_ns);
    EXPECT_TRUE(row.drive.has_value());
    if (!row.drive) break;
    const cubed::logfmt::DriveRow& d = *row.drive;
    EXPECT_TRUE(d.fresh);
    // The truth log carries the same values (cubeid fit --in truth.csv reads them there).
    EXPECT_EQ(truth_reader.extra("wheel_speed"), d.wheel_speed_rad_s);
    EXPECT_EQ(truth_reader.extra("motor_torque_nm"), d.motor_torque_nm);
    EXPECT_EQ(truth_reader.extra("brake"), d.brake ? 1.0 : 0.0);
    ++seen.rows;
    seen.braked += d.brake;
    seen.torque_nonzero += d.motor_torque_nm != 0.0;
    seen.max_abs_torque_nm = std::max(seen.max_abs_torque_nm, std::fabs(d.motor_torque_nm));
    seen.max_abs_wheel_rad_s = std::max(seen.max_abs_wheel_rad_s, std::fabs(d.wheel_speed_rad_s));
  }
  EXPECT_FALSE(truth_reader.next(t)) << "truth has more rows than the raw log";
  return seen;
}

TEST(CubeSimCli, DriveColumnsCarryTheAppliedTorqueAndTheBrake) {
  const fs::path dir = fs::temp_directory_path() / ("cube_sim_cli_drive_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string raw = (dir / "raw.csv").string();
  const std::string truth = (dir / "truth.csv").string();
  // The interval's mean of values clamped to the limit: within it up to the mean's round-off.
  const double limit_nm = cubed::sim::PlantParams{}.motor_max_torque_nm * (1.0 + 1e-12);

  // Balancing: the built-in law's torque answers every tap, never the brake.
  ASSERT_EQ(run_cube_sim("--scenario balance --duration 4 --out " + raw + " --truth " + truth), 0);
  const DriveSeen balance = read_drive(raw, truth);
  EXPECT_EQ(balance.rows, 800);
  EXPECT_EQ(balance.braked, 0);
  EXPECT_GT(balance.torque_nonzero, 790) << "the law acts all the time";
  EXPECT_GT(balance.max_abs_torque_nm, 0.01) << "N m: a 2 deg start and taps need torque";
  EXPECT_LE(balance.max_abs_torque_nm, limit_nm);

  // Jump-up: the spin-up saturates the motor, the brake hands the wheel's momentum over, the law
  // catches the cube.
  ASSERT_EQ(run_cube_sim("--scenario jumpup --duration 3 --out " + raw + " --truth " + truth), 0);
  const DriveSeen jumpup = read_drive(raw, truth);
  EXPECT_EQ(jumpup.rows, 600);
  EXPECT_GT(jumpup.braked, 5) << "the brake acts for tens of ms";
  EXPECT_LT(jumpup.braked, 100);
  EXPECT_LE(jumpup.max_abs_torque_nm, limit_nm);
  EXPECT_GT(jumpup.max_abs_torque_nm, 0.999 * cubed::sim::PlantParams{}.motor_max_torque_nm) << "saturated spin-up";
  EXPECT_GT(jumpup.max_abs_wheel_rad_s, 50.0) << "rad/s: the spun-up wheel";
  fs::remove_all(dir);
}

TEST(CubeSimCli, RejectsAnUnknownScenario) {
  EXPECT_NE(run_cube_sim("--scenario wobble --duration 1 --out /dev/null --truth /dev/null"), 0);
  EXPECT_NE(run_cube_sim("--duration 1 --out /dev/null --truth /dev/null"), 0);
}

// --duration becomes a count of periods (int64): NaN and inf are usage errors naming the flag,
// never a cast of NaN (CLI::Range lets NaN through).
TEST(CubeSimCli, ADurationThatIsNotAFiniteNumberOfSecondsIsAUsageError) {
  const fs::path err = fs::temp_directory_path() / ("cube_sim_duration_" + std::to_string(getpid()) + ".err");
  for (const char* bad : {"nan", "inf", "-1", "1e300"}) {
    const std::string cmd = std::string(CUBE_SIM_EXE) + " --scenario static:15 --duration " + bad +
                            " --out /dev/null --truth /dev/null > /dev/null 2> " + err.string();
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << bad;
    EXPECT_EQ(WEXITSTATUS(status), 2) << bad;
    EXPECT_NE(slurp(err).find("--duration: expected a finite number of seconds in [0, 86400], got " + std::string(bad)),
              std::string::npos)
        << bad << ": " << slurp(err);
  }
  fs::remove(err);
}

}  // namespace
