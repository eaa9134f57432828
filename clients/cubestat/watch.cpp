#include "watch.hpp"

#include <algorithm>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

#include "controller_view.hpp"
#include "counters.hpp"
#include "rate_window.hpp"
#include "snapshot.hpp"
#include "sparkline.hpp"
#include "status_letters.hpp"
#include "stop_signal.hpp"
#include "terminal.hpp"

namespace cubed::cubestat {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string us(int64_t ns) { return fmt::format("{:.1f}", static_cast<double>(ns) / 1e3); }

// Appends one screen line: text, then erase the rest of the old frame's line.
void line(std::string& frame, const std::string& text) {
  frame += text;
  frame += kClearLineEnd;
  frame += '\n';
}

std::string status_words(uint32_t status) {
  std::string w;
  for (const StatusLetter& l : kStatusLetters)
    if (status & l.bit) {
      if (!w.empty()) w += ", ";
      w += l.word;
    }
  return w.empty() ? "none" : w;
}

std::string frame_text(const shm::SegmentReader& reader, const Snapshot& snap, const std::optional<ControllerView>& ctrl,
                       const WatchOptions& opt, int columns) {
  const shm::Header& h = reader.header();
  const shm::State& s = snap.state;
  std::string f{kHome};
  line(f, fmt::format("cubestat --watch  {}  writer pid {} {}{}{}   (Ctrl-C quits)", reader.name(), h.writer_pid,
                      writer_state_name(snap.writer_state), (h.flags & shm::kSimulated) ? ", simulated" : "",
                      (h.flags & shm::kRtDegraded) ? ", NOT real-time" : ""));
  const RateStats rate = rate_over_window(reader.segment(), s.sample_seq, opt.window_ns);
  const std::string age = snap.live.age_ns >= 0 ? fmt::format("{:.1f} ms", static_cast<double>(snap.live.age_ns) / 1e6) : "-";
  line(f, fmt::format("sample {}  age {}  state {}", s.sample_seq, age, verdict_name(snap.verdict)));
  if (rate.periods > 0)
    line(f, fmt::format("rate {:.2f} Hz over {:.1f} s: period mean {:.1f} min {:.1f} max {:.1f} sd {:.1f} us",
                        rate.rate_hz, static_cast<double>(opt.window_ns) / 1e9, rate.period_mean_ns / 1e3,
                        rate.period_min_ns / 1e3, rate.period_max_ns / 1e3, rate.period_stddev_ns / 1e3));
  else
    line(f, "rate -");
  line(f, "");
  if (snap.state_ok && s.sample_seq != 0) {
    line(f, fmt::format("phi {:9.3f} deg   phi_dot {:9.2f} deg/s   phi_ddot {:9.2f} rad/s^2   theta {:8.3f} deg",
                        s.phi * kDegPerRad, s.phi_dot * kDegPerRad, s.phi_ddot, s.theta * kDegPerRad));
    line(f, fmt::format("wheel {:9.1f} rad/s   motor torque {:8.4f} N m   ({})", s.wheel_speed_rad_s,
                        s.motor_torque_nm, (s.status & shm::kDriveFresh) ? "motor report fresh" : "no fresh motor report"));
    line(f, fmt::format("status {}  {}", status_column(s.status), status_words(s.status)));
  } else {
    line(f, "no sample yet");
    line(f, "");
    line(f, "");
  }
  line(f, "");
  line(f, fmt::format("{:<13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}   {:>9} {:>9}", "last 1 s, us", "min", "mean", "p50",
                      "p99", "p999", "max", "p99 start", "max start"));
  for (int m = 0; m < static_cast<int>(shm::kMetricCount); ++m) {
    const shm::LatencySummary& l = snap.stats.last_second[m];
    const shm::LatencySummary& a = snap.stats.since_start[m];
    const auto cell = [](const shm::LatencySummary& x, int64_t v) { return x.count ? us(v) : std::string("-"); };
    line(f, fmt::format("{:<13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}   {:>9} {:>9}", shm::kMetricNames[m], cell(l, l.min_ns),
                        cell(l, l.mean_ns), cell(l, l.p50_ns), cell(l, l.p99_ns), cell(l, l.p999_ns), cell(l, l.max_ns),
                        cell(a, a.p99_ns), cell(a, a.max_ns)));
  }
  line(f, "");
  std::string counters;
  for (const CounterName& n : kCounterNames) {
    const std::string item = fmt::format("{} {}", n.name, snap.stats.counters.*n.field);
    if (!counters.empty() && static_cast<int>(counters.size() + item.size() + 2) > columns) {
      line(f, counters);
      counters.clear();
    }
    counters += counters.empty() ? item : "  " + item;
  }
  line(f, counters);
  line(f, ctrl ? controller_line(*ctrl) : "controller: none publishes (no cube-balancer running?)");
  line(f, "");
  const int64_t period = h.period_ns > 0 ? h.period_ns : 5'000'000;
  const auto span = static_cast<uint64_t>(opt.sparkline_ns / period);
  const Sparkline sp = phi_sparkline(reader.segment(), s.sample_seq, span, std::clamp(columns - 1, 10, 400));
  line(f, fmt::format("phi over the last {:.1f} s ({} samples): {:.3f} .. {:.3f} deg",
                      static_cast<double>(sp.samples) * static_cast<double>(period) / 1e9, sp.samples,
                      sp.lo * kDegPerRad, sp.hi * kDegPerRad));
  line(f, sp.text);
  f += kClearToEnd;
  return f;
}

}  // namespace

int run_watch(shm::SegmentReader& reader, const WatchOptions& opt) {
  int worst = kExitHealthy;
  FullScreen screen(stdout);
  ControllerChannel controller(reader.name());
  int64_t next = shm::monotonic_ns();
  while (!stop_requested()) {
    if (screen.resized()) screen.refresh_size();
    Snapshot snap = take_snapshot(reader);
    if (follow_restart(reader, snap)) snap = take_snapshot(reader);
    worst = std::max(worst, exit_code(snap.verdict));
    const std::string f = frame_text(reader, snap, controller.read(snap.now_ns), opt, screen.columns());
    std::fwrite(f.data(), 1, f.size(), stdout);
    std::fflush(stdout);
    next += opt.refresh_ns;
    sleep_until_ns(next);
  }
  return worst;
}

}  // namespace cubed::cubestat
