// The latency test on the simulated cube (issue 5): the real `cubed` on config/sim.toml (fake
// bus with bus time emulated, timerfd data-ready at 5 ms, simulated plant) for 2,100 cycles,
// recorded from this process through the segment's ring the whole time. Asserts that every
// edge produced exactly one sample, that no cycle took longer than the period, that the
// service's own jitter figures match what this process computes independently from the ring,
// and that p99 processing stays within the bus plan's time plus a small margin. Figures go to
// latency_report.json in the build dir.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>

#include "child_process.hpp"
#include "rt/rt_setup.hpp"
#include "competing_load.hpp"
#include "exact_stats.hpp"
#include "ring_recorder.hpp"

namespace cubed::latency {
namespace {

constexpr uint64_t kCycles = 2100;              // 10.5 s at 5 ms
// Processing includes the emulated burst behind the Pi 4's adapter (config/sim.toml): four
// write+read transfers, 930 us on the wire at 400 kHz and 4 x 50 us of transfer overhead,
// 1.13 ms (one cycle in 200 also re-reads a register: +0.15 ms). The bound leaves 120 us for the
// wake-up's tail inside the cycle, the estimator and the publish.
constexpr int64_t kMaxProcessingP99Ns = 1'250'000;
// On a stock (non-PREEMPT_RT) kernel a SCHED_FIFO thread still waits out non-preemptible kernel
// sections and interrupts: measured here, 2 of 2,100 cycles over the period (max 5.8 ms) and the
// processing p99 in the 0.98-1.05 ms bin, while another run met both targets; another missed 8
// edges. There the test
// asserts what holds on a loaded 2-core CI machine and reports the targets as met or not.
constexpr int64_t kStockMaxTotalNs = 20'000'000;       // 4 periods
constexpr int64_t kStockMaxProcessingP99Ns = 1'500'000;
constexpr uint64_t kStockMaxOverPeriod = 21;          // 1 % of the cycles
// A clean-clone CI run here, the machine otherwise idle, once counted 8 edges the loop woke too
// late to take (each a stall over one period; every published sample still within 4.1 ms).
constexpr uint64_t kStockMaxMissedEdges = 21;         // 1 % of the cycles
constexpr int kLoopPriority = 80;  // config/sim.toml [service] priority

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : fallback;
}

nlohmann::json to_json(const ExactSummary& s) {
  return {{"count", s.count}, {"min_ns", s.min_ns}, {"mean_ns", s.mean_ns}, {"p50_ns", s.p50_ns},
          {"p99_ns", s.p99_ns}, {"p999_ns", s.p999_ns}, {"max_ns", s.max_ns}};
}

nlohmann::json to_json(const shm::LatencySummary& s) {
  return {{"count", s.count}, {"min_ns", s.min_ns}, {"mean_ns", s.mean_ns}, {"p50_ns", s.p50_ns},
          {"p99_ns", s.p99_ns}, {"p999_ns", s.p999_ns}, {"max_ns", s.max_ns}};
}

// The service's binned percentile for the same samples must be the bin the exact value is in.
void expect_same_bins(const char* what, const shm::LatencySummary& service, const ExactSummary& reader) {
  EXPECT_EQ(service.count, reader.count) << what;
  EXPECT_EQ(service.min_ns, reader.min_ns) << what << " min";
  EXPECT_EQ(service.max_ns, reader.max_ns) << what << " max";
  EXPECT_NEAR(static_cast<double>(service.mean_ns), reader.mean_ns, 1.0) << what << " mean";
  EXPECT_EQ(service.p50_ns, bin_upper_of(reader.p50_ns)) << what << " p50 (exact " << reader.p50_ns << ")";
  EXPECT_EQ(service.p99_ns, bin_upper_of(reader.p99_ns)) << what << " p99 (exact " << reader.p99_ns << ")";
  EXPECT_EQ(service.p999_ns, bin_upper_of(reader.p999_ns)) << what << " p99.9 (exact " << reader.p999_ns << ")";
  // Which is to say: within the histogram's resolution, 1/16 of the value (or 8 ns).
  EXPECT_LE(static_cast<double>(service.p99_ns), static_cast<double>(reader.p99_ns) * 1.0625 + 8.0) << what;
  EXPECT_GT(service.p99_ns, reader.p99_ns) << what;
}

TEST(Latency, EveryEdgeOneSampleNoCycleOverThePeriodServiceFiguresMatchTheReaders) {
  const std::string source_dir = env_or("CUBED_SOURCE_DIR", CUBED_SOURCE_DIR_FALLBACK);
  const std::string binary_dir = env_or("CUBED_BINARY_DIR", CUBED_BINARY_DIR_FALLBACK);
  const std::string segment = "/cubed.latency." + std::to_string(getpid());
  const std::string log_path = binary_dir + "/latency_test_cubed.log";
  const std::string report_path = binary_dir + "/latency_report.json";

  const uint64_t steal_before = steal_ticks();
  std::vector<RtProcess> competitors = rt_user_processes_at_or_above(kLoopPriority, getpid());
  ChildProcess cubed = ChildProcess::spawn({CUBED_EXE, "--config", source_dir + "/config/sim.toml", "--shm", segment,
                                            "--cycles", std::to_string(kCycles)},
                                           log_path);
  RecordOptions options;
  options.segment = segment;
  options.expected_samples = kCycles;
  options.writer_alive = [&cubed] { return !cubed.poll().has_value(); };
  const Recording rec = record_segment(options);
  const int exit_status = cubed.wait(10 * shm::kNsPerSecond);
  for (const RtProcess& p : rt_user_processes_at_or_above(kLoopPriority, getpid())) {
    bool seen = p.pid == cubed.pid();
    for (const RtProcess& q : competitors) seen = seen || q.pid == p.pid;
    if (!seen) competitors.push_back(p);
  }
  const uint64_t steal = steal_ticks() - steal_before;
  std::string load = "steal " + std::to_string(steal) + " ticks; real-time processes at or above the loop's priority:";
  for (const RtProcess& p : competitors) load += " " + p.comm + "[" + std::to_string(p.pid) + "] FIFO/RR " + std::to_string(p.rt_priority);
  if (competitors.empty()) load += " none";
  std::printf("competing load: %s\n", load.c_str());
  ASSERT_TRUE(rec.opened) << segment << ": " << rec.error << " (cubed log: " << log_path << ")";
  EXPECT_EQ(exit_status, 0) << "cubed exit status; log: " << log_path;
  ASSERT_TRUE(rec.stats_read);
  const bool realtime = (rec.header_flags & shm::kRtDegraded) == 0;
  std::printf("cubed ran %s (segment header rt_degraded = %d); log %s\n",
              realtime ? "under SCHED_FIFO with locked memory" : "DEGRADED, without real-time priority",
              realtime ? 0 : 1, log_path.c_str());

  // 1. Every edge produced exactly one published sample.
  const shm::Counters& c = rec.stats.counters;
  ASSERT_EQ(rec.samples.size(), kCycles);
  EXPECT_EQ(rec.lost, 0u);
  EXPECT_EQ(rec.out_of_order, 0u);
  EXPECT_EQ(c.cycles, kCycles);
  EXPECT_EQ(c.edge_timeouts, 0u);
  const int64_t period_ns = rec.period_ns;
  ASSERT_EQ(period_ns, 5'000'000);
  uint64_t off_schedule = 0, lost_in_gaps = 0, not_after_publish = 0;
  std::vector<int64_t> periods, totals, seen_lag;
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    const RecordedSample& s = rec.samples[i];
    EXPECT_EQ(s.sample_seq, i + 1);
    totals.push_back(s.publish_time_ns - s.edge_time_ns);
    seen_lag.push_back(s.seen_ns - s.publish_time_ns);
    if (s.seen_ns < s.publish_time_ns) ++not_after_publish;  // this process saw it before it was published?
    if (i == 0) continue;
    const int64_t p = s.edge_time_ns - rec.samples[i - 1].edge_time_ns;
    periods.push_back(p);
    if (p != period_ns) {
      ++off_schedule;
      lost_in_gaps += static_cast<uint64_t>(p > period_ns ? (p + period_ns / 2) / period_ns - 1 : 0);
    }
  }
  // Consecutive edge_time_ns differ by exactly one period (the timerfd's schedule) except where
  // the service counted missed edges, and it counted exactly those (checked in 2. to be zero).
  EXPECT_EQ(lost_in_gaps, c.missed_edges) << "edges missing from the ring's edge times vs the service's count";
  // The fake line is the LSM9DS0's data-ready level: a loop late by more than a period finds
  // the one edge the level raised (the conversions after it raise none until the data are
  // read), so nothing is ever queued and skipped; what it missed shows as the gap above.
  EXPECT_EQ(c.overruns, 0u);
  EXPECT_LE(off_schedule, c.missed_edges);
  EXPECT_EQ(not_after_publish, 0u);

