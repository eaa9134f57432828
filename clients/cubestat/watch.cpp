#include "watch.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

#include "channel_table.hpp"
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

// The frame's width: the terminal's, and at most 80 columns unless --wide. Every line is cut
// there (the text is ASCII), so a narrow terminal never wraps and scrolls the frame.
int g_columns = 80;

// Appends one screen line: text, then erase the rest of the old frame's line.
void line(std::string& frame, const std::string& text) {
  frame.append(text, 0, std::min(text.size(), static_cast<std::size_t>(std::max(g_columns, 1))));
  frame += kClearLineEnd;
  frame += '\n';
}

// "bus ~399 kHz (400 kHz set), 50.2 us a transfer; deadline 1.43 ms (auto)": the bus as cubed
// measures it, and where the deadline came from.
std::string bus_line(const shm::Stats& st) {
  const shm::BusMeasured& m = st.bus_measured;
  const std::string bus = m.scl_hz == 0 ? std::string("bus: measuring")
                                        : fmt::format("bus ~{} kHz ({} kHz set), {} us a transfer{}", (m.scl_hz + 500) / 1000,
                                                      m.configured_scl_hz / 1000, us(m.transfer_overhead_ns),
                                                      m.scl_hz < 0.9 * m.configured_scl_hz ? ": SCL SCALED DOWN" : "");
  const char* source = st.deadline_source == shm::kDeadlineLearnt     ? "auto"
                       : st.deadline_source == shm::kDeadlineLearning ? "auto, learning"
                                                                      : "fixed";
  return fmt::format("{}; deadline {:.2f} ms ({})", bus, static_cast<double>(st.deadline_ns) / 1e6, source);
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
                       const std::vector<ChannelRow>& channels, const WatchOptions& opt, int columns) {
  g_columns = opt.wide ? columns : std::min(columns, 80);
  const shm::Header& h = reader.header();
  const shm::State& s = snap.state;
  std::string f{kHome};
  line(f, fmt::format("cubestat --watch {}  pid {} {}{}{}  (Ctrl-C quits)", reader.name(), h.writer_pid,
                      writer_state_name(snap.writer_state), (h.flags & shm::kSimulated) ? ", simulated" : "",
                      (h.flags & shm::kRtDegraded) ? ", NOT real-time" : ""));
  const RateStats rate = rate_over_window(reader.segment(), s.sample_seq, opt.window_ns);
  const std::string age = snap.live.age_ns >= 0 ? fmt::format("{:.1f} ms", static_cast<double>(snap.live.age_ns) / 1e6) : "-";
  line(f, fmt::format("sample {}  age {}  state {}", s.sample_seq, age, verdict_name(snap.verdict)));
  if (snap.verdict == Verdict::polled)
    line(f, fmt::format("NO DATA-READY EDGES: {} of the last {} samples polled (check [data_ready] chip and line, "
                        "the wire)",
                        snap.recent_polled, snap.recent_samples));
  if (rate.periods > 0)
    line(f, fmt::format("rate {:.2f} Hz over {:.1f} s; period us: mean {:.1f} min {:.1f} max {:.1f} sd {:.1f}",
                        rate.rate_hz, static_cast<double>(opt.window_ns) / 1e9, rate.period_mean_ns / 1e3,
                        rate.period_min_ns / 1e3, rate.period_max_ns / 1e3, rate.period_stddev_ns / 1e3));
  else
    line(f, "rate -");
  line(f, "");
  if (snap.state_ok && s.sample_seq != 0) {
    const std::string phi = fmt::format("phi {:8.3f} deg   phi_dot {:8.2f} deg/s   phi_ddot {:8.2f} rad/s^2",
                                        s.phi * kDegPerRad, s.phi_dot * kDegPerRad, s.phi_ddot);
    const std::string theta = fmt::format("theta {:7.3f} deg", s.theta * kDegPerRad);
    const std::string wheel = fmt::format("wheel {:8.1f} rad/s   torque {:7.4f} N m ({})", s.wheel_speed_rad_s,
                                          s.motor_torque_nm, (s.status & shm::kDriveFresh) ? "report fresh" : "no fresh report");
    if (opt.wide) {
      line(f, phi + "   " + theta);
      line(f, wheel);
    } else {
      line(f, phi);
      line(f, theta + "   " + wheel);
    }
    line(f, fmt::format("status {}  {}", status_column(s.status), status_words(s.status)));
  } else {
    line(f, "no sample yet");
    line(f, "");
    line(f, "");
  }
  line(f, "");
  // 80 columns: 12 + 5 x 8 + 2 + 2 x 10 = 74; --wide adds p999.
  const auto row = [&](const std::string& name, const std::array<std::string, 8>& c) {
    return opt.wide ? fmt::format("{:<12} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}  {:>9} {:>9}", name, c[0], c[1], c[2],
                                  c[3], c[4], c[5], c[6], c[7])
                    : fmt::format("{:<12}{:>8}{:>8}{:>8}{:>8}{:>8}  {:>10}{:>10}", name, c[0], c[1], c[2], c[3], c[5],
                                  c[6], c[7]);
  };
  line(f, row("1 s, us", {"min", "mean", "p50", "p99", "p999", "max", "p99 start", "max start"}));
  for (int m = 0; m < static_cast<int>(shm::kMetricCount); ++m) {
    const shm::LatencySummary& l = snap.stats.last_second[m];
    const shm::LatencySummary& a = snap.stats.since_start[m];
    const auto cell = [](const shm::LatencySummary& x, int64_t v) { return x.count ? us(v) : std::string("-"); };
    line(f, row(shm::kMetricNames[m], {cell(l, l.min_ns), cell(l, l.mean_ns), cell(l, l.p50_ns), cell(l, l.p99_ns),
                                       cell(l, l.p999_ns), cell(l, l.max_ns), cell(a, a.p99_ns), cell(a, a.max_ns)}));
  }
  line(f, bus_line(snap.stats));
  std::string counters;
  for (const CounterName& n : kCounterNames) {
    const std::string item = fmt::format("{} {}", n.name, snap.stats.counters.*n.field);
    if (!counters.empty() && static_cast<int>(counters.size() + item.size() + 2) > g_columns) {
      line(f, counters);
      counters.clear();
    }
    counters += counters.empty() ? item : "  " + item;
  }
  line(f, counters);
  line(f, "");
  if (ctrl) {
    // The controller line wraps at a field boundary rather than being cut.
    const std::string c = controller_line(*ctrl);
    const std::size_t cut = c.size() > static_cast<std::size_t>(g_columns) ? c.rfind("; ", g_columns) : std::string::npos;
    line(f, cut == std::string::npos ? c : c.substr(0, cut + 1));
    line(f, cut == std::string::npos ? "" : "  " + c.substr(cut + 2));
  } else {
    line(f, "controller: none publishes (no cube-balancer running?)");
    line(f, "");
  }
  for (const std::string& l : channel_lines(channels)) line(f, l);
  line(f, "");
  const int64_t period = h.period_ns > 0 ? h.period_ns : 5'000'000;
  const auto span = static_cast<uint64_t>(opt.sparkline_ns / period);
  const Sparkline sp = phi_sparkline(reader.segment(), s.sample_seq, span, std::clamp(g_columns - 1, 10, 400));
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
  ChannelTable channels(reader, opt.writer_user);
  int64_t next = shm::monotonic_ns();
  while (!stop_requested()) {
    if (screen.resized()) screen.refresh_size();
    Snapshot snap = take_snapshot(reader);
    if (follow_restart(reader, snap)) snap = take_snapshot(reader);
    worst = std::max(worst, exit_code(snap.verdict));
    const std::string f =
        frame_text(reader, snap, controller.read(snap.now_ns), channels.look(snap.now_ns), opt, screen.columns());
    std::fwrite(f.data(), 1, f.size(), stdout);
    std::fflush(stdout);
    next += opt.refresh_ns;
    sleep_until_ns(next);
  }
  return worst;
}

}  // namespace cubed::cubestat
