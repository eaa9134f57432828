// The fake data-ready line: a timerfd on CLOCK_MONOTONIC whose expiries fall exactly on the
// grid k·period + grid_phase_ns, the instants at which the simulated sensor-1 accelerometer
// converts, so the fake chip always has a fresh sample at the edge, like the real DRDY.
//
// The grid is off whole periods on purpose. The kernel's tick fires on whole multiples of
// 1/HZ of CLOCK_MONOTONIC, so edges on whole multiples of 5 ms would share their timer
// interrupt with every fourth tick (HZ = 250) or with every tick (HZ = 1000), and wake the
// loop late by the tick's work each time; a real LSM9DS0 runs on its own oscillator, with no
// relation to the tick (docs/timing.md "The simulated data-ready").
//
// The LSM9DS0's data-ready (INT1_XM with P1_DRDYA, CTRL_REG3_XM bit 2) is a level: it rises
// when a conversion completes and falls when the host reads the output registers. The GPIO
// line sees a rising edge only if the host read the previous sample before the next
// conversion. Given the chip's read time (TimerfdDataReadyOptions::data_read_ns), this fake
// models exactly that: a lost interrupt (fault injection) leaves the level high, and no edge
// comes until the loop polls and reads the data; a loop that is late takes the one queued
// edge (its old timestamp) and the next edge follows the next conversion after its read.
// Without it, every expiry is an edge (older ones since the last wait count as skipped).
// A delayed interrupt (fault injection) reaches the loop late with its conversion's timestamp,
// as when the GPIO's interrupt thread runs late: the loop may have polled that conversion by then.
#pragma once

#include <cstdint>
#include <functional>

#include "hw/data_ready.hpp"

namespace cubed::hw {

struct TimerfdDataReadyOptions {
  // Fault injection: the interrupt of an edge is lost, at random with this probability
  // (deterministic from drop_seed), and/or for every n-th edge (0: none).
  double drop_fraction = 0.0;
  uint32_t drop_every_nth = 0;
  uint64_t drop_seed = 1;
  // Fault injection: every n-th edge (0: none) that is not lost arrives delay_ns late, in
  // (0, period_ns), with its own timestamp.
  uint32_t delay_every_nth = 0;
  int64_t delay_ns = 0;
  // When the host last read the data that raise the level (CLOCK_MONOTONIC ns, 0 = never);
  // empty = no level model. Called from wait() only; must not allocate.
  std::function<int64_t()> data_read_ns;
};

class TimerfdDataReady final : public DataReady {
 public:
  // Half a millisecond: at least half a tick from every tick at HZ = 100, 250, 300 and 1000
  // with a 5 ms period (less for a period shorter than that).
  static constexpr int64_t kGridPhaseNs = 500'000;
  static constexpr int64_t grid_phase_ns(int64_t period_ns) noexcept { return kGridPhaseNs % period_ns; }
  // The grid point at or before t_ns: where the simulated chip's clock starts (sim's anchor).
  static constexpr int64_t grid_point_at_or_before(int64_t t_ns, int64_t period_ns) noexcept {
    const int64_t since = t_ns - grid_phase_ns(period_ns);
    return since - since % period_ns + grid_phase_ns(period_ns);
  }

  // period_ns > 0. Throws std::invalid_argument for a bad period, drop_fraction outside
  // [0, 1] or a delay outside (0, period), std::runtime_error if the timer cannot be created.
  explicit TimerfdDataReady(int64_t period_ns, TimerfdDataReadyOptions options = {});
  ~TimerfdDataReady() override;
  TimerfdDataReady(const TimerfdDataReady&) = delete;
  TimerfdDataReady& operator=(const TimerfdDataReady&) = delete;

  // Edge time = the scheduled expiry time of the edge (the kernel's schedule, not the
  // wake-up time).
  Edge wait(int64_t timeout_ns) noexcept override;
  const char* name() const noexcept override { return name_; }

  int64_t period_ns() const noexcept { return period_ns_; }
  // Expiry time of edge k (k = 1 is the first).
  int64_t edge_time_ns(uint64_t k) const noexcept {
    return first_edge_ns_ + static_cast<int64_t>(k - 1) * period_ns_;
  }
  // Interrupts lost to fault injection so far, and conversions that raised no edge because
  // the level was still high (level model only).
  uint64_t dropped() const noexcept { return dropped_; }
  uint64_t no_edge_conversions() const noexcept { return no_edge_conversions_; }
  // Edges whose interrupt was delayed by fault injection so far.
  uint64_t delayed() const noexcept { return delayed_; }

 private:
  bool drop(uint64_t k) noexcept;
  // The level model for expiry k: does it raise an edge?
  bool rises(uint64_t k) noexcept;

  int64_t period_ns_;
  TimerfdDataReadyOptions options_;
  uint64_t drop_threshold_ = 0;  // drop_fraction as a 64-bit fraction of the generator's range
  uint64_t rng_;
  int fd_ = -1;
  int64_t first_edge_ns_ = 0;
  uint64_t expirations_ = 0;  // edges the kernel has reported so far
  bool level_high_ = false;   // the level model's DRDY
  int64_t high_since_ns_ = 0;
  uint64_t dropped_ = 0;
  uint64_t no_edge_conversions_ = 0;
  uint64_t delayed_ = 0;
  bool delay_pending_ = false;  // a delayed edge not yet delivered: edge number, when it arrives
  uint64_t pending_edge_ = 0;
  int64_t pending_due_ns_ = 0;
  char name_[40] = {};
};

}  // namespace cubed::hw