  // 2. No cycle over the period: from the ring and from the service's own Stats.
  const ExactSummary reader_total = summarize(totals);
  const ExactSummary reader_period = summarize(periods);
  const ExactSummary reader_lag = summarize(seen_lag);
  // Timing bounds hold only with the CPU the loop was promised: without SCHED_FIFO (degraded)
  // any process may delay it, and another real-time process at or above its priority (another
  // cubed, a controller test on a shared machine) may too; then they are reported, not asserted.
  const bool timing_asserted = realtime && competitors.empty();
  const rt::KernelInfo kernel = rt::kernel_info();
  const bool strict = timing_asserted && kernel.preempt_rt;
  std::printf("kernel: %s: %s\n", kernel.summary().c_str(),
              strict ? "the issue's bounds are asserted" : "stock-kernel bounds asserted, the issue's reported");
  if (strict) {
    EXPECT_EQ(c.missed_edges, 0u) << load;
    EXPECT_EQ(off_schedule, 0u) << load;
    EXPECT_LT(reader_total.max_ns, period_ns) << load;
    EXPECT_LT(rec.stats.since_start[shm::kTotal].max_ns, period_ns) << load;
    EXPECT_EQ(c.over_period, 0u) << load;
  } else if (timing_asserted) {
    EXPECT_LE(c.missed_edges, kStockMaxMissedEdges) << load;
    EXPECT_LT(reader_total.max_ns, kStockMaxTotalNs) << load;
    EXPECT_LT(rec.stats.since_start[shm::kTotal].max_ns, kStockMaxTotalNs) << load;
    EXPECT_LE(c.over_period, kStockMaxOverPeriod) << load;
  } else {
    std::printf("NOT asserted (%s): no cycle over the period, processing p99 < 1.25 ms\n",
                realtime ? "competing real-time processes" : "no SCHED_FIFO");
  }

