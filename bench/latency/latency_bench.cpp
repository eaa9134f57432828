// latency_bench: one latency run of the real cubed, with cyclictest as the platform's floor.
//
//   latency_bench --cubed PATH --config FILE [--duration S] [--label NAME] [--json FILE]
//                 [--cyclictest EXE|""] [--cpu N] [--priority P] [--side-by-side CPU]
//                 [--readers N [--reader-cmd "cubestat --watch --shm {shm}"]]
//   latency_bench --wake-path nanosleep|timerfd --side-by-side CPU [--cpu N] [--duration S] ...
//                 the wait mechanism alone (probe/wake_path.hpp) in cubed's place, beside cyclictest
//   latency_bench --summarize FILE --prefix NAME   the side-by-side runs' ratios: each, median, spread
//   latency_bench --spin-reader SHM      a reader process that spins on the hot block
//
// By default cyclictest runs first, for the same duration at the same period, priority and CPU,
// then cubed: one after the other on the same CPU, because two SCHED_FIFO 80 threads on one CPU
// would delay each other and neither figure would be the floor. --side-by-side CPU runs them at
// the same time instead, cyclictest on that other CPU: the same seconds of the machine for both
// (scripts/bench.sh swaps the CPUs from run to run). Whatever load the caller puts on the machine
// runs through both. cubed's wake-up is exact, from each ring slot's cycle timing (wake-up time
// minus the edge, for the samples with an edge), as cyclictest's is to the microsecond. Prints the
// jitter table and the ratios; appends the run to the JSON file under its label.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "child_process.hpp"
#include "competing_load.hpp"
#include "cyclictest_run.hpp"
#include "exact_stats.hpp"
#include "jitter_table.hpp"
#include "ring_recorder.hpp"
#include "wake_path.hpp"

using namespace cubed;
using namespace cubed::latency;

