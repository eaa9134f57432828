#include "rt/jitter.hpp"

#include <algorithm>
#include <cmath>

namespace cubed::rt {

void MetricAccumulator::add(int64_t ns) noexcept {
  if (count == 0) {
    min_ns = max_ns = ns;
  } else {
    min_ns = std::min(min_ns, ns);
    max_ns = std::max(max_ns, ns);
  }
  sum_ns += double(ns);
  ++count;
  bins.add(ns);
}

void MetricAccumulator::clear() noexcept { *this = MetricAccumulator{}; }

shm::LatencySummary MetricAccumulator::summary() const noexcept {
  shm::LatencySummary s{};
  if (count == 0) return s;
  s.min_ns = min_ns;
  s.max_ns = max_ns;
  s.mean_ns = int64_t(std::llround(sum_ns / double(count)));
  // A bin's upper edge bounds the percentile from above, the exact extremes bound it too: a
  // constant 5000 µs period must not read p50 5242.9 µs beside max 5000.0.
  auto percentile = [&](double q) { return std::clamp(shm::percentile(bins, q).value_or(0), min_ns, max_ns); };
  s.p50_ns = percentile(0.50);
  s.p99_ns = percentile(0.99);
  s.p999_ns = percentile(0.999);
  s.count = count;
  return s;
}

uint32_t lost_edges_in_gap(int64_t gap_ns, int64_t nominal_period_ns) noexcept {
  if (gap_ns <= 0 || nominal_period_ns <= 0) return 0;
  const int64_t periods = (gap_ns + nominal_period_ns / 2) / nominal_period_ns;  // round
  if (periods <= 1) return 0;
  return uint32_t(std::min<int64_t>(periods - 1, UINT32_MAX));
}

JitterAccounting::JitterAccounting(const JitterParams& params) noexcept : params_(params) {}

CycleVerdict JitterAccounting::record(const CycleTimes& t) noexcept {
  CycleVerdict v;
  if (counters_.cycles == 0) window_start_ns_ = t.edge_time_ns;
  // Windows are aligned to the first edge and closed by the edge that falls past their end.
  if (t.edge_time_ns - window_start_ns_ >= params_.window_ns) {
    roll_window(t.edge_time_ns);
    v.window_rolled = true;
  }
  ++counters_.cycles;

  if (have_previous_edge_) {
    const int64_t period = t.edge_time_ns - previous_edge_ns_;
    v.has_period = true;
    v.value_ns[shm::kPeriod] = period;
    v.value_ns[shm::kPeriodError] = period >= params_.nominal_period_ns
                                        ? period - params_.nominal_period_ns
                                        : params_.nominal_period_ns - period;
    v.edge_not_after_previous = period <= 0;
    v.lost_edges = lost_edges_in_gap(period, params_.nominal_period_ns);
    counters_.missed_edges += v.lost_edges;
    counters_.non_monotonic_edges += v.edge_not_after_previous ? 1 : 0;
  }
  previous_edge_ns_ = t.edge_time_ns;
  have_previous_edge_ = true;

  v.value_ns[shm::kWakeup] = t.wake_time_ns - t.edge_time_ns;
  v.value_ns[shm::kBus] = t.bus_end_ns - t.bus_start_ns;
  v.value_ns[shm::kProcessing] = t.publish_time_ns - t.wake_time_ns;
  v.value_ns[shm::kTotal] = t.publish_time_ns - t.edge_time_ns;
  v.deadline_miss = v.value_ns[shm::kTotal] > params_.deadline_ns;
  v.over_period = v.value_ns[shm::kTotal] > params_.nominal_period_ns;
  counters_.deadline_misses += v.deadline_miss ? 1 : 0;
  counters_.over_period += v.over_period ? 1 : 0;

  for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
    if (!v.has_period && (m == shm::kPeriod || m == shm::kPeriodError)) continue;
    since_start_[size_t(m)].add(v.value_ns[size_t(m)]);
    window_[size_t(m)].add(v.value_ns[size_t(m)]);
  }
  return v;
}

void JitterAccounting::roll_window(int64_t now_ns) noexcept {
  const int64_t windows_passed = (now_ns - window_start_ns_) / params_.window_ns;  // >= 1
  // The window just closed is the last complete one only if no whole window passed empty.
  const bool closed_is_last = windows_passed == 1;
  for (size_t m = 0; m < window_.size(); ++m) {
    last_second_[m] = closed_is_last ? window_[m].summary() : shm::LatencySummary{};
    window_[m].clear();
  }
  window_start_ns_ += windows_passed * params_.window_ns;
  last_window_start_ns_ = window_start_ns_ - params_.window_ns;
}

shm::LatencySummary JitterAccounting::since_start(shm::Metric metric) const noexcept {
  return since_start_[size_t(metric)].summary();
}

const shm::LatencySummary& JitterAccounting::last_second(shm::Metric metric) const noexcept {
  return last_second_[size_t(metric)];
}

const shm::BinCounts& JitterAccounting::since_start_bins(shm::Metric metric) const noexcept {
  return since_start_[size_t(metric)].bins;
}

void JitterAccounting::fill_stats(shm::Stats& stats) const noexcept {
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
    stats.since_start[m] = since_start(shm::Metric(m));
    stats.last_second[m] = last_second(shm::Metric(m));
  }
  stats.counters.missed_edges = counters_.missed_edges;
  stats.counters.deadline_misses = counters_.deadline_misses;
  stats.counters.over_period = counters_.over_period;
  stats.deadline_ns = params_.deadline_ns;
  stats.window_start_ns = uint64_t(last_window_start_ns_);
}

}  // namespace cubed::rt
