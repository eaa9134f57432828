// The latency test on the simulated cube: the real `cubed` on config/sim.toml (fake bus with bus
// time emulated, timerfd data-ready at 5 ms, simulated plant) for 2,100 cycles, recorded from
// this process through the segment's ring, while a probe (StallProbe: a SCHED_FIFO thread on
// every CPU, waking each millisecond) measures what the platform does to any real-time thread in
// the same seconds. Asserts that every edge produced exactly one sample, that the service's own
// jitter figures match what this process computes from the ring, that cubed's timing tails stay
// within the probe's plus the burst (docs/testing.md "Timing bounds"), and the absolute targets
// (no cycle over the period, no edge missed) when the probe shows the platform left room for
// them. A second run slows cubed's loop and asserts that the same bounds catch it. Figures go to
// latency_report.json in the build dir.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>

#include "child_process.hpp"
#include "competing_load.hpp"
#include "exact_stats.hpp"
#include "ring_recorder.hpp"
#include "rt/rt_setup.hpp"
#include "stall_probe.hpp"

namespace cubed::latency {
namespace {

constexpr uint64_t kCycles = 2100;  // 10.5 s at 5 ms
constexpr int kLoopPriority = 80;   // config/sim.toml [service] priority
// One above the loop: a probe that cubed's own cycle could hold up would excuse a slow cubed.
constexpr int kProbePriority = kLoopPriority + 1;

// What one cycle needs on the simulated cube's bus (config/sim.toml, bcm2835 at 400 kHz): four
// write+read transfers, 930 us on the wire and 4 x 50 us of transfer overhead; one cycle in 200
// also re-reads a register (+150 us); the estimator, the publish and the clock reads take the
// rest of the margin. The bounds below add the platform's tail, as the probe saw it, to this.
constexpr int64_t kPlanBurstNs = 1'130'000;
constexpr int64_t kRereadNs = 150'000;
constexpr int64_t kComputeMarginNs = 250'000;
constexpr int64_t kCycleBudgetNs = kPlanBurstNs + kRereadNs + kComputeMarginNs;
// A stall the probe saw can have hit cubed anywhere in its cycle, and the probe samples each CPU
// once a millisecond: a maximum may exceed the probe's by up to a tick and a wake-up more.
constexpr int64_t kMaxSlackNs = 2'000'000;
// The probe records each wake-up later than this as a stall of the machine, with its time.
constexpr int64_t kStallThresholdNs = 150'000;
// A cycle slower than its work and a wake-up's margin is slow; slow with no stall of the machine
// in its window is the service's own. An interrupt's work on the loop's CPU (a storage device's
// completions under stress-ng --io) can slow a cycle between two of the probe's ticks, unseen by
// it: up to 2 % may be so. A loop slowed itself makes them all slow.
constexpr int64_t kSlowCycleNs = kCycleBudgetNs + 500'000;
constexpr uint64_t kMaxUnexplainedSlow = kCycles / 50;
constexpr double kTailFactor = 1.5;          // p99 of a wake-up: 1.5 x the probe's (an instant each)
constexpr int64_t kWakeupSlackNs = 200'000;  // timerfd + read against clock_nanosleep

// The slowed run: every transfer costs 800 us instead of 50, a busy wait inside cubed's cycle
// (the fake bus spends a transfer's time on the caller's CPU) that the probe does not feel.
constexpr int kSlowTransferOverheadUs = 800;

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

// One run of cubed beside the probe, and what both measured.
struct LatencyRun {
  std::string log_path;
  int exit_status = -1;
  Recording rec;
  ExactSummary probe;          // the platform's wake-up lateness (exact, all CPUs)
  bool probe_realtime = false;
  std::string probe_stalls;    // the stalls the probe saw, in words
  std::vector<Stall> stalls;   // each CPU's wake-ups later than kStallThresholdNs
  uint64_t probe_stalls_over_2ms = 0;
  uint64_t slow_cycles = 0;         // from the second sample: edge->published over kSlowCycleNs
  uint64_t unexplained_slow = 0;    // ... with no stall of the probe's in their window
  uint64_t clean_cycles = 0;        // cycles with no stall in their window
  int64_t all_after_first_max_ns = 0;  // edge->published max from the second sample on, stalls or not
  bool realtime = false;       // cubed ran SCHED_FIFO (segment header)
  std::vector<RtProcess> competitors;
  uint64_t steal = 0;
  std::string load;            // competing load, in words
  ExactSummary total, period, seen_lag;          // exact, from the ring
  ExactSummary wakeup, processing, bus;          // exact, from the ring's cycle timing (edges only)
  ExactSummary wakeup_bins, processing_bins, bus_bins;  // the segment's histograms (bin upper edges)
  ExactSummary loop_total, loop_wakeup, loop_processing; // exact, from the second sample on, and only the
                                                         // cycles no stall of the machine touched
  // The samples with an edge, as the service's jitter accounting counts them: edge->published in
  // order, and each one's period from the sample before it (edge or poll).
  std::vector<int64_t> edge_totals;
  ExactSummary edge_total, edge_period;
  uint64_t off_schedule = 0, lost_in_gaps = 0, not_after_publish = 0;

