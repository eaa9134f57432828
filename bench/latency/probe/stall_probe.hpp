// A probe of the machine itself: one SCHED_FIFO thread pinned to each CPU, waking every
// millisecond on an absolute CLOCK_MONOTONIC schedule. A wake-up later than its time by more
// than the threshold means that CPU was held from real-time threads (the hypervisor took the
// vCPU, a non-preemptible kernel section, RT throttling), and is recorded with its time. A test
// of the real-time chain asks it whether a fault it saw coincides with such a stall, so that
// a stall of the machine is told from a fault of the service, in the same run. Every tick's
// lateness is kept too (up to kLatenessCapacity a CPU): the platform's own wake-up tail, what a
// timing bound on the service is set relative to (tests/latency).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "exact_stats.hpp"

namespace cubed::latency {

struct Stall {
  int cpu = 0;
  int64_t start_ns = 0;   // when the probe should have woken (CLOCK_MONOTONIC)
  int64_t length_ns = 0;  // how late it woke
  int64_t end_ns() const noexcept { return start_ns + length_ns; }
};

class StallProbe {
 public:
  static constexpr int64_t kTickNs = 1'000'000;
  static constexpr std::size_t kLatenessCapacity = 240'000;  // 4 minutes of ticks, a CPU
  // priority: SCHED_FIFO priority of the probe threads (above the chain's, so the chain cannot
  // starve them); threshold_ns: the lateness recorded as a stall.
  StallProbe(int priority, int64_t threshold_ns);
  ~StallProbe();  // stops and joins the threads
  StallProbe(const StallProbe&) = delete;
  StallProbe& operator=(const StallProbe&) = delete;

  // Every thread is pinned and runs under SCHED_FIFO (otherwise its stalls are its own).
  bool realtime() const noexcept;
  int cpus() const noexcept { return static_cast<int>(cpus_.size()); }
  // The stalls that ended in [from_ns, to_ns], of all CPUs.
  std::vector<Stall> stalls_ending_between(int64_t from_ns, int64_t to_ns) const;
  // The longest of those, 0 if none.
  int64_t longest_ending_between(int64_t from_ns, int64_t to_ns) const;
  // Every tick's lateness so far, all CPUs pooled: the wake-up tail of a real-time thread here.
  ExactSummary lateness() const;
  // "cpu 1: 23.4 ms at t+12.3 s, ..." for the stalls in the window, relative to origin_ns.
  std::string describe(int64_t from_ns, int64_t to_ns, int64_t origin_ns) const;

 private:
  struct Cpu;
  static void run(Cpu& cpu, int priority, int64_t threshold_ns, const std::atomic<bool>& stop);
  std::vector<std::unique_ptr<Cpu>> cpus_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
};

}  // namespace cubed::latency
