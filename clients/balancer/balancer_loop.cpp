#include "balancer_loop.hpp"

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::balancer {

BalancerLoop::BalancerLoop(const BalancerConfig& config, shm::SegmentReader& state, Actuator& actuator,
                           Requests& requests, rt::LoopLogQueue* log) noexcept
    : state_(state), actuator_(actuator), requests_(requests), log_(log), machine_(config),
      started_ns_(shm::monotonic_ns()) {}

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
  const int64_t period_ns = state_.header().period_ns;
  // Stale = no new sample within 2 periods of the last one (or of our start, before any).
  const int64_t reference_ns = last_seq_ != 0 ? last_.publish_time_ns : started_ns_;
  const int64_t now0 = shm::monotonic_ns();
  const int64_t deadline_ns = reference_ns + 2 * period_ns > now0 ? reference_ns + 2 * period_ns : now0 + period_ns;
  shm::State s{};
  const bool fresh = state_.wait_for_new_sample(last_seq_, deadline_ns, s) == shm::WaitResult::sample;
  const int64_t now_ns = shm::monotonic_ns();
  if (fresh) {
    last_ = s;
    last_seq_ = s.sample_seq;
  }

  Request request = Request::none;
  if (requests_.terminate.load(std::memory_order_relaxed)) request = Request::stop;
  else if (requests_.stop.exchange(false, std::memory_order_relaxed)) request = Request::stop;
  if (requests_.start.exchange(false, std::memory_order_relaxed)) start_pending_until_ns_ = now_ns + kStartWaitNs;
  if (request == Request::none && start_pending_until_ns_ != 0) {
    // Act on a start at the first fresh valid sample, or give it up after kStartWaitNs (then
    // it is refused with the reason, rather than surprising anyone much later).
    const bool usable = fresh && check_state(last_, now_ns, period_ns, Limits{}) != FaultReason::invalid_state &&
                        check_state(last_, now_ns, period_ns, Limits{}) != FaultReason::stale_state;
    if (usable || now_ns >= start_pending_until_ns_) {
      request = Request::start;
      start_pending_until_ns_ = 0;
    }
  }

  if (requests_.identify.exchange(false, std::memory_order_relaxed)) machine_.request_identification();

  const Mode before = machine_.mode();
  const uint64_t ridden_before = machine_.rejected_ridden();
  const ExcitationPhase phase_before = machine_.excitation().phase();
  Observation obs;
  obs.now_ns = now_ns;
  obs.period_ns = period_ns;
  obs.fresh = fresh;
  obs.state = last_;
  obs.wheel = actuator_.wheel_speed(now_ns);
  const MotorOutput out = machine_.step(obs, request);
  if (!actuator_.apply(out, machine_.mode(), machine_.reason(), now_ns)) {
    machine_.actuator_failed();
    actuator_.disable(FaultReason::actuator_error, now_ns);
  }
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