namespace {

std::optional<shm::SegmentReader> open_within(const std::string& name, int64_t timeout_ns) {
  const int64_t deadline = shm::monotonic_ns() + timeout_ns;
  for (;;) {
    try {
      return shm::SegmentReader::open(name);
    } catch (const shm::SegmentError&) {
      if (shm::monotonic_ns() > deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
}

// A reader as a controller written carelessly would be: spins on the hot block, no sleep.
int spin_reader(const std::string& name) {
  auto reader = open_within(name, 10 * shm::kNsPerSecond);
  if (!reader) {
    std::fprintf(stderr, "spin reader: %s did not appear\n", name.c_str());
    return 1;
  }
  uint64_t reads = 0, busy = 0;
  shm::State s{};
  while (reader->writer_state() != shm::WriterState::stopped) {
    for (int i = 0; i < 1000; ++i) {
      if (reader->read_state(s) == shm::ReadResult::ok) ++reads;
      else ++busy;
    }
  }
  std::printf("spin reader: %llu consistent reads, %llu busy, last sample %llu\n",
              static_cast<unsigned long long>(reads), static_cast<unsigned long long>(busy),
              static_cast<unsigned long long>(s.sample_seq));
  return 0;
}

nlohmann::json summary_json(const shm::LatencySummary& s) {
  return {{"count", s.count}, {"min_ns", s.min_ns}, {"mean_ns", s.mean_ns}, {"p50_ns", s.p50_ns},
          {"p99_ns", s.p99_ns}, {"p999_ns", s.p999_ns}, {"max_ns", s.max_ns}};
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

std::vector<std::string> split_words(const std::string& command) {
  std::istringstream in(command);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

// cyclictest truncates each latency to whole microseconds (rt-tests' calcdiff divides the ns
// difference by 1000), so its N µs stands for [N, N+1) µs: an exact figure compares with the middle.
double cyclictest_ns(int64_t us) { return (static_cast<double>(us) + 0.5) * 1000.0; }

// The side-by-side runs of a JSON file whose labels start with `prefix`: each run's p99 and max
// ratios, then their median and spread (min to max).
int summarize_side_by_side(const std::string& path, const std::string& prefix) {
  nlohmann::json all;
  try {
    std::ifstream(path) >> all;
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "latency_bench: %s: not a benchmark file: %s\n", path.c_str(), e.what());
    return 1;
  }
  std::vector<double> p99, p50;
  std::printf("%-14s %9s %9s %9s %9s %8s %8s\n", "run", "p50 us", "ct p50", "p99 us", "ct p99", "p50 x", "p99 x");
  for (const auto& [label, run] : all.items()) {
    if (label.rfind(prefix, 0) != 0 || !run.contains("wakeup_exact_ratio_to_cyclictest")) continue;
    const nlohmann::json& r = run["wakeup_exact_ratio_to_cyclictest"];
    p99.push_back(r["p99"].get<double>());
    p50.push_back(r["p50"].get<double>());
    const std::string what = run.contains("wake_path") ? run["wake_path"].get<std::string>() + " alone, grid +" +
                                                             std::to_string(run.value("phase_ns", 0) / 1000) + " us"
                                                       : "cubed";
    std::printf("%-14s %9.1f %9lld %9.1f %9lld %7.2fx %7.2fx  (%s on CPU %d)\n", label.c_str(),
                run["wakeup_exact_ns"]["p50_ns"].get<double>() / 1e3, run["cyclictest"]["p50_us"].get<long long>(),
                run["wakeup_exact_ns"]["p99_ns"].get<double>() / 1e3, run["cyclictest"]["p99_us"].get<long long>(),
                p50.back(), p99.back(), what.c_str(), run.value("cubed_cpu", -1));
  }
  if (p99.empty()) {
    std::fprintf(stderr, "latency_bench: no side-by-side runs labelled %s* in %s\n", prefix.c_str(), path.c_str());
    return 1;
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  std::printf("%s* / cyclictest over %zu runs: p99 median %.2fx (spread %.2fx .. %.2fx), p50 median %.2fx "
              "(%.2fx .. %.2fx)\n",
              prefix.c_str(), p99.size(), median(p99), *std::min_element(p99.begin(), p99.end()), *std::max_element(p99.begin(), p99.end()),
              median(p50), *std::min_element(p50.begin(), p50.end()), *std::max_element(p50.begin(), p50.end()));
  return 0;
}

void add_run(const std::string& json_path, const std::string& label, const nlohmann::json& run) {
  if (json_path.empty()) return;
  nlohmann::json all = nlohmann::json::object();
  if (std::ifstream in(json_path); in) {
    try {
      in >> all;
    } catch (const nlohmann::json::exception&) {
      all = nlohmann::json::object();
    }
  }
  all[label] = run;
  std::ofstream(json_path) << all.dump(2) << '\n';
}

nlohmann::json exact_json(const ExactSummary& e) {
  return {{"count", e.count}, {"p50_ns", e.p50_ns}, {"p99_ns", e.p99_ns}, {"p999_ns", e.p999_ns},
          {"max_ns", e.max_ns}, {"mean_ns", e.mean_ns}};
}

// The wait mechanism alone on `cpu` while cyclictest runs on `side_cpu`, in the same seconds:
// the same figures and JSON keys as a side-by-side run of cubed, so --summarize reads both.
int wake_path_beside_cyclictest(WakePath path, int cpu, int side_cpu, int priority, int64_t period_ns,
                                int64_t phase_ns, int duration_s, const std::string& cyclictest_exe, const std::string& label,
                                const std::string& log_dir, const std::string& json_path) {
  CyclictestOptions o;
  o.exe = cyclictest_exe;
  o.interval_us = period_ns / 1000;
  o.priority = priority;
  o.cpu = side_cpu;
  o.duration_s = duration_s;
  const std::string hist = log_dir + "/cyclictest_" + label + ".hist";
  ChildProcess ct_proc = ChildProcess::spawn(cyclictest_argv(o, hist), log_dir + "/cyclictest_" + label + ".log");
  const WakePathResult w = run_wake_path({path, cpu, priority, period_ns, duration_s, phase_ns});
  const int status = ct_proc.wait(static_cast<int64_t>(duration_s + 20) * shm::kNsPerSecond);
  std::ifstream in(hist);
  std::stringstream text;
  text << in.rdbuf();
  const CyclictestResult ct = parse_cyclictest_histogram(text.str());
  if (!w.error.empty() || !w.realtime) {
    std::fprintf(stderr, "latency_bench: %s wait on CPU %d: %s\n", to_string(path), cpu, w.error.c_str());
    return 1;
  }
  if (status != 0 || !ct.ok) {
    std::fprintf(stderr, "latency_bench: cyclictest exit %d: %s\n", status, ct.error.c_str());
    return 1;
  }
  const ExactSummary& e = w.after_read;
  std::printf("%s: %s wait alone on CPU %d (%.0f us past whole periods), cyclictest on CPU %d, %d s, FIFO %d\n",
              label.c_str(), to_string(path), cpu, phase_ns / 1e3, side_cpu, duration_s, priority);
  std::printf("  woken        p50 %.1f us  p99 %.1f us  max %.1f us\n", w.woken.p50_ns / 1e3, w.woken.p99_ns / 1e3,
              w.woken.max_ns / 1e3);
  if (path == WakePath::timerfd)
    std::printf("  after read   p50 %.1f us  p99 %.1f us  max %.1f us  (where cubed stamps its wake-up)\n",
                e.p50_ns / 1e3, e.p99_ns / 1e3, e.max_ns / 1e3);
  std::printf("  cyclictest   p50 %lld us  p99 %lld us  max %lld us\n", static_cast<long long>(ct.p50_us),
              static_cast<long long>(ct.p99_us), static_cast<long long>(ct.max_us));
  const double e50 = ratio(static_cast<double>(e.p50_ns), cyclictest_ns(ct.p50_us));
  const double e99 = ratio(static_cast<double>(e.p99_ns), cyclictest_ns(ct.p99_us));
  const double emax = ratio(static_cast<double>(e.max_ns), cyclictest_ns(ct.max_us));
  std::printf("  / cyclictest p50 %.2fx  p99 %.2fx  max %.2fx\n", e50, e99, emax);
  nlohmann::json run;
  run["side_by_side"] = true;
  run["wake_path"] = to_string(path);
  run["phase_ns"] = phase_ns;
  run["cubed_cpu"] = cpu;
  run["cyclictest_cpu"] = side_cpu;
  run["duration_s"] = duration_s;
  run["wakeup_exact_ns"] = exact_json(e);
  run["woken_exact_ns"] = exact_json(w.woken);
  run["cyclictest"] = {{"samples", ct.samples}, {"p50_us", ct.p50_us}, {"p99_us", ct.p99_us},
                       {"p999_us", ct.p999_us}, {"max_us", ct.max_us}, {"overflows", ct.overflows}};
  run["wakeup_exact_ratio_to_cyclictest"] = {{"p50", e50}, {"p99", e99}, {"max", emax}};
  add_run(json_path, label, run);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"latency_bench: cubed's loop latency on the simulated cube against cyclictest", "latency_bench"};
  std::string cubed_exe, config, label = "run", json_path, cyclictest_exe = "cyclictest", reader_cmd, spin_shm;
  std::string log_dir = ".", summarize_path, summarize_prefix = "side";
  int duration_s = 30, cpu = 1, priority = 80, readers = 0, side_cpu = -2;
  double period_ms = 5.0;
  app.add_option("--cubed", cubed_exe, "The cubed executable");
  app.add_option("--config", config, "cubed's configuration (a copy of sim.toml with [service] cpu set)");
  app.add_option("--duration", duration_s, "Seconds for cyclictest and again for cubed")->check(CLI::PositiveNumber);
  app.add_option("--period-ms", period_ms, "The config's period_ms (cyclictest interval and cubed --cycles)");
  app.add_option("--label", label, "Name of this run in the table and the JSON file");
  app.add_option("--json", json_path, "Add this run to FILE (a JSON object keyed by label)");
  app.add_option("--cyclictest", cyclictest_exe, "cyclictest executable; empty: skip it");
  app.add_option("--cpu", cpu, "CPU for cyclictest (use the config's [service] cpu); -1: not pinned");
  app.add_option("--priority", priority, "SCHED_FIFO priority for cyclictest (the config's [service] priority)");
  app.add_option("--readers", readers, "Reader processes on the segment while cubed runs");
  app.add_option("--reader-cmd", reader_cmd, "Reader command, {shm} = segment name (default: --spin-reader)");
  app.add_option("--log-dir", log_dir, "Directory for the children's logs");
  app.add_option("--spin-reader", spin_shm, "Run as a spinning reader of segment SHM");
  app.add_option("--side-by-side", side_cpu, "Run cyclictest at the same time as cubed, on this other CPU");
  app.add_option("--summarize", summarize_path, "Print the side-by-side runs of FILE: ratios, median, spread");
  app.add_option("--prefix", summarize_prefix, "With --summarize: the runs whose labels start so");
  std::string wake_path;
  double phase_us = 0;
  app.add_option("--phase-us", phase_us, "With --wake-path: its schedule this far off whole periods (default 0)");
  app.add_option("--wake-path", wake_path, "Instead of cubed, time this wait alone on --cpu (with --side-by-side)")
      ->check(CLI::IsMember({"nanosleep", "timerfd"}));
  CLI11_PARSE(app, argc, argv);
  if (!spin_shm.empty()) return spin_reader(spin_shm);
  if (!summarize_path.empty()) return summarize_side_by_side(summarize_path, summarize_prefix);
  const bool side_by_side = side_cpu != -2;
  if (!wake_path.empty()) {
    if (!side_by_side || cyclictest_exe.empty()) {
      std::fprintf(stderr, "latency_bench: --wake-path runs beside cyclictest: give --side-by-side CPU\n");
      return 2;
    }
    return wake_path_beside_cyclictest(wake_path == "timerfd" ? WakePath::timerfd : WakePath::nanosleep, cpu,
                                       side_cpu, priority, static_cast<int64_t>(period_ms * 1e6),
                                       static_cast<int64_t>(phase_us * 1e3), duration_s,
                                       cyclictest_exe, label, log_dir, json_path);
  }
  if (cubed_exe.empty() || config.empty()) {
    std::fprintf(stderr, "latency_bench: --cubed and --config are required\n");
    return 2;
  }
  const auto period_ns = static_cast<int64_t>(period_ms * 1e6);

  try {
    // Another real-time process at or above the loop's priority (another cubed, a controller
    // test on a shared machine) delays both cyclictest and cubed: say so beside the figures.
    std::vector<RtProcess> competitors = rt_user_processes_at_or_above(priority, getpid());
    const uint64_t steal_before = steal_ticks();

    // 1. The floor: cyclictest at the same period and priority, alone on the CPU first, or
    // (side by side) on the other CPU while cubed runs.
    std::optional<CyclictestResult> ct;
    std::optional<ChildProcess> ct_proc;
    const std::string hist = log_dir + "/cyclictest_" + label + ".hist";
    const auto read_cyclictest = [&](int status) {
      std::ifstream in(hist);
      std::stringstream text;
      text << in.rdbuf();
      ct = parse_cyclictest_histogram(text.str());
      if (status != 0 || !ct->ok)
        std::fprintf(stderr, "latency_bench: cyclictest exit %d: %s (see %s/cyclictest_%s.log)\n", status,
                     ct->error.c_str(), log_dir.c_str(), label.c_str());
    };
    if (!cyclictest_exe.empty()) {
      CyclictestOptions o;
      o.exe = cyclictest_exe;
      o.interval_us = period_ns / 1000;
      o.priority = priority;
      o.cpu = side_by_side ? side_cpu : cpu;
      o.duration_s = duration_s;
      ct_proc = ChildProcess::spawn(cyclictest_argv(o, hist), log_dir + "/cyclictest_" + label + ".log");
      if (!side_by_side) {
        read_cyclictest(ct_proc->wait(static_cast<int64_t>(duration_s + 20) * shm::kNsPerSecond));
        ct_proc.reset();
      }
    }

    // 2. cubed for the same duration, recorded from this process, with the readers attached.
    const std::string segment = "/cubed.bench." + std::to_string(getpid()) + "." + label;
    const auto cycles = static_cast<uint64_t>(duration_s) * static_cast<uint64_t>(shm::kNsPerSecond / period_ns);
    ChildProcess cubed_proc = ChildProcess::spawn(
        {cubed_exe, "--config", config, "--shm", segment, "--cycles", std::to_string(cycles)},
        log_dir + "/cubed_" + label + ".log");
    std::vector<ChildProcess> reader_procs;
    if (readers > 0 && open_within(segment, 5 * shm::kNsPerSecond)) {
      for (int i = 0; i < readers; ++i) {
        const std::vector<std::string> args =
            reader_cmd.empty() ? std::vector<std::string>{argv[0], "--spin-reader", segment}
                               : split_words(replace_all(reader_cmd, "{shm}", segment));
        reader_procs.push_back(ChildProcess::spawn(args, log_dir + "/reader_" + label + "_" + std::to_string(i) + ".log"));
      }
    }
    RecordOptions ro;
    ro.segment = segment;
    ro.poll_interval_ns = 10'000'000;
    ro.writer_alive = [&cubed_proc] { return !cubed_proc.poll().has_value(); };
    const Recording rec = record_segment(ro);
    const int cubed_status = cubed_proc.wait(10 * shm::kNsPerSecond);
    if (ct_proc) read_cyclictest(ct_proc->wait(static_cast<int64_t>(duration_s + 20) * shm::kNsPerSecond));
    for (ChildProcess& r : reader_procs) r.signal(SIGTERM);
    for (ChildProcess& r : reader_procs) r.wait(5 * shm::kNsPerSecond);
    if (!rec.opened || !rec.stats_read) {
      std::fprintf(stderr, "latency_bench: no figures from %s: %s (cubed exit %d, log %s/cubed_%s.log)\n",
                   segment.c_str(), rec.error.c_str(), cubed_status, log_dir.c_str(), label.c_str());
      return 1;
    }

    for (const RtProcess& p : rt_user_processes_at_or_above(priority, getpid())) {
      bool seen = p.pid == cubed_proc.pid();
      for (const RtProcess& q : competitors) seen = seen || q.pid == p.pid;
      if (!seen) competitors.push_back(p);
    }
    const uint64_t steal = steal_ticks() - steal_before;

    // 3. The table, the ratios, the JSON.
    const bool realtime = (rec.header_flags & shm::kRtDegraded) == 0;
    print_jitter_table(stdout, label + (realtime ? " (SCHED_FIFO)" : " (DEGRADED: no real time)") +
                                   (readers > 0 ? ", " + std::to_string(readers) + " readers" : ""),
                       rec.stats, ct ? &*ct : nullptr);
    std::printf("steal %llu ticks during the run", static_cast<unsigned long long>(steal));
    if (!competitors.empty()) {
      std::printf("; WARNING: real-time processes at or above priority %d were running, figures are not the "
                  "service's own:", priority);
      for (const RtProcess& p : competitors) std::printf(" %s[%ld] %d", p.comm.c_str(), p.pid, p.rt_priority);
    }
    std::printf("\n");
    const shm::LatencySummary& wake = rec.stats.since_start[shm::kWakeup];
    std::vector<int64_t> wakeups;
    for (const RecordedSample& s : rec.samples)
      if ((s.status & shm::kEdgeMissed) == 0 && s.wake_time_ns != 0) wakeups.push_back(s.wake_time_ns - s.edge_time_ns);
    const ExactSummary exact = summarize(wakeups);
    std::printf("wake-up, exact from the ring: %llu samples, p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n",
                static_cast<unsigned long long>(exact.count), static_cast<double>(exact.p50_ns) / 1e3,
                static_cast<double>(exact.p99_ns) / 1e3, static_cast<double>(exact.p999_ns) / 1e3,
                static_cast<double>(exact.max_ns) / 1e3);
    nlohmann::json run;
    run["side_by_side"] = side_by_side;
    run["cubed_cpu"] = cpu;
    run["cyclictest_cpu"] = side_by_side ? side_cpu : cpu;
    run["wakeup_exact_ns"] = exact_json(exact);
    run["duration_s"] = duration_s;
    run["sched_fifo"] = realtime;
    run["readers"] = readers;
    run["reader_cmd"] = readers > 0 ? (reader_cmd.empty() ? "latency_bench --spin-reader" : reader_cmd) : "";
    run["cubed_exit_status"] = cubed_status;
    run["steal_ticks"] = steal;
    nlohmann::json rt_procs = nlohmann::json::array();
    for (const RtProcess& p : competitors) rt_procs.push_back({{"pid", p.pid}, {"comm", p.comm}, {"rt_priority", p.rt_priority}});
    run["rt_processes_at_or_above_priority"] = rt_procs;
    run["samples_recorded"] = rec.samples.size();
    run["samples_lost_by_recorder"] = rec.lost;
    const shm::Counters& c = rec.stats.counters;
    run["counters"] = {{"cycles", c.cycles}, {"missed_edges", c.missed_edges}, {"overruns", c.overruns},
                       {"deadline_misses", c.deadline_misses}, {"over_period", c.over_period}};
    for (uint32_t m = 0; m < shm::kMetricCount; ++m) run["cubed"][shm::kMetricNames[m]] = summary_json(rec.stats.since_start[m]);
    if (ct && ct->ok) {
      const int64_t ct_p50_binned = shm::percentile(ct->as_bins, 0.50).value_or(0);
      const int64_t ct_p99_binned = shm::percentile(ct->as_bins, 0.99).value_or(0);
      const double r50 = ratio(static_cast<double>(wake.p50_ns), static_cast<double>(ct_p50_binned));
      const double r99 = ratio(static_cast<double>(wake.p99_ns), static_cast<double>(ct_p99_binned));
      const double rmax = ratio(static_cast<double>(wake.max_ns), static_cast<double>(ct->max_us) * 1000.0);
      std::printf("wake-up / cyclictest: p50 %.2fx  p99 %.2fx  max %.2fx  (p50/p99 both in the segment's bins; "
                  "cyclictest p50 %lld us, p99 %lld us, max %lld us)\n",
                  r50, r99, rmax, static_cast<long long>(ct->p50_us), static_cast<long long>(ct->p99_us),
                  static_cast<long long>(ct->max_us));
      run["cyclictest"] = {{"samples", ct->samples}, {"min_us", ct->min_us}, {"mean_us", ct->mean_us},
                           {"p50_us", ct->p50_us}, {"p99_us", ct->p99_us}, {"p999_us", ct->p999_us},
                           {"max_us", ct->max_us}, {"overflows", ct->overflows},
                           {"p50_binned_ns", ct_p50_binned}, {"p99_binned_ns", ct_p99_binned}};
      run["wakeup_ratio_to_cyclictest"] = {{"p50", r50}, {"p99", r99}, {"max", rmax}};
      const double e50 = ratio(static_cast<double>(exact.p50_ns), cyclictest_ns(ct->p50_us));
      const double e99 = ratio(static_cast<double>(exact.p99_ns), cyclictest_ns(ct->p99_us));
      const double emax = ratio(static_cast<double>(exact.max_ns), cyclictest_ns(ct->max_us));
      std::printf("exact wake-up / cyclictest%s: p50 %.2fx  p99 %.2fx  max %.2fx\n",
                  side_by_side ? " (the same seconds, the other CPU)" : "", e50, e99, emax);
      run["wakeup_exact_ratio_to_cyclictest"] = {{"p50", e50}, {"p99", e99}, {"max", emax}};
    }
    add_run(json_path, label, run);
    return cubed_status == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "latency_bench: %s\n", e.what());
    return 1;
  }
}
