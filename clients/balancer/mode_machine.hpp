// The balancer's modes and what it commands in each (Gajamohan et al., "The Cubli", IROS 2012,
// §III: spin the wheel up, brake to hand its momentum to the body, catch it upright):
//
//   idle ──start──▶ spin_up ──speed reached──▶ brake ──|phi| < catch──▶ balance
//     ▲  (on a face)          (motor on, speed loop)   (motor off, brake on)   (motor on, u = -K x)
//     │   start while upright ─────────────────────────────────────────────────▶ balance
//     └──stop── any          any safety verdict, tilt, brake timeout ──▶ fault (motor off)
//
// In brake, samples flagged invalid or implausible (the brake's jolt saturates the
// accelerometers) are sat out with the motor off and the brake on, up to brake_timeout_s;
// balance starts only on a valid sample. In balance, up to limits.max_rejected_samples such
// samples in a row are ridden through with the last command held. A late sample (its writer
// alive) is waited for with the output held, up to limits.max_late_periods; a stale state
// beyond that, or a writer found gone, faults.
// The motor is on only in spin_up and balance, and only while every check passes; fault and
// idle keep it off until the next start command (no automatic re-enable). Pure logic over
// the cycle's inputs: no clock, no I/O, so every transition is unit-tested.
// In balance, an armed identification experiment (excitation.hpp) may add torque steps or
// command T_M = 0 for a fall, always after every check above; a fault or a stop ends it.
#pragma once

#include <cstdint>

#include <cubed/shm/layout.hpp>

#include "balancer_config.hpp"
#include "control_law.hpp"
#include "excitation.hpp"
#include "safety.hpp"

namespace cubed::balancer {

enum class Mode : uint32_t { idle = 0, spin_up = 1, brake = 2, balance = 3, fault = 4 };
const char* to_string(Mode m) noexcept;

enum class Request : uint8_t { none, start, stop };

struct Observation {
  int64_t now_ns = 0;
  int64_t period_ns = 5'000'000;
  bool fresh = false;  // a new sample arrived before the wait's deadline (2 periods)
  // Not fresh: the writer is alive and the sample merely late, within limits.max_late_periods
  // (hold the last command); or the writer is gone (motor off at once). Neither: stale.
  bool late = false;
  bool writer_lost = false;
  shm::State state{};
  WheelReading wheel{};
};

struct MotorOutput {
  bool motor_enabled = false;
  double torque_nm = 0.0;
  bool brake = false;
};

class ModeMachine {
 public:
  explicit ModeMachine(const BalancerConfig& config) noexcept;

  MotorOutput step(const Observation& obs, Request request) noexcept;
  // The actuator failed to take the last output: fault (motor off).
  void actuator_failed() noexcept { enter_fault(FaultReason::actuator_error); }
  // --identify: run the identification experiment once balancing (after a jump-up).
  void request_identification() noexcept { excitation_.arm(); }

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] FaultReason reason() const noexcept { return reason_; }
  [[nodiscard]] const Excitation& excitation() const noexcept { return excitation_; }
  // Samples balance rode through (limits.max_rejected_samples), for the log and tests.
  [[nodiscard]] uint64_t rejected_ridden() const noexcept { return rejected_ridden_; }
  // Cycles an active mode held its output for a late sample; entries into fault.
  [[nodiscard]] uint64_t held_cycles() const noexcept { return held_cycles_; }
  [[nodiscard]] uint64_t faults() const noexcept { return faults_; }

 private:
  void enter_fault(FaultReason r) noexcept;
  void start(const Observation& obs, FaultReason state_verdict) noexcept;
  [[nodiscard]] bool on_face(const shm::State& s) const noexcept;

  Limits limits_;
  JumpUp jump_;
  ControlLaw law_;
  Excitation excitation_;
  double floor_rad_, face_tol_rad_, catch_rad_, max_phi_rad_;
  Mode mode_ = Mode::idle;
  FaultReason reason_ = FaultReason::none;
  double target_wheel_speed_ = 0.0;  // signed: spins away from the face it lies on
  int64_t mode_since_ns_ = 0;
  double spin_torque_nm_ = 0.0;  // last spin-up torque, for the slew limit
  MotorOutput last_balance_{};    // the last command balancing gave, held through a rejected sample
  uint32_t rejected_run_ = 0;     // rejected samples in a row while balancing
  uint64_t rejected_ridden_ = 0;  // ... ridden through since construction
  uint64_t held_cycles_ = 0;
  uint64_t faults_ = 0;
};

}  // namespace cubed::balancer
