// A lost data-ready edge costs a quarter period and no sample. The loop built as main.cpp
// builds it on config/sim.toml, with every 7th edge's interrupt lost: the fake line keeps the
// LSM9DS0's level high until a read (as the chip does), so without the loop's poll no edge
// would ever come again. Each lost edge must be polled about 1.25 periods after the edge
// before it, with fresh data from the chip that drives the line, and the next edge must come.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "config/config.hpp"
#include "config_copy.hpp"
#include "estimator/estimator.hpp"
#include "loop/hardware.hpp"
#include "loop/simulation_plugin.hpp"
#include "loop/loop.hpp"
#include "lsm9ds0/driver.hpp"
#include "rt/log_queue.hpp"

namespace cubed::test {
namespace {

constexpr uint64_t kCycles = 700;  // 3.5 s: 100 lost edges

TEST(LostEdge, EveryLostEdgeIsPolledAQuarterPeriodLateAndNoSampleIsLost) {
  const std::string shm_name = "/cubed.lost_edge." + std::to_string(getpid());
  const std::string config_path =
      write_sim_config_copy({{"name", "\"" + shm_name + "\""}, {"drop_every_nth", "7"}},
                            binary_dir() + "/loop_lost_edge_test.toml");
  const config::Config cfg = config::load_config(config_path);
  service::load_simulation_plugin(CUBED_SIM_PLUGIN);  // as cubed finds it beside itself
  ASSERT_EQ(cfg.data_ready.drop_every_nth, 7u);
  ASSERT_EQ(cfg.data_ready.timeout_periods, 1.25);
  const int64_t period_ns = 5'000'000;
  const sched_param fifo{80};
  const bool rt = ::sched_setscheduler(0, SCHED_FIFO, &fifo) == 0;

  shm::SegmentWriter segment = shm::SegmentWriter::create(cfg.shm.name, shm::WriterInfo{period_ns, shm::kSimulated});
  service::Hardware hardware = service::open_hardware(cfg);
  lsm9ds0::Lsm9ds0Pair sensors(*hardware.bus, cfg.lsm9ds0);
  sensors.start();
  estimator::Estimator estimator(cfg.estimator, cfg.calibration);
  auto log_queue = std::make_unique<rt::LoopLogQueue>();
  service::LoopParams params{period_ns, period_ns, cfg.data_ready.timeout_periods, kCycles};
  service::Loop loop(params, *hardware.data_ready, sensors, estimator, cfg.calibration, segment, *log_queue);
  segment.set_running();
  const int64_t start_ns = shm::monotonic_ns();
  for (uint64_t c = 0; c < kCycles; ++c) loop.cycle();
  const int64_t took_ns = shm::monotonic_ns() - start_ns;
  const sched_param other{0};
  ::sched_setscheduler(0, SCHED_OTHER, &other);

  shm::SegmentReader reader = shm::SegmentReader::open(cfg.shm.name);
  shm::Stats stats{};
  ASSERT_EQ(reader.read_stats(stats), shm::ReadResult::ok);
  shm::RingCursor cursor = reader.ring_cursor_from(1);
  uint64_t polled = 0, seq = 0;
  int64_t previous_edge = 0, worst_poll_delay_ns = 0, worst_gap_ns = 0, previous_publish = 0;
  std::vector<int64_t> poll_delays;
  bool polled_before = false;
  for (shm::RingSample s{}; cursor.next(s).status == shm::RingStatus::sample;) {
    EXPECT_EQ(s.state.sample_seq, seq + 1) << "no sample skipped";
    seq = s.state.sample_seq;
    if (s.state.status & shm::kEdgeMissed) {
      ++polled;
      // Polled at the wake-up time: how long after the edge before it.
      if (!polled_before && previous_edge != 0) {
        worst_poll_delay_ns = std::max(worst_poll_delay_ns, s.state.edge_time_ns - previous_edge);
        poll_delays.push_back(s.state.edge_time_ns - previous_edge);
      }
      EXPECT_NE(s.state.status & shm::kSensor1Ok, 0u) << "sample " << s.state.sample_seq;
    }
    if (previous_publish != 0) worst_gap_ns = std::max(worst_gap_ns, s.state.publish_time_ns - previous_publish);
    polled_before = (s.state.status & shm::kEdgeMissed) != 0;
    previous_edge = s.state.edge_time_ns;
    previous_publish = s.state.publish_time_ns;
  }
  std::printf("%llu cycles in %.3f s: %llu polled after a lost edge (counters: %llu timeouts, %llu stale samples); "
              "poll at most %.3f ms after the edge before it, longest gap between publishes %.3f ms (SCHED_FIFO %s)\n",
              static_cast<unsigned long long>(kCycles), static_cast<double>(took_ns) * 1e-9,
              static_cast<unsigned long long>(polled), static_cast<unsigned long long>(stats.counters.edge_timeouts),
              static_cast<unsigned long long>(stats.counters.stale_samples),
              static_cast<double>(worst_poll_delay_ns) * 1e-6, static_cast<double>(worst_gap_ns) * 1e-6,
              rt ? "yes" : "no");
  EXPECT_EQ(seq, kCycles);
  EXPECT_EQ(polled, stats.counters.edge_timeouts);
  // Every 7th of 700 edges lost: 100 polls (a loaded machine's own lost edges add a few).
  EXPECT_GE(polled, 95u);
  EXPECT_LE(polled, 130u);
  // One sample per period, polled or not: 700 samples take 700 periods (not 800 or more).
  EXPECT_LT(took_ns, static_cast<int64_t>(kCycles) * period_ns + 300'000'000);
  // Polled a quarter period after the missing edge (1.25 periods after the one before), never
  // sooner; a loaded machine's wake-up adds to it, and a cycle that came a period late moves
  // the poll a period on (its read swallowed that edge), so the typical poll is asserted.
  ASSERT_FALSE(poll_delays.empty());
  std::sort(poll_delays.begin(), poll_delays.end());
  const int64_t median = poll_delays[poll_delays.size() / 2];
  std::printf("poll after the edge before it: min %.3f ms, median %.3f ms\n", static_cast<double>(poll_delays.front()) * 1e-6,
              static_cast<double>(median) * 1e-6);
  EXPECT_GE(poll_delays.front(), period_ns + period_ns / 4 - 100'000) << "a poll came before its quarter period";
  EXPECT_LT(median, period_ns + period_ns / 4 + 2'000'000) << "the polls came late";
}

}  // namespace
}  // namespace cubed::test
