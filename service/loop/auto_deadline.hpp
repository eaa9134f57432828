// [service] deadline_ms = "auto": the edge-to-published deadline learnt from the service's own
// first seconds instead of guessed. While learning, the deadline is the period (nothing is
// called late that still made its cycle); after kLearnCycles cycles with an edge it is
//   the burst's p99 + the wake-up's p99 + kComputeMarginNs (the estimator and the publish),
// from the jitter accounting's histograms since start (bin upper edges, within 1/16), at most
// the period. Real-time safe: a scan of two histograms, once.
#pragma once

#include <cstdint>
#include <optional>

#include <cubed/shm/latency_bins.hpp>
#include <cubed/shm/layout.hpp>

#include "rt/jitter.hpp"

namespace cubed::service {

struct LearntDeadline {
  int64_t deadline_ns = 0;
  int64_t bus_p99_ns = 0;
  int64_t wakeup_p99_ns = 0;
  uint64_t cycles = 0;     // what it was learnt from
  bool capped = false;     // the sum exceeded the period: the deadline is the period
};

class AutoDeadline {
 public:
  static constexpr uint64_t kLearnCycles = 600;        // 3 s at 5 ms
  static constexpr int64_t kComputeMarginNs = 200'000;  // the estimator, the publish, the clock reads

  // After each cycle's record(): the deadline, once, when learning ends; nullopt otherwise.
  std::optional<LearntDeadline> after_cycle(const rt::JitterAccounting& jitter) noexcept {
    if (done_ || jitter.counters().cycles < kLearnCycles) return std::nullopt;
    done_ = true;
    LearntDeadline d;
    d.cycles = jitter.counters().cycles;
    d.bus_p99_ns = shm::percentile(jitter.since_start_bins(shm::kBus), 0.99).value_or(0);
    d.wakeup_p99_ns = shm::percentile(jitter.since_start_bins(shm::kWakeup), 0.99).value_or(0);
    const int64_t period_ns = jitter.params().nominal_period_ns;
    d.deadline_ns = d.bus_p99_ns + d.wakeup_p99_ns + kComputeMarginNs;
    d.capped = d.deadline_ns > period_ns;
    if (d.capped) d.deadline_ns = period_ns;
    return d;
  }

 private:
  bool done_ = false;
};

}  // namespace cubed::service