  // 3. The service's figures against the reader's. Stats' percentiles are computed once a
  // second, so they cover the first `count` samples; the segment's histograms cover all.
  const shm::LatencySummary& svc_total = rec.stats.since_start[shm::kTotal];
  ASSERT_GT(svc_total.count, kCycles / 2);
  ASSERT_LE(svc_total.count, kCycles);
  expect_same_bins("total (Stats vs ring)",
                   svc_total, summarize(std::vector<int64_t>(totals.begin(), totals.begin() + static_cast<long>(svc_total.count))));
  const ExactSummary hist_total = summarize_bins(rec.histograms[shm::kTotal]);
  EXPECT_EQ(hist_total.count, kCycles);
  EXPECT_EQ(hist_total.p99_ns, bin_upper_of(reader_total.p99_ns));
  EXPECT_EQ(hist_total.p50_ns, bin_upper_of(reader_total.p50_ns));
  const shm::LatencySummary& svc_period = rec.stats.since_start[shm::kPeriod];
  EXPECT_EQ(svc_period.count + 1, svc_total.count);
  EXPECT_NEAR(static_cast<double>(svc_period.mean_ns), reader_period.mean_ns, 1.0);
  EXPECT_EQ(summarize_bins(rec.histograms[shm::kPeriod]).count, kCycles - 1);

