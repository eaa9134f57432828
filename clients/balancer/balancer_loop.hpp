// The balancer's cycle, driven by the estimator's samples: wait for the next sample (bounded
// spin, then sleep: shm::SegmentReader::wait_for_new_sample, deadline = the last sample's
// publish time + 2 periods), read the wheel speed, step the mode machine, command the actuator,
// publish its status (shm::ControllerStatus, for cubestat).
// No sample by the deadline: is its writer alive (SegmentReader::check_writer)? Gone (stopped,
// exited, kill -9) → the motor off at once, within 2 periods of the last sample. Alive → the
// sample is late: the output is held and the wait goes on one period at a time, up to
// limits.max_late_periods more; then stale, motor off. Requests (start/stop/terminate) come
// from signal handlers as atomics (stored with release, taken with acquire). An operator's
// stop always wins: a stop or terminate cancels a start still waiting for a usable sample,
// and a start and a stop seen in the same cycle are a stop; a fault cancels a waiting start
// too. Per cycle: no allocation, no syscall but the wait's sleep
// phase and the actuator's own I/O (none for the simulator's channels), plus the writer check
// (/proc) once per period while a sample is late. Transitions, late samples and the
// identification experiment's phases are logged through the lock-free queue.
#pragma once

#include <atomic>
#include <cstdint>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/reader.hpp>

#include "actuator.hpp"
#include "balancer_config.hpp"
#include "mode_machine.hpp"
#include "rt/log_queue.hpp"

namespace cubed::balancer {

struct Requests {
  std::atomic<bool> start{false};      // SIGUSR1 or --auto-start
  std::atomic<bool> stop{false};       // SIGUSR2: motor off, idle; cancels any start not yet acted on
  std::atomic<bool> terminate{false};  // SIGTERM / SIGINT / SIGHUP / SIGQUIT: motor off, exit
  std::atomic<bool> identify{false};   // --identify: the experiment, once balancing (excitation.hpp)
};

class BalancerLoop {
 public:
  // A start that arrives before cubed's first valid sample waits this long for one (unless a
  // stop, terminate or fault comes first).
  static constexpr int64_t kStartWaitNs = 5'000'000'000;
  // While stale, how often the segment is checked for a restarted cubed (syscalls).
  static constexpr int64_t kReopenEveryNs = 500'000'000;

  // status: where each cycle's shm::ControllerStatus goes (null: nowhere).
  BalancerLoop(const BalancerConfig& config, shm::SegmentReader& state, Actuator& actuator, Requests& requests,
               rt::LoopLogQueue* log = nullptr, shm::ChannelWriter<shm::ControllerStatus>* status = nullptr) noexcept;

  // One cycle; returns false once terminate was requested (the motor is then off).
  bool cycle() noexcept;
  // Cycles until terminate or max_cycles (0 = unbounded).
  void run(uint64_t max_cycles = 0) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return machine_.mode(); }
  [[nodiscard]] FaultReason reason() const noexcept { return machine_.reason(); }
  // Cycles so far; any thread (the systemd watchdog thread watches it advance).
  [[nodiscard]] uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_relaxed); }
  [[nodiscard]] const Excitation& excitation() const noexcept { return machine_.excitation(); }
  // The last status published (also kept without a channel, for tests and the exit summary).
  [[nodiscard]] const shm::ControllerStatus& status() const noexcept { return status_; }

 private:
  void recover_inputs(int64_t now_ns) noexcept;
  void log_excitation(ExcitationPhase before, int64_t now_ns) noexcept;
  // The wait's outcome without a sample: late (writer alive, within max_late_periods), lost, stale.
  void judge_missing_sample(Observation& obs, int64_t now_ns) noexcept;
  void note_sample(const shm::State& s, int64_t now_ns) noexcept;
  void publish_status(const MotorOutput& out, const Observation& obs, int64_t now_ns) noexcept;

  shm::SegmentReader& state_;
  Actuator& actuator_;
  Requests& requests_;
  rt::LoopLogQueue* log_;
  shm::ChannelWriter<shm::ControllerStatus>* status_channel_;
  uint32_t max_late_periods_;
  ModeMachine machine_;
  shm::ControllerStatus status_{};
  uint32_t late_periods_ = 0;   // deadlines passed since the last sample, its writer alive
  bool writer_lost_ = false;    // the writer was found gone; cleared by a sample or a reopen
  shm::State last_{};
  uint64_t last_seq_ = 0;
  int64_t started_ns_;
  int64_t start_pending_until_ns_ = 0;
  int64_t next_recover_ns_ = 0;
  std::atomic<uint64_t> cycles_{0};  // written by the loop's thread only
};

}  // namespace cubed::balancer