  // Timing is asserted only with the CPU the loop was promised (SCHED_FIFO, no other real-time
  // process at or above it) and a probe that ran real-time itself, on the machine, not under an
  // emulator (whose speed is not the cube's).
  bool timing_asserted() const {
    return realtime && probe_realtime && competitors.empty() && std::getenv("CUBED_TEST_EMULATOR") == nullptr;
  }
  // The absolute targets are the platform's to allow: a stall the probe saw, plus a cycle's
  // work, must fit in the period.
  bool platform_left_room() const { return probe.max_ns + kCycleBudgetNs < rec.period_ns; }
  int64_t first_total_ns() const {
    return rec.samples.empty() ? 0 : rec.samples[0].publish_time_ns - rec.samples[0].edge_time_ns;
  }
};

LatencyRun run_cubed(const std::string& config, const std::string& tag) {
  const std::string binary_dir = env_or("CUBED_BINARY_DIR", CUBED_BINARY_DIR_FALLBACK);
  LatencyRun run;
  run.log_path = binary_dir + "/latency_test_" + tag + "_cubed.log";
  const std::string segment = "/cubed.latency." + std::to_string(getpid()) + "." + tag;
  const StallProbe probe(kProbePriority, kStallThresholdNs);
  run.probe_realtime = probe.realtime();
  const int64_t start_ns = shm::monotonic_ns();
  const uint64_t steal_before = steal_ticks();
  run.competitors = rt_user_processes_at_or_above(kLoopPriority, getpid());
  ChildProcess cubed = ChildProcess::spawn(
      {CUBED_EXE, "--config", config, "--shm", segment, "--cycles", std::to_string(kCycles)}, run.log_path);
  RecordOptions options;
  options.segment = segment;
  options.expected_samples = kCycles;
  options.writer_alive = [&cubed] { return !cubed.poll().has_value(); };
  run.rec = record_segment(options);
  run.exit_status = cubed.wait(10 * shm::kNsPerSecond);
  run.probe = probe.lateness();
  run.stalls = probe.stalls_ending_between(start_ns, shm::monotonic_ns());
  for (const Stall& st : run.stalls)
    if (st.length_ns >= 2'000'000) run.probe_stalls_over_2ms += 1;
  run.probe_stalls = std::to_string(run.stalls.size()) + " over " + std::to_string(kStallThresholdNs / 1000) +
                     " us, " + std::to_string(run.probe_stalls_over_2ms) + " over 2 ms, the longest " +
                     std::to_string(run.probe.max_ns / 1000) + " us";
  for (const RtProcess& p : rt_user_processes_at_or_above(kLoopPriority, getpid())) {
    bool seen = p.pid == cubed.pid();
    for (const RtProcess& q : run.competitors) seen = seen || q.pid == p.pid;
    if (!seen) run.competitors.push_back(p);
  }
  run.steal = steal_ticks() - steal_before;
  run.load = "steal " + std::to_string(run.steal) + " ticks; real-time processes at or above the loop's priority:";
  for (const RtProcess& p : run.competitors)
    run.load += " " + p.comm + "[" + std::to_string(p.pid) + "] FIFO/RR " + std::to_string(p.rt_priority);
  if (run.competitors.empty()) run.load += " none";
  run.load += "; probe stalls: " + run.probe_stalls;
  run.realtime = (run.rec.header_flags & shm::kRtDegraded) == 0;

  std::vector<int64_t> periods, totals, seen_lag, wakeups, processing, bus, tail_totals, tail_wakeups, tail_processing,
      edge_periods;
  const int64_t period_ns = run.rec.period_ns;
  for (std::size_t i = 0; i < run.rec.samples.size(); ++i) {
    const RecordedSample& s = run.rec.samples[i];
    totals.push_back(s.publish_time_ns - s.edge_time_ns);
    if ((s.status & shm::kEdgeMissed) == 0) {  // as the service's histograms: cycles with an edge
      run.edge_totals.push_back(totals.back());
      if (i > 0) edge_periods.push_back(s.edge_time_ns - run.rec.samples[i - 1].edge_time_ns);
      wakeups.push_back(s.wake_time_ns - s.edge_time_ns);
      processing.push_back(s.publish_time_ns - s.wake_time_ns);
      bus.push_back(s.bus_ns);
    }
    // The first sample's edge is the start-up's: the data-ready level rose while cubed was still
    // starting (the timerfd runs from when the line was opened), so its latency measures the
    // start-up, not the loop. The bounds judge the loop from the second sample on.
    // A stall the probe saw touches this cycle if it overlaps [edge, published]; the probe saw it
    // from its first late tick, up to a tick after the stall began.
    if (i > 0) {
      bool touched = false;
      for (const Stall& st : run.stalls)
        touched = touched || (st.start_ns - StallProbe::kTickNs < s.publish_time_ns && st.end_ns() > s.edge_time_ns);
      const bool slow = totals.back() > kSlowCycleNs;
      run.slow_cycles += slow ? 1 : 0;
      run.unexplained_slow += slow && !touched ? 1 : 0;
      if (!touched) {
        ++run.clean_cycles;
        tail_totals.push_back(totals.back());
        if ((s.status & shm::kEdgeMissed) == 0) {
          tail_wakeups.push_back(wakeups.back());
          tail_processing.push_back(processing.back());
        }
      }
    }
    seen_lag.push_back(s.seen_ns - s.publish_time_ns);
    if (s.seen_ns < s.publish_time_ns) ++run.not_after_publish;  // seen before it was published?
    if (i == 0) continue;
    const int64_t p = s.edge_time_ns - run.rec.samples[i - 1].edge_time_ns;
    periods.push_back(p);
    if (p != period_ns) {
      ++run.off_schedule;
      run.lost_in_gaps += static_cast<uint64_t>(p > period_ns ? (p + period_ns / 2) / period_ns - 1 : 0);
    }
  }
  run.total = summarize(totals);
  run.period = summarize(periods);
  run.seen_lag = summarize(seen_lag);
  run.wakeup = summarize(wakeups);
  run.processing = summarize(processing);
  run.bus = summarize(bus);
  run.wakeup_bins = summarize_bins(run.rec.histograms[shm::kWakeup]);
  run.processing_bins = summarize_bins(run.rec.histograms[shm::kProcessing]);
  run.bus_bins = summarize_bins(run.rec.histograms[shm::kBus]);
  run.loop_total = summarize(tail_totals);
  for (std::size_t i = 1; i < totals.size(); ++i) run.all_after_first_max_ns = std::max(run.all_after_first_max_ns, totals[i]);
  run.loop_wakeup = summarize(tail_wakeups);
  run.loop_processing = summarize(tail_processing);
  run.edge_total = summarize(run.edge_totals);
  run.edge_period = summarize(edge_periods);
  return run;
}

// A timing tail of cubed against its bound from the probe's tail.
struct Bound {
  const char* what;
  int64_t cubed_ns;
  int64_t probe_ns;
  int64_t bound_ns;
  bool met() const { return cubed_ns <= bound_ns; }
};

std::vector<Bound> tail_bounds(const LatencyRun& r) {
  const auto scaled = [](int64_t ns) { return static_cast<int64_t>(kTailFactor * static_cast<double>(ns)); };
  return {
      {"slow cycles no stall explains", static_cast<int64_t>(r.unexplained_slow), static_cast<int64_t>(r.slow_cycles),
       static_cast<int64_t>(kMaxUnexplainedSlow)},
      {"edge->published max", r.all_after_first_max_ns, r.probe.max_ns, r.probe.max_ns + kCycleBudgetNs + kMaxSlackNs},
      {"edge->published p99", r.loop_total.p99_ns, r.probe.p99_ns, scaled(r.probe.p99_ns) + kCycleBudgetNs},
      {"wake-up->published p99", r.loop_processing.p99_ns, r.probe.p99_ns, scaled(r.probe.p99_ns) + kCycleBudgetNs},
      {"wake-up p99", r.loop_wakeup.p99_ns, r.probe.p99_ns, scaled(r.probe.p99_ns) + kWakeupSlackNs},
  };
}

void print_side_by_side(const char* title, const LatencyRun& r) {
  std::printf("%s: cubed %s; %s\n", title, r.realtime ? "SCHED_FIFO" : "DEGRADED (no SCHED_FIFO)", r.load.c_str());
  std::printf("  probe (FIFO %d, each CPU, 1 ms ticks, exact): %llu wake-ups, p50 %lld  p99 %lld  max %lld ns\n",
              kProbePriority, static_cast<unsigned long long>(r.probe.count), static_cast<long long>(r.probe.p50_ns),
              static_cast<long long>(r.probe.p99_ns), static_cast<long long>(r.probe.max_ns));
  std::printf("  %-36s %12s %12s %12s\n", "(ns; the first row counts cycles)", "cubed", "probe", "bound");
  for (const Bound& b : tail_bounds(r))
    std::printf("  %-36s %12lld %12lld %12lld %s\n", b.what, static_cast<long long>(b.cubed_ns),
                static_cast<long long>(b.probe_ns), static_cast<long long>(b.bound_ns), b.met() ? "" : "OVER");
  std::printf("  all exact, from the ring, from the second sample on (the first sample's edge is the start-up's: "
              "edge->published %lld ns); the p99s over the %llu cycles no stall touched\n  bus p99 %lld ns; cycles over the period %llu; missed edges %llu; the platform %s\n",
              static_cast<long long>(r.first_total_ns()), static_cast<unsigned long long>(r.clean_cycles),
              static_cast<long long>(r.bus.p99_ns), static_cast<unsigned long long>(r.rec.stats.counters.over_period),
              static_cast<unsigned long long>(r.rec.stats.counters.missed_edges),
              r.platform_left_room() ? "left room for every cycle within the period (asserted)"
                                     : "stalled past the period less a cycle's work (not asserted)");
}

nlohmann::json report_of(const LatencyRun& r) {
  nlohmann::json j;
  j["sched_fifo"] = r.realtime;
  j["timing_bounds_asserted"] = r.timing_asserted();
  j["platform_left_room"] = r.platform_left_room();
  j["steal_ticks"] = r.steal;
  j["probe"] = {{"priority", kProbePriority}, {"realtime", r.probe_realtime}, {"lateness", to_json(r.probe)},
                {"stalls_over_2ms", r.probe_stalls}};
  nlohmann::json rt_procs = nlohmann::json::array();
  for (const RtProcess& p : r.competitors)
    rt_procs.push_back({{"pid", p.pid}, {"comm", p.comm}, {"rt_priority", p.rt_priority}});
  j["rt_processes_at_or_above_loop_priority"] = rt_procs;
  nlohmann::json bounds = nlohmann::json::array();
  for (const Bound& b : tail_bounds(r))
    bounds.push_back({{"what", b.what}, {"cubed_ns", b.cubed_ns}, {"probe_ns", b.probe_ns}, {"bound_ns", b.bound_ns},
                      {"met", b.met()}});
  j["bounds"] = bounds;
  const shm::Counters& c = r.rec.stats.counters;
  j["samples_seen"] = r.rec.samples.size();
  j["lost"] = r.rec.lost;
  j["edges_off_schedule"] = r.off_schedule;
  j["cycles_no_stall_touched"] = r.clean_cycles;
  j["counters"] = {{"cycles", c.cycles},         {"missed_edges", c.missed_edges},
                   {"edge_timeouts", c.edge_timeouts}, {"overruns", c.overruns},
                   {"deadline_misses", c.deadline_misses}, {"over_period", c.over_period}};
  j["reader"] = {{"total", to_json(r.total)},         {"period", to_json(r.period)},
                 {"wakeup", to_json(r.wakeup)},       {"processing", to_json(r.processing)},
                 {"bus", to_json(r.bus)},             {"seen_after_publish", to_json(r.seen_lag)}};
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
    j["service"]["stats_since_start"][shm::kMetricNames[m]] = to_json(r.rec.stats.since_start[m]);
    j["service"]["histogram_all_samples"][shm::kMetricNames[m]] = to_json(summarize_bins(r.rec.histograms[m]));
  }
  return j;
}

void write_report(const std::string& name, const nlohmann::json& j) {
  const std::string path = env_or("CUBED_BINARY_DIR", CUBED_BINARY_DIR_FALLBACK) + "/" + name;
  std::ofstream(path) << j.dump(2) << '\n';
  std::printf("report: %s\n", path.c_str());
}

// The service's binned percentile for the same samples must be the bin the exact value is in,
// clamped to the exact extremes as the service does (rt/jitter.cpp: a bin's edge never reads
// above the maximum).
void expect_same_bins(const char* what, const shm::LatencySummary& service, const ExactSummary& reader) {
  const auto binned = [&](int64_t ns) { return std::clamp(bin_upper_of(ns), reader.min_ns, reader.max_ns); };
  EXPECT_EQ(service.count, reader.count) << what;
  EXPECT_EQ(service.min_ns, reader.min_ns) << what << " min";
  EXPECT_EQ(service.max_ns, reader.max_ns) << what << " max";
  EXPECT_NEAR(static_cast<double>(service.mean_ns), reader.mean_ns, 1.0) << what << " mean";
  EXPECT_EQ(service.p50_ns, binned(reader.p50_ns)) << what << " p50 (exact " << reader.p50_ns << ")";
  EXPECT_EQ(service.p99_ns, binned(reader.p99_ns)) << what << " p99 (exact " << reader.p99_ns << ")";
  EXPECT_EQ(service.p999_ns, binned(reader.p999_ns)) << what << " p99.9 (exact " << reader.p999_ns << ")";
  // Which is to say: within the histogram's resolution, 1/16 of the value (or 8 ns).
  EXPECT_LE(static_cast<double>(service.p99_ns), static_cast<double>(reader.p99_ns) * 1.0625 + 8.0) << what;
  EXPECT_GE(service.p99_ns, reader.p99_ns) << what;
}

std::string sim_config() { return env_or("CUBED_SOURCE_DIR", CUBED_SOURCE_DIR_FALLBACK) + "/config/sim.toml"; }

TEST(Latency, EveryEdgeOneSampleTailsWithinThePlatformsServiceFiguresMatchTheReaders) {
  const LatencyRun r = run_cubed(sim_config(), "nominal");
  print_side_by_side("latency", r);
  ASSERT_TRUE(r.rec.opened) << r.rec.error << " (cubed log: " << r.log_path << ")";
  EXPECT_EQ(r.exit_status, 0) << "cubed exit status; log: " << r.log_path;
  ASSERT_TRUE(r.rec.stats_read);
  const rt::KernelInfo kernel = rt::kernel_info();
  std::printf("kernel: %s\n", kernel.summary().c_str());

  // 1. Every edge produced exactly one published sample, in order: one sample per conversion,
  // taken at its edge or, when the edge came too late (a stall of the machine), polled.
  const shm::Counters& c = r.rec.stats.counters;
  ASSERT_EQ(r.rec.samples.size(), kCycles);
  EXPECT_EQ(r.rec.lost, 0u);
  EXPECT_EQ(r.rec.out_of_order, 0u);
  EXPECT_EQ(c.cycles, kCycles);
  ASSERT_EQ(r.rec.period_ns, 5'000'000);
  for (std::size_t i = 0; i < r.rec.samples.size(); ++i) ASSERT_EQ(r.rec.samples[i].sample_seq, i + 1);
  EXPECT_EQ(r.edge_totals.size() + c.edge_timeouts, kCycles) << "a sample is an edge's or a poll's";
  // Consecutive edge_time_ns differ by exactly one period (the timerfd's schedule) except where
  // conversions went unread: the service's missed edges are those gaps and the polls.
  EXPECT_EQ(r.lost_in_gaps + c.edge_timeouts, c.missed_edges)
      << "edges missing from the ring's edge times (+ polls) vs the service's count";
  // The fake line is the LSM9DS0's data-ready level: a loop late by more than a period finds
  // the one edge the level raised (the conversions after it raise none until the data are
  // read), so nothing is ever queued and skipped; what it missed shows as the gap above.
  EXPECT_EQ(c.overruns, 0u);
  EXPECT_LE(r.off_schedule, c.missed_edges);
  EXPECT_EQ(r.not_after_publish, 0u);

  // 2. cubed's tails within the platform's, and the absolute targets where the platform allowed them.
  if (r.timing_asserted()) {
    for (const Bound& b : tail_bounds(r))
      EXPECT_LE(b.cubed_ns, b.bound_ns) << b.what << " (probe " << b.probe_ns << " ns); " << r.load;
    if (r.platform_left_room()) {
      // No conversion went unread (a late edge is polled a quarter period late, on the grid).
      EXPECT_EQ(r.lost_in_gaps, 0u) << r.load;
      EXPECT_EQ(r.off_schedule, 0u) << r.load;
      EXPECT_LT(r.all_after_first_max_ns, r.rec.period_ns) << r.load;
      // The service counts the start-up's first sample too.
      EXPECT_LE(c.over_period, r.first_total_ns() > r.rec.period_ns ? 1u : 0u) << r.load;
    }
  } else {
    std::printf("timing NOT asserted: %s\n",
                !r.realtime || !r.probe_realtime ? "no SCHED_FIFO here"
                : r.competitors.empty()          ? "under an emulator"
                                                 : "competing real-time processes");
  }

  // 3. The service's figures against the reader's. Stats' percentiles are computed once a
  // second, so they cover the first `count` samples; the segment's histograms cover all.
  const shm::LatencySummary& svc_total = r.rec.stats.since_start[shm::kTotal];
  const uint64_t edges = r.edge_totals.size();
  ASSERT_GT(svc_total.count, edges / 2);
  ASSERT_LE(svc_total.count, edges);
  expect_same_bins("total (Stats vs ring)", svc_total,
                   summarize(std::vector<int64_t>(r.edge_totals.begin(),
                                                  r.edge_totals.begin() + static_cast<long>(svc_total.count))));
  const ExactSummary hist_total = summarize_bins(r.rec.histograms[shm::kTotal]);
  EXPECT_EQ(hist_total.count, edges);
  EXPECT_EQ(hist_total.p99_ns, bin_upper_of(r.edge_total.p99_ns));
  EXPECT_EQ(hist_total.p50_ns, bin_upper_of(r.edge_total.p50_ns));
  const shm::LatencySummary& svc_period = r.rec.stats.since_start[shm::kPeriod];
  EXPECT_EQ(svc_period.count + 1, svc_total.count);
  EXPECT_EQ(summarize_bins(r.rec.histograms[shm::kPeriod]).count, r.edge_period.count);
  EXPECT_EQ(summarize_bins(r.rec.histograms[shm::kPeriod]).p50_ns, bin_upper_of(r.edge_period.p50_ns));
  // The ring's cycle timing is what the service's histograms counted, bin for bin.
  EXPECT_EQ(r.wakeup.count, edges);
  EXPECT_EQ(r.wakeup_bins.count, edges);
  EXPECT_EQ(r.processing_bins.count, edges);
  for (const auto& [what, exact, bins] : {std::tuple{"wake-up", r.wakeup, r.wakeup_bins},
                                          std::tuple{"processing", r.processing, r.processing_bins},
                                          std::tuple{"bus", r.bus, r.bus_bins}}) {
    EXPECT_EQ(bins.p50_ns, bin_upper_of(exact.p50_ns)) << what;
    EXPECT_EQ(bins.p99_ns, bin_upper_of(exact.p99_ns)) << what;
    EXPECT_EQ(bins.max_ns, bin_upper_of(exact.max_ns)) << what;
  }

  nlohmann::json report = report_of(r);
  report["test"] = "latency_test";
  report["config"] = sim_config();
  report["cycles"] = kCycles;
  report["kernel"] = kernel.summary();
  write_report("latency_report.json", report);
}

// The bounds must tell a slow service from a slow platform: with cubed's own cycle slowed, the
// probe's tail stays what it was and cubed's tails go over their bounds.
TEST(Latency, ASlowedLoopIsCaughtByTheBoundsThatPassTheNominalOne) {
  if (std::getenv("CUBED_TEST_EMULATOR") != nullptr)
    GTEST_SKIP() << "under an emulator (" << std::getenv("CUBED_TEST_EMULATOR") << ") timing is not asserted";
  const std::string binary_dir = env_or("CUBED_BINARY_DIR", CUBED_BINARY_DIR_FALLBACK);
  const std::filesystem::path dir = binary_dir + "/latency_slowed";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "sim.toml.d");
  std::filesystem::copy_file(sim_config(), dir / "sim.toml");
  std::ofstream(dir / "sim.toml.d" / "90-slow.toml")
      << "[bus]\ntransfer_overhead_us = " << kSlowTransferOverheadUs << "\n";

