// The identification experiment of docs/calibration.md §2 ("The experiment that makes the
// parameters identifiable"), run by the balancer itself while it balances, so that `cubeid fit`
// can separate J·φ̈ = m l·g·sin φ − C_b·φ̇ − T_M + C_w·ψ̇ into its terms:
//
//   settle ──settle_s──▶ steps ──steps_s──▶ settle ──settle_s, then |φ|, |φ̇| small──▶ fall
//     ▲                  (LQR + ±step_nm)            (plain LQR; waits here          (motor on,
//     └───────────────────────────── |φ| ≥ fall_deg or fall_max_s (the LQR catches) ◀── T_M = 0)
//
// Steps identify c = 1/J (and the wheel speed they move, C_w); falls with T_M exactly 0 identify
// a = m l·g/J and C_b. The step signs are a deterministic pseudo-random sequence balanced in
// pairs (+− or −+), so the steps' mean torque is 0 over every pair and the wheel does not wind
// up one way. After duration_s (0 = never) the phase is `ended` and the balancer just balances.
//
// Pure logic, consulted by the mode machine only in balance, after every safety check: it
// never turns one off, and a fault or a stop ends it (end()). No clock, no I/O, no allocation.
#pragma once

#include <cstdint>

#include "balancer_config.hpp"

namespace cubed::balancer {

enum class ExcitationPhase : uint32_t { off = 0, settle = 1, steps = 2, fall = 3, ended = 4 };
const char* to_string(ExcitationPhase p) noexcept;

// Why the experiment ended (for the log).
enum class ExcitationEnd : uint32_t { none = 0, duration = 1, fault = 2, stopped = 3 };

struct ExcitationCommand {
  bool zero_torque = false;  // fall: motor enabled, T_M exactly 0 (not the LQR's)
  double add_nm = 0.0;       // steps: added to the LQR torque (then saturated)
};

class Excitation {
 public:
  explicit Excitation(const Identify& config) noexcept;

  // Asks for the experiment; it begins at the next balance cycle (after a jump-up, say).
  void arm() noexcept;
  // A fault or a stop ends a running experiment. One armed but not begun yet survives a fault
  // (a refused start or a failed jump-up: it begins at the next balance), not a stop.
  void end(ExcitationEnd why) noexcept;

  // One balance cycle at now_ns with the state it acts on. Returns what to do to the LQR's torque.
  ExcitationCommand step(int64_t now_ns, double phi, double phi_dot) noexcept;

  // Sign of step number `index` (0, 1, ...) of the whole experiment: ±1, balanced in pairs.
  [[nodiscard]] static double step_sign(uint64_t index) noexcept;

  [[nodiscard]] ExcitationPhase phase() const noexcept { return phase_; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] ExcitationEnd ended_by() const noexcept { return ended_by_; }
  [[nodiscard]] uint64_t steps() const noexcept { return steps_; }          // steps begun
  [[nodiscard]] uint64_t falls() const noexcept { return falls_; }          // falls begun
  [[nodiscard]] uint64_t falls_timed_out() const noexcept { return falls_timed_out_; }  // ended by fall_max_s
  [[nodiscard]] int64_t started_ns() const noexcept { return started_ns_; }
  [[nodiscard]] int64_t phase_since_ns() const noexcept { return since_ns_; }

 private:
  void enter(ExcitationPhase p, int64_t now_ns) noexcept;

  // Configuration in the units the cycle compares against.
  double step_nm_;
  int64_t step_interval_ns_, steps_ns_, settle_ns_, fall_max_ns_, duration_ns_;
  double fall_rad_, start_phi_rad_, start_phi_dot_rad_s_;

  ExcitationPhase phase_ = ExcitationPhase::off;
  ExcitationPhase after_settle_ = ExcitationPhase::steps;
  ExcitationEnd ended_by_ = ExcitationEnd::none;
  bool armed_ = false;
  int64_t started_ns_ = 0, since_ns_ = 0;
  uint64_t steps_ = 0, burst_first_step_ = 0, falls_ = 0, falls_timed_out_ = 0;
};

}  // namespace cubed::balancer
