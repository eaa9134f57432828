#include "mode_machine.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cubed::balancer {
namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
// "At rest" on a face, and "still enough to balance from" when started upright.
constexpr double kRestPhiDot_rad_s = 0.3;
constexpr double kUprightStartPhiDot_rad_s = 1.0;
}  // namespace

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::idle: return "idle";
    case Mode::spin_up: return "spin-up";
    case Mode::brake: return "brake";
    case Mode::balance: return "balance";
    case Mode::fault: return "fault";
  }
  return "unknown";
}

ModeMachine::ModeMachine(const BalancerConfig& c) noexcept
    : limits_(c.limits),
      jump_(c.jump_up),
      law_(c.gains, c.limits.max_torque_nm),
      excitation_(c.identify),
      floor_rad_(c.jump_up.floor_angle_deg * kDegToRad),
      face_tol_rad_(c.jump_up.face_tolerance_deg * kDegToRad),
      catch_rad_(c.jump_up.catch_deg * kDegToRad),
      max_phi_rad_(c.limits.max_balance_phi_deg * kDegToRad) {}

void ModeMachine::enter_fault(FaultReason r) noexcept {
  if (mode_ != Mode::fault) ++faults_;
  mode_ = Mode::fault;
  reason_ = r;
  excitation_.end(ExcitationEnd::fault);
}

bool ModeMachine::on_face(const shm::State& s) const noexcept {
  return std::abs(std::abs(s.phi) - floor_rad_) <= face_tol_rad_;
}

void ModeMachine::start(const Observation& obs, FaultReason verdict) noexcept {
  if (verdict != FaultReason::none) return enter_fault(verdict);
  const shm::State& s = obs.state;
  reason_ = FaultReason::none;
  mode_since_ns_ = obs.now_ns;
  if (on_face(s) && std::abs(s.phi_dot) < kRestPhiDot_rad_s) {
    // Lying at -45°: spin the wheel positive; its reaction presses the cube onto the face,
    // and braking hands the positive momentum to the body, which rises towards 0 (plant.hpp).
    target_wheel_speed_ = s.phi < 0 ? jump_.wheel_speed_rad_s : -jump_.wheel_speed_rad_s;
    mode_ = Mode::spin_up;
    spin_torque_nm_ = 0.0;
  } else if (std::abs(s.phi) < catch_rad_ && std::abs(s.phi_dot) < kUprightStartPhiDot_rad_s) {
    mode_ = Mode::balance;
  } else {
    enter_fault(FaultReason::start_refused);
  }
}

