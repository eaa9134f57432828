// The bus measured and the deadline learnt, by the real cubed on config/sim.toml: the segment
// (read as cubestat --once --json shows it) carries the SCL rate and the per-transfer cost the
// fake bus spends, within 5 %, and the log tells the operator when the core clock scales
// (core_clock_scaling = "pi3": 250 of 400 kHz); deadline_ms = "auto" settles on the measured
// burst's p99 plus the wake-up's and 0.2 ms, and says so.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "config_copy.hpp"

namespace cubed::test {
namespace {

struct CubedRun {
  nlohmann::json report;  // cubestat --once --json once the deadline is learnt
  std::string log;
  int status = -1;
};

// cubed until the segment shows the deadline learnt and the bus measured (or 30 s), then
// cubestat's report of it, then SIGTERM.
CubedRun run_cubed(const std::string& scaling) {
  const std::string label = "bus_measured_" + scaling;
  const std::string segment = "/cubed." + label + "." + std::to_string(::getpid());
  const std::string config = write_sim_config_copy(
      {{"core_clock_scaling", "\"" + scaling + "\""}, {"name", "\"" + segment + "\""}},
      binary_dir() + "/loop_" + label + ".toml");
  const std::string log = binary_dir() + "/loop_" + label + ".log";
  CubedRun out;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    ::execl(CUBED_EXE, CUBED_EXE, "--config", config.c_str(), "--allow-non-rt", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const CommandRun r = run_command(std::string(CUBESTAT_EXE) + " --once --json --shm " + segment);
    if (r.status > 2 || r.output.empty() || r.output.front() != '{') continue;  // not created yet
    const nlohmann::json j = nlohmann::json::parse(r.output, nullptr, false);
    if (j.is_discarded() || !j.contains("deadline_source") || j["deadline_source"] != "auto" ||
        j["bus"]["scl_hz"].is_null())
      continue;
    out.report = j;
    break;
  }
  ::kill(pid, SIGTERM);
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  out.log = read_text(log);
  return out;
}

// "deadline (auto): D ms = burst p99 B ms + wake-up p99 W ms + 0.2 ms ..." -> {D, B, W}.
bool learnt_deadline(const std::string& log, double& d, double& b, double& w) {
  const std::regex line(R"(deadline \(auto\): ([0-9.]+) ms = burst p99 ([0-9.]+) ms \+ wake-up p99 ([0-9.]+) ms \+ 0\.2)");
  std::smatch m;
  if (!std::regex_search(log, m, line)) return false;
  d = std::stod(m[1]);
  b = std::stod(m[2]);
  w = std::stod(m[3]);
  return true;
}

void expect_measured(const CubedRun& r, double scl_hz, double plan_burst_ms) {
  ASSERT_FALSE(r.report.is_null()) << "the segment never showed the bus measured and the deadline learnt\n" << r.log;
  EXPECT_EQ(r.status, 0) << r.log;
  const nlohmann::json& bus = r.report["bus"];
  std::printf("bus: %s\ndeadline_ns %lld (%s)\n", bus.dump().c_str(), r.report["deadline_ns"].get<long long>(),
              r.report["deadline_source"].get<std::string>().c_str());
  EXPECT_EQ(bus["configured_scl_hz"], 400000);
  EXPECT_NEAR(bus["scl_hz"].get<double>(), scl_hz, 0.05 * scl_hz);
  // Under an emulator the translated code around each transfer is part of its real cost.
  const double extra = std::getenv("CUBED_TEST_EMULATOR") != nullptr ? 30'000.0 : 0.0;
  EXPECT_GE(bus["transfer_overhead_ns"].get<double>(), 47'500.0);
  EXPECT_LE(bus["transfer_overhead_ns"].get<double>(), 52'500.0 + extra);
  EXPECT_EQ(bus["cycle_wire_ns"], 930000);
  double d = 0, b = 0, w = 0;
  ASSERT_TRUE(learnt_deadline(r.log, d, b, w)) << r.log;
  EXPECT_NEAR(d, b + w + 0.2, 0.0015) << "the learnt deadline is its parts' sum";
  EXPECT_NEAR(r.report["deadline_ns"].get<double>(), d * 1e6, 1000.0) << "the segment carries the logged deadline";
  // The burst's p99 is the fake's burst at the rate it runs (a histogram bin's upper edge,
  // within 1/16), its re-verify cycle's extra transfer, and preemption's tail.
  EXPECT_GE(b, plan_burst_ms) << "the burst cannot be shorter than the fake bus spends";
  EXPECT_LE(b, plan_burst_ms * 1.0625 + 0.25 + 0.5);
}

TEST(BusMeasured, ThePinnedClockIsMeasuredAndTheDeadlineLearnt) {
  const CubedRun r = run_cubed("none");
  // 4 transfers of 93 bits at 400 kHz and 4 x 50 us.
  expect_measured(r, 400'000, 1.13);
  // The line the operator reads (the cost rounded to the microsecond: 50 µs within the 5 %).
  if (std::getenv("CUBED_TEST_EMULATOR") == nullptr) {
    EXPECT_TRUE(std::regex_search(r.log, std::regex("I2C measured: ~(399|400|401) kHz \\(400 kHz configured\\), (48|49|50|51|52) "
                                                    "µs a transfer beyond the wire: a cycle's burst 1\\.1[0-9] ms")))
        << r.log;
  }
  EXPECT_TRUE(std::regex_search(r.log, std::regex("I2C measured: ~(399|400|401) kHz \\(400 kHz configured\\)"))) << r.log;
  EXPECT_EQ(r.log.find("not 400 kHz"), std::string::npos) << r.log;
}

TEST(BusMeasured, AScaledCoreClockIsToldInTheOperatorsWords) {
  const CubedRun r = run_cubed("pi3");
  // 372 bits at 250 kHz: 1.488 ms, and 4 x 50 us.
  expect_measured(r, 250'000, 1.688);
  EXPECT_TRUE(std::regex_search(r.log, std::regex("I2C runs at ~(249|250|251) kHz, not 400 kHz: the core clock scales")))
      << r.log;
  EXPECT_NE(r.log.find("core_freq_min"), std::string::npos) << r.log;
}

}  // namespace
}  // namespace cubed::test