  const LatencyRun r = run_cubed((dir / "sim.toml").string(), "slowed");
  print_side_by_side("latency, loop slowed", r);
  ASSERT_TRUE(r.rec.opened) << r.rec.error << " (cubed log: " << r.log_path << ")";
  ASSERT_TRUE(r.rec.stats_read);
  if (!r.timing_asserted()) GTEST_SKIP() << "timing is not asserted here: " << r.load;
  // A slowdown of 3 ms a cycle cannot be told from a machine that stalls real-time threads for
  // longer than the period (stress-ng --io beside it does here): then the run tells nothing.
  if (!r.platform_left_room())
    GTEST_SKIP() << "the machine stalled real-time threads by " << r.probe.max_ns / 1000
                 << " us, more than the period leaves beside a cycle's work: " << r.load;
  // The slowdown is in the bus figures (a busy wait per transfer), so the run is what it says.
  EXPECT_GT(r.bus.p50_ns, kPlanBurstNs + 4 * (kSlowTransferOverheadUs - 50) * 1000 * 9 / 10) << r.load;
  const std::vector<Bound> bounds = tail_bounds(r);
  for (const Bound& b : bounds) {
    if (std::string(b.what).find("p99") == std::string::npos || std::string(b.what).find("published") == std::string::npos)
      continue;
    EXPECT_FALSE(b.met()) << b.what << ": " << b.cubed_ns << " ns within the bound " << b.bound_ns
                          << " ns although the loop was slowed; " << r.load;
  }
  nlohmann::json report = report_of(r);
  report["test"] = "latency_test (loop slowed)";
  report["transfer_overhead_us"] = kSlowTransferOverheadUs;
  write_report("latency_report_slowed.json", report);
}

}  // namespace
}  // namespace cubed::latency