MotorOutput ModeMachine::step(const Observation& obs, Request request) noexcept {
  const MotorOutput off{};
  if (request == Request::stop) {
    mode_ = Mode::idle;
    reason_ = FaultReason::stopped;
    excitation_.end(ExcitationEnd::stopped);
    return off;
  }
  const FaultReason state_verdict = obs.fresh         ? check_state(obs.state, obs.now_ns, obs.period_ns, limits_)
                                    : obs.writer_lost ? FaultReason::writer_lost
                                                      : FaultReason::stale_state;
  if (request == Request::start && (mode_ == Mode::idle || mode_ == Mode::fault)) start(obs, state_verdict);

  if (mode_ == Mode::idle || mode_ == Mode::fault) return off;
  if (!obs.fresh && obs.late) {
    // A late sample, its writer alive (a lost edge polled late, a stalled loop): nothing new
    // to act on and nothing wrong yet. Hold the output, as for a rejected sample; the wheel
    // must still be in its limits (its report may be as late as the sample on the simulated
    // cube, whose driver runs inside cubed).
    const FaultReason wheel_verdict = check_wheel(obs.wheel, obs.now_ns, obs.period_ns, limits_,
                                                  2 + int64_t{limits_.max_late_periods});
    if (wheel_verdict != FaultReason::none) {
      enter_fault(wheel_verdict);
      return off;
    }
    ++held_cycles_;
    switch (mode_) {
      case Mode::spin_up: return {true, spin_torque_nm_, false};
      case Mode::brake: return {false, 0.0, true};
      default: return last_balance_;
    }
  }
  // Active modes: every cycle must pass every check, or the motor goes off for good.
  if (state_verdict != FaultReason::none) {
    // Braking: the motor is already off and the jump is under way. The brake's jolt (~8 N m,
    // several g at the sensors) saturates the ±2 g accelerometers for a few samples, which
    // the estimator rightly flags; such samples are sat out with the brake held, never acted
    // on. A stale state or a writer found gone still faults (no sample will come to catch the
    // cube on), and brake_timeout_s bounds the wait.
    const bool flagged = state_verdict == FaultReason::invalid_state || state_verdict == FaultReason::implausible_state;
    const bool jolt = mode_ == Mode::brake && flagged &&
                      static_cast<double>(obs.now_ns - mode_since_ns_) <= jump_.brake_timeout_s * 1e9;
    if (jolt) return {false, 0.0, true};
    // Balancing: hold the last command through a short run of rejected samples (never act on
    // them). The wheel does not depend on the sample: its checks apply as in every cycle; the
    // tilt check applies to the next good sample.
    if (mode_ == Mode::balance && flagged && rejected_run_ < limits_.max_rejected_samples) {
      const FaultReason wheel_verdict = check_wheel(obs.wheel, obs.now_ns, obs.period_ns, limits_);
      if (wheel_verdict != FaultReason::none) {
        enter_fault(wheel_verdict);
        return off;
      }
      ++rejected_run_;
      ++rejected_ridden_;
      return last_balance_;
    }
    enter_fault(state_verdict);
    return off;
  }
  rejected_run_ = 0;
  const FaultReason wheel_verdict = check_wheel(obs.wheel, obs.now_ns, obs.period_ns, limits_);
  if (wheel_verdict != FaultReason::none) {
    enter_fault(wheel_verdict);
    return off;
  }
  const shm::State& s = obs.state;
  const double w = obs.wheel.speed_rad_s;
  switch (mode_) {
    case Mode::spin_up: {
      if (!on_face(s)) {
        enter_fault(FaultReason::tilt_limit);  // lifted off its face while spinning up
        return off;
      }
      const double settle_ns = jump_.settle_s * 1e9;
      if (static_cast<double>(obs.now_ns - mode_since_ns_) >= settle_ns &&
          std::abs(w - target_wheel_speed_) < jump_.speed_tolerance * std::abs(target_wheel_speed_)) {
        mode_ = Mode::brake;
        mode_since_ns_ = obs.now_ns;
        return {false, 0.0, true};
      }
      // Slew-limited: a torque step rings the floor contact, and the estimator rightly flags
      // the samples of that jolt implausible (seen with cubed at 0 -> 0.4 N m in one period).
      const double wanted = std::clamp(jump_.spin_gain_nm_s * (target_wheel_speed_ - w), -limits_.max_torque_nm,
                                       limits_.max_torque_nm);
      const double step_nm = jump_.spin_torque_rate_nm_per_s * static_cast<double>(obs.period_ns) * 1e-9;
      spin_torque_nm_ = std::clamp(wanted, spin_torque_nm_ - step_nm, spin_torque_nm_ + step_nm);
      return {true, spin_torque_nm_, false};
    }
    case Mode::brake:
      if (std::abs(s.phi) < catch_rad_) {
        mode_ = Mode::balance;
        mode_since_ns_ = obs.now_ns;
        break;  // balance from this very sample
      }
      if (std::abs(s.phi) > floor_rad_ + face_tol_rad_ ||
          static_cast<double>(obs.now_ns - mode_since_ns_) > jump_.brake_timeout_s * 1e9) {
        enter_fault(std::abs(s.phi) > floor_rad_ + face_tol_rad_ ? FaultReason::tilt_limit : FaultReason::jump_failed);
        return off;
      }
      return {false, 0.0, true};
    default:
      break;
  }
  // Mode::balance
  if (std::abs(s.phi) > max_phi_rad_) {
    enter_fault(FaultReason::tilt_limit);
    return off;
  }
  const double lqr_nm = law_.torque_nm(s.phi, s.phi_dot, w);
  const ExcitationCommand e = excitation_.step(obs.now_ns, s.phi, s.phi_dot);
  if (e.zero_torque) {
    last_balance_ = {true, 0.0, false};  // a fall: T_M exactly 0, motor still enabled
  } else {
    last_balance_ = {true, std::clamp(lqr_nm + e.add_nm, -limits_.max_torque_nm, limits_.max_torque_nm), false};
  }
  return last_balance_;
}

}  // namespace cubed::balancer
