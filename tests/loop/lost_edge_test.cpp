// A lost or late data-ready edge (or a late loop) costs a quarter period and no sample, and
// never the sample's time. The loop built as main.cpp builds it on config/sim.toml, with every 7th edge's
// interrupt lost (or delivered half a period late): the fake line keeps the LSM9DS0's level
// high until a read (as the chip does), so without the loop's poll no edge would ever come
// again. Each such edge must be polled about 1.25 periods after the edge before it, with fresh
// data from the chip that drives the line, and stamped with its conversion's time (the fake's
// edges fall on k·period exactly, so every dt is a whole number of periods); a late interrupt
// of a conversion already polled must not become a second sample of it.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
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
#include "stall_probe.hpp"

namespace cubed::test {
namespace {

constexpr uint64_t kCycles = 700;  // 3.5 s: 100 lost (or late) edges
constexpr int64_t kPeriodNs = 5'000'000;
constexpr int kProbePriority = 90;  // above the loop's 80: it sees the machine's stalls, not the loop's

// The data-ready as the loop sees it, with each wait's outcome, the edge's time and the time
// it returned; and, to make the loop late, every n-th edge handed over only 1.3 periods after
// it (a loop woken late).
class RecordingDataReady final : public hw::DataReady {
 public:
  struct Wait {
    hw::Edge::Kind kind;
    int64_t edge_ns;
    int64_t returned_ns;
  };
  RecordingDataReady(hw::DataReady& inner, uint32_t stall_every_nth_edge)
      : inner_(inner), stall_every_nth_(stall_every_nth_edge) {
    waits_.reserve(4 * kCycles);
  }
  hw::Edge wait(int64_t timeout_ns) noexcept override {
    const hw::Edge e = inner_.wait(timeout_ns);
    if (e.kind == hw::Edge::Kind::edge && stall_every_nth_ != 0 && ++edges_ % stall_every_nth_ == 0) {
      while (shm::monotonic_ns() < e.edge_time_ns + kPeriodNs * 13 / 10) {
      }
    }
    if (waits_.size() < waits_.capacity()) waits_.push_back({e.kind, e.edge_time_ns, shm::monotonic_ns()});
    return e;
  }
  const char* name() const noexcept override { return inner_.name(); }
  const std::vector<Wait>& waits() const { return waits_; }

