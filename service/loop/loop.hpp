// The real-time loop of cubed, and nothing else runs on its thread:
//   wait for the data-ready edge → one I²C burst → decode → (the motor driver's report: a
//   seqlock read) → estimate → seqlock publish → account the timing → wait again.
// In the steady state a cycle makes no heap allocation, takes no page fault, and makes no
// syscall other than the edge wait (ppoll + read), the burst's one ioctl, and clock reads
// (vDSO). Logging goes through a lock-free queue to a non-real-time thread.
#pragma once

#include <atomic>
#include <cstdint>

#include <cubed/shm/channel_follower.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/writer.hpp>

#include "estimator/estimator.hpp"
#include "hw/bus_meter.hpp"
#include "hw/data_ready.hpp"
#include "loop/auto_deadline.hpp"
#include "lsm9ds0/driver.hpp"
#include "pipeline/drive_input.hpp"
#include "rt/jitter.hpp"
#include "rt/log_queue.hpp"
#include "rt/rate_limit.hpp"

namespace cubed::service {

struct LoopParams {
  int64_t period_ns = 5'000'000;
  int64_t deadline_ns = 1'000'000;
  // No edge by this many periods after the last one: poll the sensors by STATUS (config key
  // data_ready.timeout_periods: the LSM9DS0's level-triggered data-ready gives no further
  // edge after a lost one until the data are read, so the poll must come early).
  double timeout_periods = 1.25;
  uint64_t max_cycles = 0;       // 0 = run until stopped (tests and benchmarks set a count)
  bool deadline_auto = false;    // learn it (auto_deadline.hpp); deadline_ns is then unused
  uint32_t bus_clock_hz = 400'000;  // the SCL rate configured (lsm9ds0.bus_clock_hz)
};

using MotorReportFollower = shm::ChannelFollower<shm::MotorReport>;

class Loop {
 public:
  // motor_report: the motor driver's report channel, read every cycle for the estimator's drive
  // input (the model mode needs it) and published with each sample; null = none.
  Loop(const LoopParams& params, hw::DataReady& data_ready, lsm9ds0::Lsm9ds0Pair& sensors,
       estimator::Estimator& estimator, const estimator::Calibration& calibration,
       shm::SegmentWriter& segment, rt::LoopLogQueue& log, MotorReportFollower* motor_report = nullptr) noexcept;

  // Runs cycles until `stop` is set (checked every cycle, and a signal interrupts the wait)
  // or max_cycles have been published.
  void run(const std::atomic<bool>& stop) noexcept;

  // One cycle; exposed for tests that step the loop themselves.
  void cycle() noexcept;

  // Published samples so far; the supervisory thread watches it advance (any thread).
  uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }

 private:
  void read_drive(int64_t edge_time_ns) noexcept;
  void publish_stats(bool window_rolled) noexcept;
  void log_faults(const lsm9ds0::BurstResult& burst, const rt::CycleVerdict& verdict, bool edge_missed,
                  int64_t now_ns) noexcept;
  void measure_bus(int64_t now_ns) noexcept;
  void learn_deadline(int64_t now_ns) noexcept;

  LoopParams params_;
  hw::DataReady& data_ready_;
  lsm9ds0::Lsm9ds0Pair& sensors_;
  estimator::Estimator& estimator_;
  const estimator::Calibration& calibration_;  // for the calibrated values in Stats
  shm::SegmentWriter& segment_;
  rt::LoopLogQueue& log_;
  MotorReportFollower* motor_report_;
  rt::JitterAccounting jitter_;
  AutoDeadline auto_deadline_;
  hw::BusMeter bus_meter_;
  hw::BusEstimate logged_bus_{};  // the bus figures the log last told
  pipeline::Drive drive_{};  // the last report; fresh only in the cycle that read a current one

  shm::Stats stats_{};       // built up in place, published every cycle
  uint64_t sample_seq_ = 0;
  // The sensor-1 accelerometer's conversion grid as the edges (and polls) show it: the last
  // conversion taken (the last sample's edge_time_ns), the next one after this cycle's read,
  // and when to poll for it if its edge does not come: timeout_periods after the one before it
  // (0 before the first cycle).
  int64_t conversion_ns_ = 0;
  int64_t next_conversion_ns_ = 0;
  int64_t next_poll_ns_ = 0;
  uint64_t edge_timeouts_ = 0;   // waits that ended without an edge (sensors polled)
  uint64_t edge_errors_ = 0;     // waits that failed outright
  uint64_t overruns_ = 0;        // edges not taken as a sample: queued behind a newer one (the
                                 // loop was late), or late for a conversion already polled
  uint64_t saturated_samples_ = 0;
  uint64_t implausible_samples_ = 0;
  uint64_t invalid_published_ = 0;
  rt::RateLimit fault_log_limit_{shm::kNsPerSecond};     // at most one fault line per second
  rt::RateLimit drive_reopen_limit_{shm::kNsPerSecond};  // a stale driver channel looked up 1/s
  std::atomic<uint64_t> published_{0};
};

}  // namespace cubed::service
