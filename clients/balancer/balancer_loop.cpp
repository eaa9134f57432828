#include "balancer_loop.hpp"

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::balancer {

BalancerLoop::BalancerLoop(const BalancerConfig& config, shm::SegmentReader& state, Actuator& actuator,
                           Requests& requests, rt::LoopLogQueue* log,
                           shm::ChannelWriter<shm::ControllerStatus>* status) noexcept
    : state_(state), actuator_(actuator), requests_(requests), log_(log), status_channel_(status),
      max_late_periods_(config.limits.max_late_periods), machine_(config), started_ns_(shm::monotonic_ns()) {}

void BalancerLoop::note_sample(const shm::State& s, int64_t now_ns) noexcept {
  if (last_seq_ != 0) {
    const int64_t gap_ns = s.publish_time_ns - last_.publish_time_ns;
    if (gap_ns > status_.longest_gap_ns) status_.longest_gap_ns = gap_ns;
    if (late_periods_ > 0) {
      ++status_.late_samples;
      if (log_ != nullptr)
        log_->log(rt::Severity::notice, now_ns,
                  "late sample {} came {:.2f} ms after the one before (output held {} periods; late samples so far {})",
                  s.sample_seq, static_cast<double>(gap_ns) * 1e-6, late_periods_, status_.late_samples);
    }
  }
  late_periods_ = 0;
  writer_lost_ = false;
}

void BalancerLoop::judge_missing_sample(Observation& obs, int64_t now_ns) noexcept {
  if (last_seq_ == 0) return;  // nothing yet to be late: stale
  if (writer_lost_) {
    obs.writer_lost = true;
    return;
  }
  const shm::WriterCheck writer = state_.check_writer();
  const double age_ms = static_cast<double>(now_ns - last_.publish_time_ns) * 1e-6;
  if (writer != shm::WriterCheck::alive) {
    writer_lost_ = true;
    obs.writer_lost = true;
    ++status_.writer_lost;
    if (log_ != nullptr)
      log_->log(rt::Severity::warning, now_ns,
                "cubed (pid {}) is {} (1 stopped, 2 gone): last sample {} was {:.2f} ms ago; motor off",
                state_.header().writer_pid, static_cast<uint32_t>(writer), last_.sample_seq, age_ms);
    return;
  }
  ++late_periods_;
  obs.late = late_periods_ <= max_late_periods_;
  if (late_periods_ == 1 && log_ != nullptr)
    log_->log(rt::Severity::notice, now_ns,
              "no sample for {:.2f} ms, cubed (pid {}) alive: late, holding the output up to {} periods more",
              age_ms, state_.header().writer_pid, max_late_periods_);
}

void BalancerLoop::publish_status(const MotorOutput& out, const Observation& obs, int64_t now_ns) noexcept {
  shm::ControllerStatus& st = status_;
  ++st.seq;
  st.time_ns = now_ns;
  st.sample_seq = last_seq_;
  st.torque_nm = out.motor_enabled ? out.torque_nm : 0.0;
  st.flags = (out.motor_enabled ? shm::kControllerMotorEnabled : 0U) | (actuator_.brake_applied(out) ? shm::kControllerBrakeOn : 0U) |
             (!obs.fresh && obs.late ? shm::kControllerHolding : 0U) |
             (obs.writer_lost ? shm::kControllerWriterLost : 0U);
  st.mode = static_cast<uint32_t>(machine_.mode());
  st.reason = static_cast<uint32_t>(machine_.reason());
  shm::set_text(st.mode_text, to_string(machine_.mode()));
  shm::set_text(st.reason_text, to_string(machine_.reason()));
  st.held_cycles = machine_.held_cycles();
  st.rejected_ridden = machine_.rejected_ridden();
  st.faults = machine_.faults();
  if (status_channel_ != nullptr) status_channel_->publish(st);
}

void BalancerLoop::recover_inputs(int64_t now_ns) noexcept {
  // The stale path, motor already off: find a restarted cubed (new generation) and the
  // driver's report channel again. Syscalls, rate-limited.
  if (now_ns < next_recover_ns_) return;
  next_recover_ns_ = now_ns + kReopenEveryNs;
  try {
    if (state_.generation_changed()) {
      state_.reopen();
      last_seq_ = 0;
      last_ = shm::State{};
      late_periods_ = 0;
      writer_lost_ = false;
      if (log_) log_->log(rt::Severity::notice, now_ns, "state segment reopened: cubed restarted");
    }
  } catch (const std::exception&) {
    // Still gone or half-created: try again later.
  }
  actuator_.recover();
}

bool BalancerLoop::cycle() noexcept {
  // One writer: a plain load and store, no locked read-modify-write on the cycle's path.
  cycles_.store(cycles_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  const int64_t period_ns = state_.period_ns();
  // Due: 2 periods after the last sample (or our start, before any), then one period more per
  // late period while its writer lives.
  const int64_t reference_ns = last_seq_ != 0 ? last_.publish_time_ns : started_ns_;
  const int64_t now0 = shm::monotonic_ns();
  const int64_t due_ns = reference_ns + (2 + int64_t{late_periods_}) * period_ns;
  const int64_t deadline_ns = due_ns > now0 ? due_ns : now0 + period_ns;
  shm::State s{};
  const bool fresh = state_.wait_for_new_sample(last_seq_, deadline_ns, s) == shm::WaitResult::sample;
  const int64_t now_ns = shm::monotonic_ns();
  Observation obs;
  if (fresh) {
    note_sample(s, now_ns);
    last_ = s;
    last_seq_ = s.sample_seq;
  } else {
    judge_missing_sample(obs, now_ns);
  }

  // An operator's stop always wins. The start is read before the stop: a stop that follows a
  // start is then seen in the same cycle or a later one, never before it. A stop (or
  // terminate) cancels the start waiting for a sample, and any start seen with it.
  Request request = Request::none;
  const bool start = requests_.start.exchange(false, std::memory_order_acquire);
  const bool stop = requests_.stop.exchange(false, std::memory_order_acquire);
  if (stop || requests_.terminate.load(std::memory_order_acquire)) {
    // A start stored before this stop is visible now (release/acquire): drop it too.
    (void)requests_.start.exchange(false, std::memory_order_acquire);
    start_pending_until_ns_ = 0;
    request = Request::stop;
  } else if (start) {
    start_pending_until_ns_ = now_ns + kStartWaitNs;
  }
  if (request == Request::none && start_pending_until_ns_ != 0) {
    // Act on a start at the first fresh valid sample, or give it up after kStartWaitNs (then
    // it is refused with the reason, rather than surprising anyone much later).
    const FaultReason verdict = check_state(last_, now_ns, period_ns, Limits{});
    const bool usable = fresh && verdict != FaultReason::invalid_state && verdict != FaultReason::stale_state;
    if (usable || now_ns >= start_pending_until_ns_) {
      request = Request::start;
      start_pending_until_ns_ = 0;
    }
  }

  if (requests_.identify.exchange(false, std::memory_order_relaxed)) machine_.request_identification();

  const Mode before = machine_.mode();
  const uint64_t ridden_before = machine_.rejected_ridden();
  const ExcitationPhase phase_before = machine_.excitation().phase();
  obs.now_ns = now_ns;
  obs.period_ns = period_ns;
  obs.fresh = fresh;
  obs.state = last_;
  obs.wheel = actuator_.wheel_speed(now_ns);
  const uint64_t faults_before = machine_.faults();
  MotorOutput out = machine_.step(obs, request);
  bool device_failed = false;
  if (!actuator_.apply(out, machine_.mode(), machine_.reason(), now_ns)) {
    machine_.actuator_failed();
    actuator_.disable(FaultReason::actuator_error, now_ns);
    out = MotorOutput{};
    device_failed = true;
  }
  // A fault cancels a waiting start: the motor comes back only on a start given after it.
  if (device_failed || machine_.faults() != faults_before) start_pending_until_ns_ = 0;
  publish_status(out, obs, now_ns);
  const Mode after = machine_.mode();
  if (machine_.rejected_ridden() != ridden_before && log_ != nullptr)
    log_->log(rt::Severity::notice, now_ns,
              "rode through sample {} (status {:#x}, not valid): holding {:.4f} N m ({} ridden through so far)",
              last_.sample_seq, last_.status, out.torque_nm, machine_.rejected_ridden());
  if (after != before && log_ != nullptr) {
    // Literal formats only (the queue keeps the pointer); the numbers say the rest.
    log_->log(after == Mode::fault ? rt::Severity::warning : rt::Severity::notice, now_ns,
              "mode {} -> {} (0 idle, 1 spin-up, 2 brake, 3 balance, 4 fault), reason {}, phi {:.4f} rad",
              static_cast<uint32_t>(before), static_cast<uint32_t>(after), static_cast<uint32_t>(machine_.reason()),
              last_.phi);
    if (after == Mode::fault)
      log_->log(rt::Severity::warning, now_ns, "fault on sample {}: status {:#x} (shm::Status bits), phi_dot {:.4f} rad/s, fresh {}",
                last_.sample_seq, last_.status, last_.phi_dot, fresh ? 1 : 0);
  }
  if (machine_.excitation().phase() != phase_before) log_excitation(phase_before, now_ns);
  if (!fresh || !obs.wheel.ok) {
    if (after == Mode::idle || after == Mode::fault) recover_inputs(now_ns);
  }
  return !requests_.terminate.load(std::memory_order_relaxed);
}

void BalancerLoop::log_excitation(ExcitationPhase before, int64_t now_ns) noexcept {
  if (log_ == nullptr) return;
  const Excitation& e = machine_.excitation();
  const auto phase = static_cast<uint32_t>(e.phase());
  if (e.phase() != ExcitationPhase::ended) {
    log_->log(rt::Severity::info, now_ns,
              "identify: phase {} -> {} (0 off, 1 settle, 2 steps, 3 fall, 4 ended), phi {:.4f} rad, phi_dot {:.4f} rad/s",
              static_cast<uint32_t>(before), phase, last_.phi, last_.phi_dot);
    return;
  }
  const double elapsed_s = static_cast<double>(now_ns - e.started_ns()) * 1e-9;
  log_->log(e.ended_by() == ExcitationEnd::duration ? rt::Severity::notice : rt::Severity::warning, now_ns,
            "identify: experiment ended ({} = 1 duration_s passed, 2 fault, 3 stop) after {:.1f} s: {} falls, {} "
            "torque steps; balancing goes on unless it faulted",
            static_cast<uint32_t>(e.ended_by()), elapsed_s, e.falls(), e.steps());
}

void BalancerLoop::run(uint64_t max_cycles) noexcept {
  while (cycle()) {
    if (max_cycles != 0 && cycles() >= max_cycles) break;
  }
  actuator_.disable(FaultReason::stopped, shm::monotonic_ns());
}

}  // namespace cubed::balancer
