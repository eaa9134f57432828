// A lost data-ready edge costs a quarter period, never a fall: the real cubed on the simulated
// cube with 1 % of its edges' interrupts lost at random ([data_ready] drop_fraction; the fake
// line keeps the LSM9DS0's level high until the loop's poll reads the data, as the chip does),
// and the real cube-balancer, which jumps the cube up and must then balance it for 60 s without
// a fault. The figures (edges polled, late samples, the longest gap, the machine's stalls) are
// printed.
//
// A shared 2-core VM stalls real-time threads by 10-40 ms now and then; the balancer then
// faults on a stale state, as it must. A stall probe (a SCHED_FIFO thread on each CPU) runs
// through the whole test: a stale-state fault is the machine's only when the probe saw a stall
// of at least kStallExcuseNs end just before it. Such a trial ends, its balancing time counts,
// and a new trial goes on until 60 s of balancing are reached. Any other fault fails the test.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "child_process.hpp"
#include "spawned_chain.hpp"
#include "stall_probe.hpp"

namespace cubed::test {
namespace {

constexpr int64_t kPeriodNs = 5'000'000;
constexpr int64_t kBalanceNs = 60'000'000'000;
// No trial starts after this (the ctest TIMEOUT is 300 s).
constexpr int64_t kTrialsBudgetNs = 190'000'000'000;
// A stale state needs no sample for over two periods beyond the ones ridden through; a lost
// edge alone costs 1.25 periods. A stall explains the fault when it is over 8 ms and ended in
// the half second before the test saw the fault (it polls the status every 20 ms).
constexpr int64_t kStallExcuseNs = 8'000'000;
constexpr int64_t kStallWindowNs = 500'000'000;
constexpr int kProbePriority = 90;  // above cubed's loop (80) and the balancer (70)

template <class Open>
auto open_within(Open open, int64_t timeout_ns) -> std::optional<decltype(open())> {
  const int64_t until = shm::monotonic_ns() + timeout_ns;
  while (shm::monotonic_ns() < until) {
    try {
      return open();
    } catch (const shm::SegmentError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return std::nullopt;
}

struct Trial {
  bool started = false;        // both processes up, the balancer at SCHED_FIFO
  std::string setup_error;     // why not
  shm::ControllerStatus st{};  // the controller's last status
  int64_t balancing_ns = 0;    // from its first "balance" to the end of the trial
  int64_t fault_seen_ns = 0;   // when this process saw faults != 0 (0: none)
  uint64_t cycles = 0;         // cubed's samples while balancing
  uint64_t polled = 0;         // ... of which polled after a lost edge
  std::string logs;            // both processes' log tails
};

Trial run_trial(int number, int64_t balance_ns) {
  Trial t;
  const std::string shm = "/cubed.dropped." + std::to_string(::getpid()) + "." + std::to_string(number);
  const std::string cubed_log = work_dir() + "/dropped_cubed.log";
  const std::string balancer_log = work_dir() + "/dropped_balancer.log";
  latency::ChildProcess cubed = latency::ChildProcess::spawn(
      {CUBED_EXE, "--config", sim_config_with("drop_fraction", "drop_fraction = 0.01", "sim_dropping.toml"), "--shm", shm},
      cubed_log);
  std::optional<shm::SegmentReader> state = open_within([&] { return shm::SegmentReader::open(shm); }, 5'000'000'000);
  if (!state) {
    t.setup_error = "cubed never created " + shm + ":\n" + tail(cubed_log);
    return t;
  }
  latency::ChildProcess balancer = latency::ChildProcess::spawn(
      {CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--auto-start"},
      balancer_log);
  // As systemd/cube-balancer.service runs it: SCHED_FIFO 70, below cubed's loop (80).
  const sched_param fifo70{70};
  if (::sched_setscheduler(balancer.pid(), SCHED_FIFO, &fifo70) != 0) {
    t.setup_error = "SCHED_FIFO not permitted for the balancer";
    return t;
  }
  auto controller = open_within(
      [&] { return shm::ChannelReader<shm::ControllerStatus>::open(shm + ".controller"); }, 5'000'000'000);
  if (!controller) {
    t.setup_error = "cube-balancer never published its status:\n" + tail(balancer_log);
    return t;
  }
  t.started = true;

  // The jump-up (about 1.5 s), then the balancing.
  int64_t balancing_since = 0;
  const int64_t start = shm::monotonic_ns();
  shm::Stats at_balance{};
  while (shm::monotonic_ns() - start < balance_ns + 10'000'000'000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (controller->read(t.st) != shm::ReadResult::ok) continue;
    if (t.st.faults != 0) {
      t.fault_seen_ns = shm::monotonic_ns();
      break;
    }
    if (balancing_since == 0 && std::string(t.st.mode_text) == "balance") {
      balancing_since = shm::monotonic_ns();
      if (state->read_stats(at_balance) != shm::ReadResult::ok) at_balance = {};
    }
    if (balancing_since != 0 && shm::monotonic_ns() - balancing_since >= balance_ns) break;
  }
  shm::Stats stats{};
  const bool stats_read = state->read_stats(stats) == shm::ReadResult::ok;
  if (balancing_since != 0) t.balancing_ns = shm::monotonic_ns() - balancing_since;
  balancer.signal(SIGTERM);
  balancer.wait(2'000'000'000);
  cubed.signal(SIGTERM);
  cubed.wait(2'000'000'000);
  if (balancing_since != 0 && stats_read) {
    t.cycles = stats.counters.cycles - at_balance.counters.cycles;
    t.polled = stats.counters.edge_timeouts - at_balance.counters.edge_timeouts;
  }
  t.logs = "cube-balancer:\n" + tail(balancer_log) + "\ncubed:\n" + tail(cubed_log);
  return t;
}

TEST(DroppedEdges, OnePercentLostBalancesSixtySecondsWithoutAFault) {
  if (std::getenv("CUBED_TEST_EMULATOR") != nullptr)
    GTEST_SKIP() << "under an emulator (" << std::getenv("CUBED_TEST_EMULATOR")
                 << ") the 5 ms loop does not keep real time; the timing is tested natively";
  const latency::StallProbe probe(kProbePriority, 2'000'000);
  if (!probe.realtime())
    GTEST_SKIP() << "SCHED_FIFO not permitted here: a starved controller would fault for the machine, not the edges";
  const int64_t test_start = shm::monotonic_ns();
  int64_t balanced_ns = 0;
  uint64_t cycles = 0, polled = 0;
  int trials = 0, stalled_trials = 0;
  while (balanced_ns < kBalanceNs && shm::monotonic_ns() - test_start < kTrialsBudgetNs) {
    const int64_t trial_start = shm::monotonic_ns();
    const Trial t = run_trial(++trials, kBalanceNs - balanced_ns);
    if (!t.started && t.setup_error.rfind("SCHED_FIFO", 0) == 0) GTEST_SKIP() << t.setup_error;
    ASSERT_TRUE(t.started) << t.setup_error;
    balanced_ns += t.balancing_ns;
    cycles += t.cycles;
    polled += t.polled;
    std::printf("trial %d: balanced %.1f s with 1%% of the edges dropped: %llu samples, %llu polled after a lost "
                "edge; controller: mode %s (%s), faults %llu, late samples %llu (held %llu cycles), writer lost "
                "%llu, longest gap between samples %.2f ms; machine stalls over 2 ms: %s\n",
                trials, static_cast<double>(t.balancing_ns) * 1e-9, static_cast<unsigned long long>(t.cycles),
                static_cast<unsigned long long>(t.polled), t.st.mode_text, t.st.reason_text,
                static_cast<unsigned long long>(t.st.faults), static_cast<unsigned long long>(t.st.late_samples),
                static_cast<unsigned long long>(t.st.held_cycles), static_cast<unsigned long long>(t.st.writer_lost),
                static_cast<double>(t.st.longest_gap_ns) * 1e-6,
                probe.describe(trial_start, shm::monotonic_ns(), test_start).c_str());
    ASSERT_NE(t.balancing_ns, 0) << "never balanced\n" << t.logs;
    EXPECT_EQ(t.st.writer_lost, 0u);
    if (t.st.faults == 0) {
      EXPECT_STREQ(t.st.mode_text, "balance") << t.logs;
      continue;
    }
    const bool stale = std::string(t.st.reason_text).rfind("stale state", 0) == 0;
    const int64_t stall = probe.longest_ending_between(t.fault_seen_ns - kStallWindowNs, t.fault_seen_ns);
    ASSERT_TRUE(stale && stall >= kStallExcuseNs)
        << "a fault the machine does not explain: " << t.st.reason_text << "; the longest stall the probe saw in the "
        << kStallWindowNs / 1'000'000 << " ms before it: " << static_cast<double>(stall) * 1e-6 << " ms\n" << t.logs;
    ++stalled_trials;
    std::printf("trial %d ended on a stall of the machine (%.1f ms, the probe's); again\n", trials,
                static_cast<double>(stall) * 1e-6);
  }
  const double balanced_s = static_cast<double>(balanced_ns) * 1e-9;
  std::printf("balanced %.1f s in %d trials (%d ended by a stall of the machine): %llu samples, %llu polled\n",
              balanced_s, trials, stalled_trials, static_cast<unsigned long long>(cycles),
              static_cast<unsigned long long>(polled));
  // Half the minute at least: a machine that stalls more often than that tells nothing.
  ASSERT_GE(balanced_ns, kBalanceNs / 2) << "the machine stalled " << stalled_trials << " times";
  // The drops happened (about 1 % of the samples; binomial, so far from these bounds), and cost
  // no sample: one sample per period, polled or not.
  EXPECT_GT(polled, cycles / 400) << "the fault injection did not drop edges";
  EXPECT_LT(polled, cycles / 30);
  EXPECT_GT(static_cast<double>(cycles), 0.98 * balanced_s * 1e9 / static_cast<double>(kPeriodNs))
      << "samples were lost: fewer than one a period";
}

}  // namespace
}  // namespace cubed::test
