#include "table.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "status_letters.hpp"

namespace cubed::cubestat {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// A latency in microseconds with 0.1 µs resolution, "-" when the summary holds no samples.
std::string micros(int64_t ns, uint64_t count) {
  if (count == 0) return "-";
  return fmt::format("{:.1f}", static_cast<double>(ns) / 1e3);
}

}  // namespace

std::string table_header(const TableOptions& opt) {
  std::string h = !opt.wide ? fmt::format("{:>8} {:>7} {:>8} {:>8} {:>9} {:<7} {:<8} {:>8} {:>8}", "seq", "rate_Hz",
                                          "phi_deg", "dphi_dps", "ddphi_rs2", "status", "state", "wk99_us", "pr99_us")
                            : fmt::format("{:>9} {:>7} {:>8} {:>9} {:>9} {:>9} {:<21} {:<8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>7}",
                              "seq", "rate_Hz", "phi_deg", "dphi_dps", "ddphi_rs2", "theta_deg", "status", "state",
                              "wk99_us", "wkmax_us", "pr99_us", "prmax_us", "dl_miss", "bus_err");
  if (opt.window_columns)
    h += fmt::format(" {:>8} {:>9} {:>9} {:>8}", "win_Hz", "permin_us", "permax_us", "persd_us");
  return h;
}

namespace {

std::string narrow_row(const Snapshot& snap, const std::string& rate) {
  const shm::State& s = snap.state;
  const shm::LatencySummary& wk = snap.stats.last_second[shm::kWakeup];
  const shm::LatencySummary& pr = snap.stats.last_second[shm::kProcessing];
  std::string line =
      snap.state_ok && s.sample_seq != 0
          ? fmt::format("{:>8} {:>7} {:>8.3f} {:>8.2f} {:>9.2f} {:<7}", s.sample_seq, rate, s.phi * kDegPerRad,
                        s.phi_dot * kDegPerRad, s.phi_ddot, status_set_letters(s.status))
          : fmt::format("{:>8} {:>7} {:>8} {:>8} {:>9} {:<7}", snap.state_ok ? "0" : "-", rate, "-", "-", "-", "-");
  line += fmt::format(" {:<8}", verdict_name(snap.verdict));
  line += snap.stats_ok ? fmt::format(" {:>8} {:>8}", micros(wk.p99_ns, wk.count), micros(pr.p99_ns, pr.count))
                        : fmt::format(" {:>8} {:>8}", "-", "-");
  return line;
}

std::string wide_row(const Snapshot& snap, const std::string& rate) {
  const shm::State& s = snap.state;
  const shm::Stats& st = snap.stats;
  const shm::LatencySummary& wk = st.last_second[shm::kWakeup];
  const shm::LatencySummary& pr = st.last_second[shm::kProcessing];
  std::string line =
      snap.state_ok && s.sample_seq != 0
          ? fmt::format("{:>9} {:>7} {:>8.3f} {:>9.2f} {:>9.2f} {:>9.3f} {:<21}", s.sample_seq, rate, s.phi * kDegPerRad,
                        s.phi_dot * kDegPerRad, s.phi_ddot, s.theta * kDegPerRad, status_column(s.status))
          : fmt::format("{:>9} {:>7} {:>8} {:>9} {:>9} {:>9} {:<21}", snap.state_ok ? "0" : "-", rate, "-", "-", "-",
                        "-", "-");
  line += fmt::format(" {:<8}", verdict_name(snap.verdict));
  if (snap.stats_ok) {
    line += fmt::format(" {:>8} {:>8} {:>8} {:>8} {:>7} {:>7}", micros(wk.p99_ns, wk.count), micros(wk.max_ns, wk.count),
                        micros(pr.p99_ns, pr.count), micros(pr.max_ns, pr.count), st.counters.deadline_misses,
                        st.counters.bus_errors);
  } else {
    line += fmt::format(" {:>8} {:>8} {:>8} {:>8} {:>7} {:>7}", "-", "-", "-", "-", "-", "-");
  }
  return line;
}

}  // namespace

std::string table_row(const Snapshot& snap, std::optional<double> rate_hz, const RateStats& window,
                      const TableOptions& opt) {
  const std::string rate = rate_hz ? fmt::format("{:.2f}", *rate_hz) : std::string("-");
  std::string line = opt.wide ? wide_row(snap, rate) : narrow_row(snap, rate);
  if (opt.window_columns) {
    if (window.periods > 0)
      line += fmt::format(" {:>8.2f} {:>9.1f} {:>9.1f} {:>8.1f}", window.rate_hz, window.period_min_ns / 1e3,
                          window.period_max_ns / 1e3, window.period_stddev_ns / 1e3);
    else
      line += fmt::format(" {:>8} {:>9} {:>9} {:>8}", "-", "-", "-", "-");
  }
  return line;
}

}  // namespace cubed::cubestat