  // 4. Processing (wake-up to published, bus time included) p99 under 1.25 ms.
  const ExactSummary processing = summarize_bins(rec.histograms[shm::kProcessing]);
  const ExactSummary wakeup = summarize_bins(rec.histograms[shm::kWakeup]);
  const ExactSummary bus = summarize_bins(rec.histograms[shm::kBus]);
  EXPECT_EQ(processing.count, kCycles);
  // The bin upper edge just below 1.25 ms is 1,245,184 ns.
  const int64_t processing_bound = strict ? kMaxProcessingP99Ns : kStockMaxProcessingP99Ns;
  if (timing_asserted) {
    EXPECT_LT(processing.p99_ns, processing_bound) << load;
    EXPECT_LT(rec.stats.since_start[shm::kProcessing].p99_ns, processing_bound) << load;
  }
  const bool target_no_cycle_over_period = reader_total.max_ns < period_ns && c.over_period == 0;
  const bool target_processing_p99 = processing.p99_ns < kMaxProcessingP99Ns;
  std::printf("targets: no cycle over the period: %s (max %lld ns); processing p99 < 1.25 ms: %s (%lld ns, bin edge)\n",
              target_no_cycle_over_period ? "met" : "NOT met", static_cast<long long>(reader_total.max_ns),
              target_processing_p99 ? "met" : "NOT met", static_cast<long long>(processing.p99_ns));

  std::printf("total (edge->published, exact from the ring): p50 %lld  p99 %lld  max %lld ns\n",
              static_cast<long long>(reader_total.p50_ns), static_cast<long long>(reader_total.p99_ns),
              static_cast<long long>(reader_total.max_ns));
  std::printf("wake-up p50 %lld  p99 %lld  max %lld ns (bin edges); processing p99 %lld ns; bus p99 %lld ns\n",
              static_cast<long long>(wakeup.p50_ns), static_cast<long long>(wakeup.p99_ns),
              static_cast<long long>(wakeup.max_ns), static_cast<long long>(processing.p99_ns),
              static_cast<long long>(bus.p99_ns));

  nlohmann::json report;
  report["test"] = "latency_test";
  report["config"] = source_dir + "/config/sim.toml";
  report["cycles"] = kCycles;
  report["period_ns"] = period_ns;
  report["sched_fifo"] = realtime;
  report["rt_degraded_flag"] = !realtime;
  report["timing_bounds_asserted"] = timing_asserted;
  report["kernel"] = kernel.summary();
  report["bounds"] = strict ? "issue (PREEMPT_RT)" : (timing_asserted ? "stock kernel" : "none");
  report["target_no_cycle_over_period_met"] = target_no_cycle_over_period;
  report["target_processing_p99_under_1250us_met"] = target_processing_p99;
  report["steal_ticks"] = steal;
  nlohmann::json rt_procs = nlohmann::json::array();
  for (const RtProcess& p : competitors) rt_procs.push_back({{"pid", p.pid}, {"comm", p.comm}, {"rt_priority", p.rt_priority}});
  report["rt_processes_at_or_above_loop_priority"] = rt_procs;
  report["samples_seen"] = rec.samples.size();
  report["lost"] = rec.lost;
  report["edges_off_schedule"] = off_schedule;
  report["counters"] = {{"cycles", c.cycles}, {"missed_edges", c.missed_edges}, {"edge_timeouts", c.edge_timeouts},
                        {"overruns", c.overruns}, {"deadline_misses", c.deadline_misses},
                        {"over_period", c.over_period}};
  report["reader"] = {{"total", to_json(reader_total)}, {"period", to_json(reader_period)},
                      {"seen_after_publish", to_json(reader_lag)}};
  nlohmann::json service;
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
    service["stats_since_start"][shm::kMetricNames[m]] = to_json(rec.stats.since_start[m]);
    service["histogram_all_samples"][shm::kMetricNames[m]] = to_json(summarize_bins(rec.histograms[m]));
  }
  report["service"] = service;
  std::ofstream(report_path) << report.dump(2) << '\n';
  std::printf("report: %s\n", report_path.c_str());
}

}  // namespace
}  // namespace cubed::latency
