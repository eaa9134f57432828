// The operator's identification, end to end on the simulated cube, with nothing but the shipped
// binaries and files (docs/calibration.md §2–3):
//   1. cubed (config/sim.toml, the cube lying on a face) + cube-balancer --auto-start --identify
//      + cubestat --record: jump-up, then free falls and torque steps while the recorder runs;
//   2. cubeid fit --in the recording --out model.toml: J and m l of the simulated plant;
//   3. cubed with estimator.mode = "model" and that table, + cube-balancer: the model mode, fed by
//      the motor driver's report through the segment, jumps the cube up and balances it.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "child_process.hpp"
#include "command.hpp"
#include "config/config.hpp"
#include "config_copy.hpp"
#include "logfmt/raw_log.hpp"
#include "sim/sim_config.hpp"

namespace cubed::test {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string work_dir() { return binary_dir() + "/tests/cubeid"; }


std::string tail(const std::string& path) {
  const std::string text = read_text(path);
  return text.size() > 1500 ? text.substr(text.size() - 1500) : text;
}

std::optional<shm::SegmentReader> wait_for_segment(const std::string& name) {
  for (int i = 0; i < 500; ++i) {
    try {
      return shm::SegmentReader::open(name);
    } catch (const shm::SegmentError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return std::nullopt;
}

// cubed and cube-balancer (at SCHED_FIFO 70 where permitted, as its unit runs it) on one segment.
struct Chain {
  Chain(const std::string& shm_name, const std::string& cubed_config, const std::string& balancer_config,
        bool identify, const std::string& tag)
      : cubed_log(work_dir() + "/chain_" + tag + "_cubed.log"),
        balancer_log(work_dir() + "/chain_" + tag + "_balancer.log"),
        cubed(latency::ChildProcess::spawn({CUBED_EXE, "--config", cubed_config, "--shm", shm_name}, cubed_log)) {
    reader = wait_for_segment(shm_name);
    if (!reader) return;
    std::vector<std::string> argv = {CUBE_BALANCER_EXE, "--config", balancer_config, "--shm", shm_name, "--auto-start"};
    if (identify) argv.push_back("--identify");
    balancer.emplace(latency::ChildProcess::spawn(argv, balancer_log));
    const sched_param fifo70{70};
    (void)::sched_setscheduler(balancer->pid(), SCHED_FIFO, &fifo70);
  }
  ~Chain() {
    if (balancer) {
      balancer->signal(SIGTERM);
      balancer->wait(2'000'000'000);
    }
    cubed.signal(SIGTERM);
    cubed.wait(2'000'000'000);
  }
  std::string logs() const { return "\ncube-balancer:\n" + tail(balancer_log) + "\ncubed:\n" + tail(cubed_log); }

  std::string cubed_log, balancer_log;
  latency::ChildProcess cubed;
  std::optional<shm::SegmentReader> reader;
  std::optional<latency::ChildProcess> balancer;
};

// What a recording holds: rows, rows with a fresh motor report, and the longest unbroken run of
// balancing (valid and within 10° of upright, the falls included; edges one period apart).
struct Recorded {
  uint64_t rows = 0, drive_fresh = 0, longest_balancing = 0;
};
Recorded read_recorded(const std::string& path) {
  Recorded r;
  std::ifstream in(path);
  logfmt::RawLogReader reader(in, path);
  logfmt::RawRow row;
  uint64_t run = 0;
  int64_t last_t = 0;
  while (reader.next(row)) {
    ++r.rows;
    const auto status = static_cast<uint32_t>(reader.extra("status"));
    if (status & shm::kDriveFresh) ++r.drive_fresh;
    const bool balancing = (status & shm::kValid) && std::fabs(reader.extra("phi")) * kRadToDeg < 10.0;
    run = balancing && (run == 0 || row.t_ns - last_t <= 5'000'000) ? run + 1 : (balancing ? 1 : 0);
    r.longest_balancing = std::max(r.longest_balancing, run);
    last_t = row.t_ns;
  }
  return r;
}

int run(const std::string& command, std::string& output) {
  const CommandRun r = run_command(command);
  output += r.output;
  return r.status;
}

// Step 1: one identification run; false (with the reason) if it balanced for less than 7 s in
// one piece (a burst of steps and a fall at least). On a shared 2-core machine a stall of the
// real-time chain makes the balancer fault as it must (stale state), and the cube falls; what was
// recorded until then is still good (cubeid leaves out what follows).
bool record_identification(int attempt, const std::string& balancer_config, const std::string& recording,
                           int record_s, std::string& why) {
  const std::string shm = "/cubed.opchain." + std::to_string(::getpid()) + "." + std::to_string(attempt);
  Chain chain(shm, source_dir() + "/config/sim.toml", balancer_config, true, "identify");
  if (!chain.reader || !chain.balancer) {
    why = "cubed never created " + shm + chain.logs();
    return false;
  }
  std::string out;
  const int status = run(std::string(CUBESTAT_EXE) + " --shm " + shm + " --record " + recording + " --duration " +
                                   std::to_string(record_s),
                         out);
  if (status != 0) {
    why = "cubestat --record exited " + std::to_string(status) + ": " + out + chain.logs();
    return false;
  }
  const Recorded r = read_recorded(recording);
  std::printf("trial %d: recorded %llu samples, %llu with a fresh motor report; balanced for %.2f s in one piece\n",
              attempt, static_cast<unsigned long long>(r.rows), static_cast<unsigned long long>(r.drive_fresh),
              static_cast<double>(r.longest_balancing) * 0.005);
  EXPECT_GT(r.drive_fresh, r.rows * 99 / 100) << "the simulated driver's report reaches every sample";
  if (r.longest_balancing < 1400) {
    why = "balanced for less than 7 s in one piece" + chain.logs();
    return false;
  }
  return true;
}

TEST(OperatorChain, IdentifyWithTheBalancerFitWithCubeidThenRunTheModelModeLive) {
  const std::string dir = work_dir();
  // The README's experiment: the shipped balancer.toml's 60 s (12 cycles of steps and a fall)
  // inside a 70 s recording. Under an emulator 12 s inside 16 s (2 cycles): the whole chain runs
  // several times slower there, and the README's figure is the native one.
  const bool emulated = std::getenv("CUBED_TEST_EMULATOR") != nullptr;
  const std::string balancer_config =
      emulated ? write_config_copy("config/balancer.toml", {{"duration_s", "12.0"}}, dir + "/chain_balancer.toml")
               : source_dir() + "/config/balancer.toml";
  const int record_s = emulated ? 16 : 70;
  const std::string recording = dir + "/chain_recording.csv";
  bool recorded = false;
  for (int attempt = 1; attempt <= 4 && !recorded; ++attempt) {
    std::string why;
    recorded = record_identification(attempt, balancer_config, recording, record_s, why);
    if (!recorded) std::printf("trial %d failed: %s\n", attempt, why.c_str());
  }
  ASSERT_TRUE(recorded) << "four identification runs failed";

  // Step 2: the fit, as the operator runs it.
  const std::string table = dir + "/chain_model.toml";
  std::string fit_output;
  const int fit_status = run(std::string(CUBEID_EXE) + " fit --config " + source_dir() + "/config/sim.toml --in " +
                                 recording + " --out " + table,
                             fit_output);
  std::printf("%s", fit_output.c_str());
  ASSERT_EQ(fit_status, 0) << fit_output;
  const config::Config sim = config::load_config(source_dir() + "/config/sim.toml");
  const config::Config fitted = config::parse_config(
      "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n[estimator]\nmode = \"model\"\n" + read_text(table),
      table);
  const sim::PlantParams p = sim::read_sim_config(sim).plant;
  const double true_j = p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m;
  const double true_ml = p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m;
  const double j = fitted.estimator.model.inertia_kg_m2, ml = fitted.estimator.model.mass_distance_kg_m;
  // The fit's own standard errors, from its report ("J = ... = value +- error kg m^2").
  const auto stated_error = [&](const std::string& label) {
    const std::size_t at = fit_output.find(label);
    const std::size_t pm = at == std::string::npos ? at : fit_output.find("+- ", at);
    return pm == std::string::npos ? 0.0 : std::stod(fit_output.substr(pm + 3));
  };
  const double se_j = stated_error("J = Theta_K"), se_ml = stated_error("m l = m_K");
  std::printf("fitted J %.6f +- %.6f kg m^2 (plant %.6f, %+.2f %%, %+.1f standard errors), m l %.5f +- %.5f kg m "
              "(plant %.5f, %+.2f %%, %+.1f standard errors)\n",
              j, se_j, true_j, 100 * (j / true_j - 1), se_j > 0 ? (j - true_j) / se_j : 0.0, ml, se_ml, true_ml,
              100 * (ml / true_ml - 1), se_ml > 0 ? (ml - true_ml) / se_ml : 0.0);
  // From the estimator's state in closed loop (the balancer's torque follows the estimate's own
  // errors). Regressed on the estimated phi_ddot sample by sample, J came out 6.5-11 % high here;
  // integrated over windows, within 2 % (docs/calibration.md, "What to expect").
  EXPECT_NEAR(j / true_j, 1.0, 0.02);
  EXPECT_NEAR(ml / true_ml, 1.0, 0.02);
  EXPECT_GT(se_j, 0.0) << fit_output;
  EXPECT_GT(se_ml, 0.0) << fit_output;

  // Step 3: the model mode with the fitted table, live.
  std::map<std::string, std::string> model_keys = {{"mode", "\"model\""}};
  for (const char* key : {"inertia_kg_m2", "mass_distance_kg_m", "pivot_friction_nm_s", "wheel_friction_nm_s"}) {
    const std::string text = read_text(table);
    const std::size_t at = text.find(std::string("\n") + key + " = ");
    ASSERT_NE(at, std::string::npos) << key << " in " << table;
    const std::size_t value = at + 1 + std::string(key).size() + 3;
    model_keys[key] = text.substr(value, text.find('\n', value) - value);
  }
  const std::string model_config = write_sim_config_copy(model_keys, dir + "/chain_sim_model.toml");
  ASSERT_EQ(config::load_config(model_config).estimator.mode, estimator::Mode::model);
  bool balanced = false;
  for (int attempt = 1; attempt <= 3 && !balanced; ++attempt) {
    const std::string shm = "/cubed.opmodel." + std::to_string(::getpid()) + "." + std::to_string(attempt);
    Chain chain(shm, model_config, source_dir() + "/config/balancer.toml", false, "model");
    ASSERT_TRUE(chain.reader && chain.balancer) << chain.logs();
    const std::string live = dir + "/chain_model_live.csv";
    std::string out;
    ASSERT_EQ(run(std::string(CUBESTAT_EXE) + " --shm " + shm + " --record " + live + " --duration 7", out), 0) << out;
    const Recorded r = read_recorded(live);
    std::printf("model mode, trial %d: %llu samples; balanced for %.2f s in one piece\n", attempt,
                static_cast<unsigned long long>(r.rows), static_cast<double>(r.longest_balancing) * 0.005);
    balanced = r.longest_balancing >= 600;  // 3 s valid and upright: jumped up and balancing
    if (!balanced) std::printf("model mode trial %d failed:%s\n", attempt, chain.logs().c_str());
  }
  EXPECT_TRUE(balanced) << "cubed in model mode with the fitted table: the cube jumped up and balanced for 3 s";
}

}  // namespace
}  // namespace cubed::test
