// A lost data-ready edge costs a quarter period, never a fall: the real cubed on the simulated
// cube with 1 % of its edges' interrupts lost at random ([data_ready] drop_fraction; the fake
// line keeps the LSM9DS0's level high until the loop's poll reads the data, as the chip does),
// and the real cube-balancer, which jumps the cube up and must then balance it for 60 s without
// a fault. The figures (edges polled, late samples, the longest gap) are printed.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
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

namespace cubed::test {
namespace {

constexpr int64_t kPeriodNs = 5'000'000;
constexpr int64_t kBalanceNs = 60'000'000'000;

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

TEST(DroppedEdges, OnePercentLostBalancesSixtySecondsWithoutAFault) {
  if (std::getenv("CUBED_TEST_EMULATOR") != nullptr)
    GTEST_SKIP() << "under an emulator (" << std::getenv("CUBED_TEST_EMULATOR")
                 << ") the 5 ms loop does not keep real time; the timing is tested natively";
  // A real-time chain on a shared 2-core VM can be starved by the machine itself (the demo
  // trials saw one 40 ms stall of cubed's SCHED_FIFO loop): the balancer then faults on a
  // stale state, as it must. Such a trial is run again, up to three; any other fault fails.
  for (int attempt = 1; attempt <= 3; ++attempt) {
  const std::string shm = "/cubed.dropped." + std::to_string(::getpid()) + "." + std::to_string(attempt);
  const std::string cubed_log = work_dir() + "/dropped_cubed.log";
  const std::string balancer_log = work_dir() + "/dropped_balancer.log";
  latency::ChildProcess cubed =
      latency::ChildProcess::spawn({CUBED_EXE, "--config", sim_config_with("drop_fraction", "drop_fraction = 0.01", "sim_dropping.toml"), "--shm", shm}, cubed_log);
  std::optional<shm::SegmentReader> state = open_within([&] { return shm::SegmentReader::open(shm); }, 5'000'000'000);
  ASSERT_TRUE(state) << "cubed never created " << shm << ":\n" << tail(cubed_log);
  latency::ChildProcess balancer = latency::ChildProcess::spawn(
      {CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--auto-start"},
      balancer_log);
  // As systemd/cube-balancer.service runs it: SCHED_FIFO 70, below cubed's loop (80).
  const sched_param fifo70{70};
  if (::sched_setscheduler(balancer.pid(), SCHED_FIFO, &fifo70) != 0)
    GTEST_SKIP() << "SCHED_FIFO not permitted here: a starved controller would fault for the machine, not the edges";
  auto controller = open_within(
      [&] { return shm::ChannelReader<shm::ControllerStatus>::open(shm + ".controller"); }, 5'000'000'000);
  ASSERT_TRUE(controller) << "cube-balancer never published its status:\n" << tail(balancer_log);

  // The jump-up (about 1.5 s), then 60 s of balancing.
  shm::ControllerStatus st{};
  int64_t balancing_since = 0;
  const int64_t start = shm::monotonic_ns();
  shm::Stats at_balance{};
  while (shm::monotonic_ns() - start < kBalanceNs + 10'000'000'000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (controller->read(st) != shm::ReadResult::ok) continue;
    if (st.faults != 0) break;
    if (balancing_since == 0 && std::string(st.mode_text) == "balance") {
      balancing_since = shm::monotonic_ns();
      ASSERT_EQ(state->read_stats(at_balance), shm::ReadResult::ok);
    }
    if (balancing_since != 0 && shm::monotonic_ns() - balancing_since >= kBalanceNs) break;
  }
  shm::Stats stats{};
  ASSERT_EQ(state->read_stats(stats), shm::ReadResult::ok);
  balancer.signal(SIGTERM);
  balancer.wait(2'000'000'000);
  cubed.signal(SIGTERM);
  cubed.wait(2'000'000'000);

  const uint64_t cycles = stats.counters.cycles - at_balance.counters.cycles;
  const uint64_t polled = stats.counters.edge_timeouts - at_balance.counters.edge_timeouts;
  const double balanced_s = balancing_since ? static_cast<double>(shm::monotonic_ns() - balancing_since) * 1e-9 : 0;
  std::printf("balanced %.1f s with 1%% of the edges dropped: %llu samples, %llu polled after a lost edge; "
              "controller: mode %s (%s), faults %llu, late samples %llu (held %llu cycles), writer lost %llu, "
              "longest gap between samples %.2f ms\n",
              balanced_s, static_cast<unsigned long long>(cycles), static_cast<unsigned long long>(polled),
              st.mode_text, st.reason_text, static_cast<unsigned long long>(st.faults),
              static_cast<unsigned long long>(st.late_samples), static_cast<unsigned long long>(st.held_cycles),
              static_cast<unsigned long long>(st.writer_lost), static_cast<double>(st.longest_gap_ns) * 1e-6);
  if (st.faults != 0 && std::string(st.reason_text).rfind("stale state", 0) == 0 && attempt < 3) {
    std::printf("trial %d: stale state (cubed alive, no sample within 2 + max_late_periods: the machine stalled); "
                "again\n%s\n", attempt, tail(cubed_log, 600).c_str());
    continue;
  }
  ASSERT_NE(balancing_since, 0) << "never balanced\ncube-balancer:\n" << tail(balancer_log) << "\ncubed:\n" << tail(cubed_log);
  EXPECT_EQ(st.faults, 0u) << "cube-balancer:\n" << tail(balancer_log) << "\ncubed:\n" << tail(cubed_log);
  EXPECT_STREQ(st.mode_text, "balance");
  EXPECT_EQ(st.writer_lost, 0u);
  // The drops happened (about 1 % of 12 000 edges; binomial, so far from 0), and cost no sample:
  // one sample per period, polled or not.
  EXPECT_GT(polled, 30u) << "the fault injection did not drop edges";
  EXPECT_LT(polled, 400u);
  EXPECT_GT(static_cast<double>(cycles), 0.98 * balanced_s * 1e9 / static_cast<double>(kPeriodNs))
      << "samples were lost: fewer than one a period";
  return;
  }
}

}  // namespace
}  // namespace cubed::test
