// make demo's chain, end to end, in CI: the real cubed on the simulated cube lying on its face
// (config/sim.toml, scenario external:-45: only the controller moves it), the real
// cube-balancer with the shipped config/balancer.toml, and nothing between them but the
// segments. The cube must jump up and stay balanced; phi is the estimator's, from the ring.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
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
#include "spawned_chain.hpp"

namespace cubed::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kUpDeg = 2.0;          // "up": |phi| below this
constexpr int64_t kJumpWithinNs = 5'000'000'000;
constexpr int64_t kSettleNs = 1'000'000'000;   // after the catch, before measuring
constexpr int64_t kMeasureNs = 5'000'000'000;  // the balance RMS window

struct Trial {
  bool jumped = false, balanced = false;
  double jump_s = 0, rms_deg = 0, max_deg = 0;
  uint64_t samples = 0, invalid = 0, lost = 0;
  std::string why;
};

Trial run_trial(int attempt) {
  Trial t;
  const std::string shm = "/cubed.jumpup." + std::to_string(::getpid()) + "." + std::to_string(attempt);
  const std::string cubed_log = work_dir() + "/jumpup_cubed.log";
  const std::string balancer_log = work_dir() + "/jumpup_balancer.log";
  latency::ChildProcess cubed = latency::ChildProcess::spawn(
      {CUBED_EXE, "--config", source_dir() + "/config/sim.toml", "--shm", shm}, cubed_log);
  std::optional<shm::SegmentReader> reader;
  for (int i = 0; i < 500 && !reader; ++i) {
    try {
      reader.emplace(shm::SegmentReader::open(shm));
    } catch (const shm::SegmentError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  if (!reader) {
    t.why = "cubed never created " + shm + ":\n" + tail(cubed_log);
    return t;
  }
  shm::RingCursor cursor = reader->ring_cursor_from(1);
  latency::ChildProcess balancer = latency::ChildProcess::spawn(
      {CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--auto-start"},
      balancer_log);
  // As systemd/cube-balancer.service runs it: SCHED_FIFO 70, below cubed's loop. Where that is
  // not permitted the trial still runs (a loaded machine may then starve it: it will say so).
  const sched_param fifo70{70};
  const bool balancer_rt = ::sched_setscheduler(balancer.pid(), SCHED_FIFO, &fifo70) == 0;

  const int64_t start_ns = shm::monotonic_ns();
  int64_t up_ns = 0;
  double sum2 = 0;
  uint64_t n = 0;
  while (shm::monotonic_ns() - start_ns < kJumpWithinNs + kSettleNs + kMeasureNs + 1'000'000'000) {
    shm::RingSample s{};
    const shm::RingNext next = cursor.next(s);
    if (next.status == shm::RingStatus::none_yet) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    if (next.status == shm::RingStatus::lost) {
      t.lost += next.lost;
      continue;
    }
    const double phi_deg = s.state.phi * 180.0 / kPi;
    if (up_ns == 0) {
      if ((s.state.status & shm::kValid) && std::fabs(phi_deg) < kUpDeg) {
        up_ns = s.state.edge_time_ns;
        t.jumped = true;
        t.jump_s = static_cast<double>(up_ns - start_ns) * 1e-9;
      } else if (s.state.edge_time_ns - start_ns > kJumpWithinNs) {
        t.why = "no jump-up within 5 s";
        break;
      }
      continue;
    }
    if (s.state.edge_time_ns < up_ns + kSettleNs) continue;
    if (s.state.edge_time_ns > up_ns + kSettleNs + kMeasureNs) break;
    ++t.samples;
    if (!(s.state.status & shm::kValid)) ++t.invalid;
    sum2 += phi_deg * phi_deg;
    t.max_deg = std::max(t.max_deg, std::fabs(phi_deg));
    ++n;
  }
  if (n > 0) t.rms_deg = std::sqrt(sum2 / static_cast<double>(n));
  t.balanced = t.jumped && t.samples >= 900 && t.max_deg < 10.0;
  if (t.jumped && !t.balanced) t.why = "jumped up but did not stay up";
  if (!t.why.empty()) {
    t.why += std::string(balancer_rt ? "" : " (balancer not at SCHED_FIFO: not permitted here)") +
             "\ncube-balancer:\n" + tail(balancer_log) + "\ncubed:\n" + tail(cubed_log);
  }
  balancer.signal(SIGTERM);
  balancer.wait(2'000'000'000);
  cubed.signal(SIGTERM);
  cubed.wait(2'000'000'000);
  return t;
}

// A real-time chain on a shared 2-core machine can be starved by something outside it (the
// balancer then sees no new sample within 2 periods and, as it must, turns the motor off).
// Up to three trials; every failed one is printed with both logs.
TEST(JumpUp, CubedAndCubeBalancerJumpTheCubeUpFromItsFaceAndBalanceIt) {
  Trial t;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    t = run_trial(attempt);
    std::printf("trial %d: jumped %d after %.2f s, balanced %d: |phi| RMS %.3f deg, max %.3f deg over %llu samples "
                "(%llu invalid, %llu lost)\n",
                attempt, t.jumped, t.jump_s, t.balanced, t.rms_deg, t.max_deg,
                static_cast<unsigned long long>(t.samples), static_cast<unsigned long long>(t.invalid),
                static_cast<unsigned long long>(t.lost));
    if (t.balanced) break;
    std::printf("trial %d failed: %s\n", attempt, t.why.c_str());
  }
  ASSERT_TRUE(t.balanced) << "three trials failed";
  EXPECT_LT(t.rms_deg, 0.5) << "issue 6: |phi| RMS below 0.5 deg while balancing";
  EXPECT_EQ(t.invalid, 0u) << "every sample while balancing valid";
  EXPECT_EQ(t.lost, 0u);
}

}  // namespace
}  // namespace cubed::test
