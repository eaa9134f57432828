#include "json_report.hpp"

#include <string>
#include <utility>

#include <fmt/format.h>

#include "counters.hpp"
#include "histogram_text.hpp"
#include "status_letters.hpp"

namespace cubed::cubestat {
namespace {

nlohmann::ordered_json summary_json(const shm::LatencySummary& s) {
  using L = shm::LatencySummary;
  static constexpr std::pair<const char*, int64_t L::*> kFigures[] = {
      {"min_ns", &L::min_ns}, {"mean_ns", &L::mean_ns}, {"max_ns", &L::max_ns},
      {"p50_ns", &L::p50_ns}, {"p99_ns", &L::p99_ns},   {"p999_ns", &L::p999_ns}};
  nlohmann::ordered_json j = {{"count", s.count}};
  // No figures yet: null rather than a misleading 0.
  for (const auto& [key, figure] : kFigures) {
    j[key] = s.count == 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.*figure);
  }
  return j;
}

nlohmann::ordered_json flags_json(uint64_t flags) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  if (flags & shm::kRtDegraded) j.push_back("rt_degraded");
  if (flags & shm::kSimulated) j.push_back("simulated");
  if (flags & shm::kModelEstimator) j.push_back("model_estimator");
  if (flags & shm::kIdleStatesAllowed) j.push_back("idle_states_allowed");
  return j;
}

// Text fields may fill their array: read at most its size, never past it.
template <std::size_t N>
std::string text_of(const char (&field)[N]) {
  std::size_t n = 0;
  while (n < N && field[n] != '\0') ++n;
  return std::string(field, n);
}

nlohmann::ordered_json bus_json(const shm::BusInfo& b, const shm::BusMeasured& m) {
  nlohmann::ordered_json j = {{"device", text_of(b.device)},
                              {"adapter", text_of(b.adapter)},
                              {"transfer_plan", text_of(b.transfer_plan)},
                              {"transfers_per_cycle", b.transfers_per_cycle}};
  j["plan_trial"] = b.plan_trial < 0    ? nlohmann::ordered_json("not tried")
                    : b.plan_trial == 0 ? nlohmann::ordered_json("combined taken")
                                        : nlohmann::ordered_json(fmt::format("combined refused: errno {}", b.plan_trial));
  const auto known = [](bool k, auto v) { return k ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  j["configured_scl_hz"] = m.configured_scl_hz;
  j["scl_hz"] = known(m.scl_hz != 0, m.scl_hz);
  j["transfer_overhead_ns"] = known(m.transfer_overhead_ns >= 0, m.transfer_overhead_ns);
  j["transfers_timed"] = m.transfers_timed;
  j["cycle_wire_ns"] = m.cycle_wire_ns;
  return j;
}

const char* deadline_source_name(uint32_t source) {
  switch (source) {
    case shm::kDeadlineFixed: return "fixed";
    case shm::kDeadlineLearning: return "learning";
    case shm::kDeadlineLearnt: return "auto";
    default: return "unknown";
  }
}

}  // namespace

