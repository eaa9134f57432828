#include "rate_window.hpp"

#include <algorithm>
#include <cmath>

namespace cubed::cubestat {

RateStats rate_over_window(const shm::Segment& segment, uint64_t newest_seq, int64_t window_ns) noexcept {
  RateStats r;
  r.window_ns = window_ns;
  if (newest_seq == 0) return r;
  shm::RingSample later{};
  if (segment.ring[newest_seq % shm::kRingCapacity].load(later) != shm::ReadResult::ok ||
      later.state.sample_seq != newest_seq)
    return r;
  const int64_t newest_edge = later.state.edge_time_ns;
  // Welford's running mean and variance: stable for 2047 periods of ~5e6 ns.
  double mean = 0.0, m2 = 0.0;
  double lo = 0.0, hi = 0.0;
  uint64_t n = 0;
  // A slot may be overwritten while we walk (the writer laps it): the seq check stops there.
  for (uint64_t seq = newest_seq - 1; seq >= 1 && newest_seq - seq < shm::kRingCapacity; --seq) {
    shm::RingSample s{};
    if (segment.ring[seq % shm::kRingCapacity].load(s) != shm::ReadResult::ok || s.state.sample_seq != seq) break;
    if (newest_edge - s.state.edge_time_ns > window_ns) break;
    const auto period = static_cast<double>(later.state.edge_time_ns - s.state.edge_time_ns);
    ++n;
    const double delta = period - mean;
    mean += delta / static_cast<double>(n);
    m2 += delta * (period - mean);
    lo = n == 1 ? period : std::min(lo, period);
    hi = n == 1 ? period : std::max(hi, period);
    later = s;
  }
  if (n == 0) return r;
  r.periods = n;
  r.period_mean_ns = mean;
  r.period_min_ns = lo;
  r.period_max_ns = hi;
  r.period_stddev_ns = std::sqrt(m2 / static_cast<double>(n));
  r.rate_hz = mean > 0.0 ? 1e9 / mean : 0.0;
  return r;
}

}  // namespace cubed::cubestat