 private:
  hw::DataReady& inner_;
  uint32_t stall_every_nth_;
  uint64_t edges_ = 0;
  std::vector<Wait> waits_;
};

struct LoopRun {
  std::vector<shm::State> samples;
  std::vector<RecordingDataReady::Wait> waits;
  shm::Counters counters{};
  int64_t took_ns = 0;
  bool rt = false;
  // What the machine took meanwhile (docs/testing.md "Timing bounds"): the stalls the probe saw
  // during the run, summed over its CPUs (an upper bound), and its own median wake-up lateness.
  int64_t stalled_ns = 0;
  int64_t probe_p50_ns = 0;
  // The bound on the run's length: one sample a period, plus slack, plus the machine's stalls.
  int64_t took_bound_ns() const { return static_cast<int64_t>(kCycles) * kPeriodNs + 300'000'000 + stalled_ns; }
};

// kCycles cycles of the loop on sim.toml with these [data_ready] keys replaced.
LoopRun run_loop(const std::string& label, const std::map<std::string, std::string>& data_ready,
                 uint32_t stall_every_nth_edge = 0) {
  const std::string shm_name = "/cubed.lost_edge." + label + "." + std::to_string(getpid());
  std::map<std::string, std::string> keys = data_ready;
  keys["name"] = "\"" + shm_name + "\"";
  const std::string config_path = write_sim_config_copy(keys, binary_dir() + "/loop_lost_edge_test." + label + ".toml");
  const config::Config cfg = config::load_config(config_path);
  service::load_simulation_plugin(CUBED_SIM_PLUGIN);  // as cubed finds it beside itself
  EXPECT_EQ(cfg.data_ready.timeout_periods, 1.25);
  EXPECT_EQ(cfg.service.period_ns(), kPeriodNs);
  LoopRun run;
  const sched_param fifo{80};
  run.rt = ::sched_setscheduler(0, SCHED_FIFO, &fifo) == 0;
  {
    shm::SegmentWriter segment =
        shm::SegmentWriter::create(cfg.shm.name, shm::WriterInfo{kPeriodNs, shm::kSimulated});
    service::Hardware hardware = service::open_hardware(cfg);
    RecordingDataReady recording(*hardware.data_ready, stall_every_nth_edge);
    lsm9ds0::Lsm9ds0Pair sensors(*hardware.bus, cfg.lsm9ds0);
    sensors.start();
    estimator::Estimator estimator(cfg.estimator, cfg.calibration);
    auto log_queue = std::make_unique<rt::LoopLogQueue>();
    service::LoopParams params{kPeriodNs, kPeriodNs, cfg.data_ready.timeout_periods, kCycles};
    service::Loop loop(params, recording, sensors, estimator, cfg.calibration, segment, *log_queue);
    segment.set_running();
    const latency::StallProbe probe(kProbePriority, 1'000'000);
    const int64_t start_ns = shm::monotonic_ns();
    for (uint64_t c = 0; c < kCycles; ++c) loop.cycle();
    const int64_t end_ns = shm::monotonic_ns();
    run.took_ns = end_ns - start_ns;
    for (const latency::Stall& stall : probe.stalls_ending_between(start_ns, end_ns)) run.stalled_ns += stall.length_ns;
    run.probe_p50_ns = probe.lateness().p50_ns;
    const sched_param other{0};
    ::sched_setscheduler(0, SCHED_OTHER, &other);

    shm::SegmentReader reader = shm::SegmentReader::open(cfg.shm.name);
    shm::Stats stats{};
    EXPECT_EQ(reader.read_stats(stats), shm::ReadResult::ok);
    run.counters = stats.counters;
    shm::RingCursor cursor = reader.ring_cursor_from(1);
    for (shm::RingSample s{}; cursor.next(s).status == shm::RingStatus::sample;) run.samples.push_back(s.state);
    run.waits = recording.waits();
  }
  return run;
}

// What every run must show: one sample per cycle, in order, each at a later conversion than the
// one before, a whole number of periods on (to a tenth of a period): a poll is stamped with the
// conversion it read, not the wake-up.
void expect_sample_times_on_the_conversion_grid(const LoopRun& run, bool with_polls = true) {
  ASSERT_EQ(run.samples.size(), kCycles);
  uint64_t polled_dt_checked = 0;
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const shm::State& s = run.samples[i];
    EXPECT_EQ(s.sample_seq, i + 1) << "no sample skipped";
    if (i == 0) continue;
    const shm::State& before = run.samples[i - 1];
    const int64_t dt = s.edge_time_ns - before.edge_time_ns;
    const bool polled = ((s.status | before.status) & shm::kEdgeMissed) != 0;
    ASSERT_GT(dt, kPeriodNs / 2) << "sample " << s.sample_seq << (polled ? " (at a poll)" : "")
                                 << ": edge_time_ns not a later conversion than the sample before";
    const int64_t periods = (dt + kPeriodNs / 2) / kPeriodNs;
    EXPECT_LE(std::llabs(dt - periods * kPeriodNs), kPeriodNs / 10)
        << "sample " << s.sample_seq << (polled ? " (at a poll)" : "") << ": dt " << dt << " ns";
    if (polled) ++polled_dt_checked;
  }
  if (with_polls) {
    EXPECT_GT(polled_dt_checked, 0u);
  }
}

uint64_t polled(const LoopRun& run) {
  return static_cast<uint64_t>(std::count_if(run.samples.begin(), run.samples.end(),
                                             [](const shm::State& s) { return (s.status & shm::kEdgeMissed) != 0; }));
}

TEST(LostEdge, EveryLostEdgeIsPolledAQuarterPeriodLateStampedAtItsConversionAndNoSampleIsLost) {
  const LoopRun run = run_loop("lost", {{"drop_every_nth", "7"}});
  expect_sample_times_on_the_conversion_grid(run);
  const uint64_t polls = polled(run);
  std::printf("%llu cycles in %.3f s: %llu polled after a lost edge (counters: %llu timeouts, %llu stale samples) "
              "(SCHED_FIFO %s)\n",
              static_cast<unsigned long long>(kCycles), static_cast<double>(run.took_ns) * 1e-9,
              static_cast<unsigned long long>(polls), static_cast<unsigned long long>(run.counters.edge_timeouts),
              static_cast<unsigned long long>(run.counters.stale_samples), run.rt ? "yes" : "no");
  EXPECT_EQ(polls, run.counters.edge_timeouts);
  // Every 7th of 700 edges lost: 100 polls (a loaded machine's own lost edges add a few).
  EXPECT_GE(polls, 95u);
  EXPECT_LE(polls, 130u);
  // One sample per period, polled or not: 700 samples take 700 periods (not 800 or more).
  EXPECT_LT(run.took_ns, run.took_bound_ns()) << "the machine stalled " << run.stalled_ns << " ns of it";
  for (const shm::State& s : run.samples) {
    if (s.status & shm::kEdgeMissed) {
      EXPECT_NE(s.status & shm::kSensor1Ok, 0u) << "sample " << s.sample_seq;
    }
  }

  // When each poll woke: a quarter period after the missing edge (1.25 periods after the one
  // before), never sooner. One wait per sample here (nothing late to pass over); a loaded
  // machine's wake-up adds to it, and a cycle that came a period late moves the poll a period
  // on (its read swallowed that edge), so the typical poll is asserted.
  ASSERT_EQ(run.waits.size(), kCycles);
  std::vector<int64_t> poll_delays;
  for (std::size_t i = 1; i < kCycles; ++i) {
    const bool poll = run.waits[i].kind == hw::Edge::Kind::timeout;
    ASSERT_EQ(poll, (run.samples[i].status & shm::kEdgeMissed) != 0) << "wait " << i << " is sample " << i + 1;
    if (poll && (run.samples[i - 1].status & shm::kEdgeMissed) == 0)
      poll_delays.push_back(run.waits[i].returned_ns - run.samples[i - 1].edge_time_ns);
  }
  ASSERT_FALSE(poll_delays.empty());
  std::sort(poll_delays.begin(), poll_delays.end());
  const int64_t median = poll_delays[poll_delays.size() / 2];
  std::printf("poll after the edge before it: min %.3f ms, median %.3f ms (the probe's median lateness %.3f ms, "
              "its stalls %.3f ms in all)\n",
              static_cast<double>(poll_delays.front()) * 1e-6, static_cast<double>(median) * 1e-6,
              static_cast<double>(run.probe_p50_ns) * 1e-6, static_cast<double>(run.stalled_ns) * 1e-6);
  EXPECT_GE(poll_delays.front(), kPeriodNs + kPeriodNs / 4 - 100'000) << "a poll came before its quarter period";
  EXPECT_LT(median, kPeriodNs + kPeriodNs / 4 + 2'000'000 + run.probe_p50_ns) << "the polls came late";
}

// Every 7th interrupt half a period late (a late interrupt thread): the loop polls that
// conversion a quarter period after it, then the late edge arrives, stamped with the same
// conversion. It is passed over (counted with the edges not taken), and the next conversion's
// edge is the next sample, one period on.
TEST(LostEdge, ALateEdgeOfAConversionAlreadyPolledIsNotASecondSample) {
  const LoopRun run = run_loop("late", {{"delay_every_nth", "7"}, {"delay_periods", "0.5"}});
  expect_sample_times_on_the_conversion_grid(run);
  const uint64_t polls = polled(run);
  std::printf("%llu cycles in %.3f s: %llu polled before their late edge; %llu edges not taken (overruns), "
              "%zu waits (SCHED_FIFO %s)\n",
              static_cast<unsigned long long>(kCycles), static_cast<double>(run.took_ns) * 1e-9,
              static_cast<unsigned long long>(polls), static_cast<unsigned long long>(run.counters.overruns),
              run.waits.size(), run.rt ? "yes" : "no");
  EXPECT_GE(polls, 90u);
  EXPECT_LE(polls, 130u);
  // Each late edge of a polled conversion was waited past: one more wait, and one more edge
  // not taken, per poll (less the polls a loaded machine made for edges it swallowed itself).
  EXPECT_GE(run.counters.overruns, polls * 9 / 10);
  EXPECT_GE(run.waits.size(), kCycles + polls * 9 / 10);
  EXPECT_LT(run.took_ns, run.took_bound_ns()) << "the machine stalled " << run.stalled_ns << " ns of it";
}

// Every 50th edge taken 1.3 periods late (the loop woken late): its read gets the conversion
// after the edge's (sensor 1's accelerometer overwrote it: ZYXOR, the overrun letter), and
// that later conversion's time, the last on the grid before the wake-up, is the sample's.
TEST(LostEdge, ALateReadIsStampedWithTheConversionItGot) {
  const LoopRun run = run_loop("stalled", {}, 50);
  expect_sample_times_on_the_conversion_grid(run, false);
  ASSERT_EQ(run.waits.size(), kCycles);
  uint64_t late = 0;
  for (std::size_t i = 0; i < kCycles; ++i) {
    const RecordingDataReady::Wait& w = run.waits[i];
    const shm::State& s = run.samples[i];
    if (w.kind != hw::Edge::Kind::edge || w.returned_ns - w.edge_ns < kPeriodNs * 13 / 10) continue;
    ++late;
    EXPECT_NE(s.status & shm::kOverrun, 0u) << "sample " << s.sample_seq << " read a newer conversion";
    // The newest conversion before the wake-up: edge + k periods, k >= 1 (1 for the injected
    // 1.3 periods; more when the machine stalled the loop further, as qemu does).
    const int64_t after_edge_ns = s.edge_time_ns - w.edge_ns;
    EXPECT_EQ(after_edge_ns % kPeriodNs, 0) << "sample " << s.sample_seq << " off the conversion grid";
    EXPECT_GE(after_edge_ns, kPeriodNs) << "sample " << s.sample_seq << " kept the edge's time";
    EXPECT_GT(s.edge_time_ns, w.returned_ns - kPeriodNs) << "sample " << s.sample_seq << ": an older conversion";
    EXPECT_LE(s.edge_time_ns, s.publish_time_ns) << "sample " << s.sample_seq;
  }
  std::printf("%llu of %llu cycles woken 1.3 periods after their edge; overrun samples %llu\n",
              static_cast<unsigned long long>(late), static_cast<unsigned long long>(kCycles),
              static_cast<unsigned long long>(run.counters.overrun_samples));
  EXPECT_GE(late, kCycles / 50 - 1);
}

}  // namespace
}  // namespace cubed::test
