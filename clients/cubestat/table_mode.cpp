#include "table_mode.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

#include "channel_table.hpp"
#include "controller_view.hpp"
#include "histogram_text.hpp"
#include "json_report.hpp"
#include "rate_window.hpp"
#include "snapshot.hpp"
#include "stop_signal.hpp"
#include "table.hpp"

namespace cubed::cubestat {
namespace {

constexpr uint64_t kHeaderEvery = 20;  // as vmstat, on a terminal

int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

void print_line(const std::string& s) {
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);  // one line per interval also through a pipe
}

}  // namespace

int run_table(shm::SegmentReader& reader, const Options& opt) {
  const TableOptions table{opt.wide, opt.window_given};
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  const int64_t window_ns = seconds_to_ns(opt.window_s);
  const int64_t interval_ns = seconds_to_ns(opt.interval_s);
  const uint64_t lines = opt.once ? 1 : opt.count.value_or(0);  // 0: until Ctrl-C
  int worst = kExitHealthy;
  Snapshot prev;
  ControllerChannel controller(reader.name());
  ChannelTable channels(reader, opt.writer);
  const int64_t start_ns = shm::monotonic_ns();
  for (uint64_t k = 0; lines == 0 || k < lines; ++k) {
    Snapshot snap = take_snapshot(reader);
    if (k > 0 && follow_restart(reader, snap)) snap = take_snapshot(reader);
    const RateStats window = rate_over_window(reader.segment(), snap.state_ok ? snap.state.sample_seq : 0, window_ns);
    std::optional<double> rate;
    if (k == 0) {
      if (window.periods > 0) rate = window.rate_hz;
    } else if (snap.state_ok && prev.state_ok && snap.now_ns > prev.now_ns &&
               snap.state.sample_seq >= prev.state.sample_seq) {  // a restarted writer counts from 1 again: "-"
      rate = static_cast<double>(snap.state.sample_seq - prev.state.sample_seq) * 1e9 /
             static_cast<double>(snap.now_ns - prev.now_ns);
    }
    worst = std::max(worst, exit_code(snap.verdict));
    const std::optional<ControllerView> ctrl = controller.read(snap.now_ns);
    if (opt.json) {
      nlohmann::ordered_json j = json_report(reader, snap, rate, window);
      j["controller"] = ctrl ? controller_json(*ctrl) : nlohmann::ordered_json();
      j["channels"] = channels_json(channels.look(snap.now_ns));
      print_line(j.dump());
    } else {
      if (k == 0 || (tty && k % kHeaderEvery == 0)) print_line(table_header(table));
      print_line(table_row(snap, rate, window, table));
      if (opt.once && ctrl) print_line(controller_line(*ctrl));  // the rows stay one per interval
    }
    prev = snap;
    if (lines != 0 && k + 1 >= lines) break;
    sleep_until_ns(start_ns + static_cast<int64_t>(k + 1) * interval_ns);
    if (stop_requested()) break;
  }
  return worst;
}

int run_channels(shm::SegmentReader& reader, const Options& opt) {
  const int64_t interval_ns = seconds_to_ns(opt.interval_s);
  const uint64_t tables = opt.once ? 1 : opt.count.value_or(0);  // 0: until Ctrl-C
  ChannelTable channels(reader, opt.writer);
  int worst = kExitHealthy;
  if (opt.once) {  // a first look for the rates, then the table
    (void)channels.look(shm::monotonic_ns());
    sleep_until_ns(shm::monotonic_ns() + seconds_to_ns(opt.poll_s));
  }
  const int64_t start_ns = shm::monotonic_ns();
  for (uint64_t k = 0; tables == 0 || k < tables; ++k) {
    Snapshot snap = take_snapshot(reader);
    if (k > 0 && follow_restart(reader, snap)) snap = take_snapshot(reader);
    const std::vector<ChannelRow> rows = channels.look(snap.now_ns);
    for (const ChannelRow& r : rows)
      if ((r.present && r.writer != "running") || !r.refused.empty()) worst = kExitUnhealthy;
    if (opt.json) {
      nlohmann::ordered_json j;
      j["segment"] = reader.name();
      j["channels"] = channels_json(rows);
      print_line(j.dump());
    } else {
      if (k > 0) print_line("");
      for (const std::string& l : channel_lines(rows)) print_line(l);
    }
    if (tables != 0 && k + 1 >= tables) break;
    sleep_until_ns(start_ns + static_cast<int64_t>(k + 1) * interval_ns);
    if (stop_requested()) break;
  }
  return worst;
}

int run_hist(const shm::SegmentReader& reader, const Options& opt) {
  const Snapshot snap = take_snapshot(reader);
  if (opt.json) {
    const RateStats window =
        rate_over_window(reader.segment(), snap.state_ok ? snap.state.sample_seq : 0, seconds_to_ns(opt.window_s));
    nlohmann::ordered_json j = json_report(reader, snap, window.periods ? std::optional(window.rate_hz) : std::nullopt, window);
    j["histograms"] = json_histograms(reader);
    print_line(j.dump());
    return exit_code(snap.verdict);
  }
  std::string out = fmt::format("# cubestat --hist {}: state {}\n", reader.name(), verdict_name(snap.verdict));
  for (const shm::Metric m : kHistogramMetrics) {
    const char* title = m == shm::kWakeup ? "wake-up latency (data-ready edge to loop running)"
                                          : "processing time (wake-up to published)";
    out += histogram_text(title, reader.read_histogram(m), snap.stats_ok ? &snap.stats.since_start[m] : nullptr);
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  return exit_code(snap.verdict);
}

}  // namespace cubed::cubestat
