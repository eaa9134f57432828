// Per-cycle timing accounting for the loop: from five CLOCK_MONOTONIC timestamps per cycle it
// derives the six metrics of the shared segment (shm::Metric: period, period_error, wakeup, bus,
// processing, total), counts deadline misses, cycles over the period and lost data-ready edges,
// and keeps min / mean / max and histograms since start and over the last complete second.
//
// The histograms are the segment's own bin scheme and percentile (cubed/shm/latency_bins.hpp),
// so cubestat and this class agree on every figure. All times are int64 ns (a 32-bit latency
// once printed -4,285,135,432 ns: cactusdynamics/cactus-rt#148); record() neither allocates nor
// makes a syscall.
// The object is ~60 KiB: create it before the loop, not on the loop's stack.
#pragma once

#include <array>
#include <cstdint>

#include <cubed/shm/latency_bins.hpp>
#include <cubed/shm/layout.hpp>

namespace cubed::rt {

// One cycle's timestamps, CLOCK_MONOTONIC ns.
struct CycleTimes {
  int64_t edge_time_ns = 0;     // the data-ready edge (kernel timestamp from the interrupt)
  int64_t wake_time_ns = 0;     // the loop running after its wait returned
  int64_t bus_start_ns = 0;     // the I2C burst started
  int64_t bus_end_ns = 0;       // ... and ended
  int64_t publish_time_ns = 0;  // the sample is in the segment
};

struct JitterParams {
  int64_t nominal_period_ns = 5'000'000;  // [service] period_ms
  int64_t deadline_ns = 1'000'000;        // [service] deadline_ms: edge to published
  int64_t window_ns = 1'000'000'000;      // the "last second" window
};

// What record() found for this cycle; the loop uses it for status bits and rate-limited logs.
struct CycleVerdict {
  std::array<int64_t, shm::kMetricCount> value_ns{};  // indexed by shm::Metric
  bool has_period = false;      // false on the first cycle: period and period_error not recorded
  uint32_t lost_edges = 0;      // edges missing before this one (a gap of k periods = k - 1)
  bool edge_not_after_previous = false;  // timestamps went backwards or repeated: a source bug
  bool deadline_miss = false;   // total > deadline
  bool over_period = false;     // total > nominal period: the next edge came before we finished
  bool window_rolled = false;   // a 1 s window closed: last_second() has new figures
};

// The counters this class owns (shm::Counters fields of the same name).
struct JitterCounters {
  uint64_t cycles = 0;
  uint64_t missed_edges = 0;
  uint64_t deadline_misses = 0;
  uint64_t over_period = 0;
  uint64_t non_monotonic_edges = 0;
};

// Min / mean / max and the histogram of one metric over one span of time.
struct MetricAccumulator {
  shm::BinCounts bins;
  int64_t min_ns = 0;
  int64_t max_ns = 0;
  double sum_ns = 0;  // double: an int64 sum of 2^33 ns values overflows after ~10^9 of them
  uint64_t count = 0;

  void add(int64_t ns) noexcept;
  void clear() noexcept;
  // p50 / p99 / p99.9 are the bin upper edges of shm::percentile; all zero when empty.
  shm::LatencySummary summary() const noexcept;
};

// Lost edges from the gap between two edge timestamps: round(gap / period) - 1, never negative.
// uAPI v1 GPIO events have no sequence numbers (struct gpioevent_data, include/uapi/linux/gpio.h),
// so the gap is all there is.
uint32_t lost_edges_in_gap(int64_t gap_ns, int64_t nominal_period_ns) noexcept;

class JitterAccounting {
 public:
  explicit JitterAccounting(const JitterParams& params) noexcept;

  // Call once per cycle that had an edge.
  CycleVerdict record(const CycleTimes& t) noexcept;
  // A cycle without an edge that still took its conversion (the loop polled it after a lost
  // edge): conversions skipped before it count as missed, and the next edge's gap counts from
  // it, so the lost edge itself is counted once, by the caller as a timeout, not again here.
  void polled(int64_t conversion_ns) noexcept {
    if (have_previous_edge_)
      counters_.missed_edges += lost_edges_in_gap(conversion_ns - previous_edge_ns_, params_.nominal_period_ns);
    previous_edge_ns_ = conversion_ns;
    have_previous_edge_ = true;
  }

  // Since start: computes the percentiles now (a scan of the bins; call it about once a
  // second, e.g. when window_rolled, not every cycle).
  shm::LatencySummary since_start(shm::Metric metric) const noexcept;
  // The last complete window, computed when it closed; zero count before the first closes
  // or when a whole window passed without a cycle.
  const shm::LatencySummary& last_second(shm::Metric metric) const noexcept;
  const shm::BinCounts& since_start_bins(shm::Metric metric) const noexcept;

  const JitterCounters& counters() const noexcept { return counters_; }
  int64_t last_window_start_ns() const noexcept { return last_window_start_ns_; }
  const JitterParams& params() const noexcept { return params_; }
  // [service] deadline_ms = "auto": the deadline once it is learnt (service/loop/auto_deadline.hpp).
  void set_deadline_ns(int64_t deadline_ns) noexcept { params_.deadline_ns = deadline_ns; }

  // Copies the summaries, deadline, window start and this class's counters into the segment's
  // Stats block (the loop's other counters are left alone). Computes since_start percentiles.
  void fill_stats(shm::Stats& stats) const noexcept;

 private:
  void roll_window(int64_t now_ns) noexcept;

  JitterParams params_;
  JitterCounters counters_;
  int64_t previous_edge_ns_ = 0;
  bool have_previous_edge_ = false;
  int64_t window_start_ns_ = 0;
  int64_t last_window_start_ns_ = 0;
  std::array<MetricAccumulator, shm::kMetricCount> since_start_{};
  std::array<MetricAccumulator, shm::kMetricCount> window_{};
  std::array<shm::LatencySummary, shm::kMetricCount> last_second_{};
};

}  // namespace cubed::rt
