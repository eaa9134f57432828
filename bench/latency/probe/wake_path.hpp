// The wake-up mechanism alone, without cubed: one SCHED_FIFO thread pinned to a CPU that wakes
// at the loop's period by one of two kernel paths, and records how late each wake-up was:
//   nanosleep  clock_nanosleep(TIMER_ABSTIME), as cyclictest waits (a control: against
//              cyclictest in the same seconds it should come out at 1.0x)
//   timerfd    ppoll on a timerfd then read(2) of its expiry count, as cubed's simulated
//              data-ready waits (hw/timerfd_data_ready.cpp), stamped after the ppoll and again
//              after the read, which is where the loop takes its wake-up time
// Beside cyclictest this tells how much of cubed's wake-up ratio is the wait path of the fake
// data-ready (which a Pi does not run: there the edge is a GPIO interrupt) and how much is cubed.
#pragma once

#include <cstdint>
#include <string>

#include "exact_stats.hpp"

namespace cubed::latency {

enum class WakePath { nanosleep, timerfd };

struct WakePathOptions {
  WakePath path = WakePath::nanosleep;
  int cpu = 1;
  int priority = 80;
  int64_t period_ns = 5'000'000;
  int duration_s = 30;
  // The schedule's offset from whole multiples of the period (the fake data-ready's grid is at
  // offset 0; cyclictest's is wherever it started).
  int64_t phase_ns = 0;
};

struct WakePathResult {
  bool realtime = false;       // pinned, SCHED_FIFO and mlockall all took
  std::string error;           // why not, or why the run failed
  ExactSummary woken;          // lateness when the wait returned (after ppoll / clock_nanosleep)
  ExactSummary after_read;     // timerfd: lateness after the read of the expiry count too
};

// Runs on a thread of its own for the duration and returns its figures.
WakePathResult run_wake_path(const WakePathOptions& options);
const char* to_string(WakePath path) noexcept;

}  // namespace cubed::latency