nlohmann::ordered_json json_report(const shm::SegmentReader& reader, const Snapshot& snap, std::optional<double> rate_hz,
                           const RateStats& window) {
  const shm::Header& h = reader.header();
  const shm::State& s = snap.state;
  const bool have_sample = snap.state_ok && s.sample_seq != 0;
  nlohmann::ordered_json j;
  j["segment"] = reader.name();
  j["time_ns"] = snap.now_ns;
  j["seq"] = have_sample ? nlohmann::ordered_json(s.sample_seq) : nlohmann::ordered_json(nullptr);
  j["rate_hz"] = rate_hz ? nlohmann::ordered_json(*rate_hz) : nlohmann::ordered_json(nullptr);
  const auto value = [&](double v) { return have_sample ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  j["phi_rad"] = value(s.phi);
  j["phi_dot_rad_s"] = value(s.phi_dot);
  j["phi_ddot_rad_s2"] = value(s.phi_ddot);
  j["theta_rad"] = value(s.theta);
  j["wheel_speed_rad_s"] = value(s.wheel_speed_rad_s);
  j["motor_torque_nm"] = value(s.motor_torque_nm);
  j["drive_fresh"] = have_sample && (s.status & shm::kDriveFresh) != 0;
  j["status"] = have_sample ? nlohmann::ordered_json(s.status) : nlohmann::ordered_json(nullptr);
  j["status_hex"] = have_sample ? nlohmann::ordered_json(fmt::format("0x{:04x}", s.status)) : nlohmann::ordered_json(nullptr);
  j["status_letters"] = have_sample ? nlohmann::ordered_json(status_letters(s.status)) : nlohmann::ordered_json(nullptr);
  j["valid"] = have_sample && (s.status & shm::kValid) != 0;
  j["stale"] = is_stale(snap.live);
  j["verdict"] = verdict_name(snap.verdict);
  j["healthy"] = snap.verdict == Verdict::ok;
  j["recent"] = {{"samples", snap.recent_samples}, {"polled", snap.recent_polled}};
  j["liveness"] = liveness_name(snap.live.liveness);
  j["age_ns"] = snap.live.age_ns >= 0 ? nlohmann::ordered_json(snap.live.age_ns) : nlohmann::ordered_json(nullptr);
  j["edge_time_ns"] = have_sample ? nlohmann::ordered_json(s.edge_time_ns) : nlohmann::ordered_json(nullptr);
  j["publish_time_ns"] = have_sample ? nlohmann::ordered_json(s.publish_time_ns) : nlohmann::ordered_json(nullptr);
  j["missed_edges"] = have_sample ? nlohmann::ordered_json(s.missed_edges) : nlohmann::ordered_json(nullptr);
  j["writer"] = {{"state", writer_state_name(snap.writer_state)},
                 {"pid", h.writer_pid},
                 {"generation", fmt::format("0x{:016x}", h.generation)},
                 {"period_ns", h.period_ns},
                 {"flags", flags_json(h.flags)}};
  nlohmann::ordered_json w = {{"window_ns", window.window_ns}, {"periods", window.periods}};
  if (window.periods > 0) {
    w["rate_hz"] = window.rate_hz;
    w["period_mean_ns"] = window.period_mean_ns;
    w["period_min_ns"] = window.period_min_ns;
    w["period_max_ns"] = window.period_max_ns;
    w["period_stddev_ns"] = window.period_stddev_ns;
  }
  j["rate_window"] = w;
  if (snap.stats_ok) {
    nlohmann::ordered_json lat;
    for (int m = 0; m < static_cast<int>(shm::kMetricCount); ++m)
      lat[shm::kMetricNames[m]] = {{"since_start", summary_json(snap.stats.since_start[m])},
                                   {"last_second", summary_json(snap.stats.last_second[m])}};
    j["latency"] = lat;
    nlohmann::ordered_json c;
    for (const CounterName& n : kCounterNames) c[n.name] = snap.stats.counters.*n.field;
    j["counters"] = c;
    j["deadline_ns"] = snap.stats.deadline_ns;
    j["deadline_source"] = deadline_source_name(snap.stats.deadline_source);
    j["bus"] = bus_json(snap.stats.bus, snap.stats.bus_measured);
  } else {
    j["latency"] = nullptr;
    j["counters"] = nullptr;
    j["deadline_ns"] = nullptr;
    j["deadline_source"] = nullptr;
    j["bus"] = nullptr;
  }
  return j;
}

nlohmann::ordered_json json_histograms(const shm::SegmentReader& reader) {
  nlohmann::ordered_json out;
  for (const shm::Metric m : kHistogramMetrics) {
    const shm::BinCounts h = reader.read_histogram(m);
    nlohmann::ordered_json bins = nlohmann::ordered_json::array();
    for (int i = 0; i < shm::kBinCount; ++i) {
      const uint64_t c = h.bins[static_cast<std::size_t>(i)];
      if (c != 0) bins.push_back({{"lo_ns", shm::bin_lower_ns(i)}, {"hi_ns", shm::bin_upper_ns(i)}, {"count", c}});
    }
    out[shm::kMetricNames[m]] = {{"total", h.total()}, {"underflow", h.underflow}, {"overflow", h.overflow},
                                 {"bins", bins}};
  }
  return out;
}

}  // namespace cubed::cubestat
