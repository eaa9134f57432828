#include "safety.hpp"

#include <cmath>
#include <numbers>

namespace cubed::balancer {

const char* to_string(FaultReason r) noexcept {
  switch (r) {
    case FaultReason::none: return "none";
    case FaultReason::stale_state: return "stale state (cubed alive, no sample within 2 + max_late_periods)";
    case FaultReason::invalid_state: return "invalid state (kValid clear)";
    case FaultReason::implausible_state: return "implausible state";
    case FaultReason::tilt_limit: return "tilt limit";
    case FaultReason::wheel_speed_limit: return "wheel speed limit";
    case FaultReason::wheel_report_stale: return "wheel speed report absent or stale";
    case FaultReason::actuator_error: return "actuator error";
    case FaultReason::start_refused: return "start refused (neither lying on a face nor upright)";
    case FaultReason::jump_failed: return "jump-up failed (no catch before the brake timeout)";
    case FaultReason::stopped: return "stopped";
    case FaultReason::writer_lost: return "writer lost (cubed stopped, exited or was killed)";
  }
  return "unknown";
}

FaultReason check_state(const shm::State& s, int64_t now_ns, int64_t period_ns, const Limits& limits) noexcept {
  // Seqlock gives 0 before the first sample; a sample older than 2 periods is a dead writer.
  if (s.sample_seq == 0 || now_ns - s.publish_time_ns > 2 * period_ns) return FaultReason::stale_state;
  if ((s.status & shm::kValid) == 0) return FaultReason::invalid_state;
  if ((s.status & shm::kImplausible) != 0 || !std::isfinite(s.phi) || !std::isfinite(s.phi_dot) ||
      std::abs(s.phi) > std::numbers::pi / 2 || std::abs(s.phi_dot) > limits.max_phi_dot_rad_s)
    return FaultReason::implausible_state;
  return FaultReason::none;
}

FaultReason check_wheel(const WheelReading& w, int64_t now_ns, int64_t period_ns, const Limits& limits,
                        int64_t max_age_periods) noexcept {
  if (!w.ok || now_ns - w.time_ns > max_age_periods * period_ns || !std::isfinite(w.speed_rad_s))
    return FaultReason::wheel_report_stale;
  if (std::abs(w.speed_rad_s) > limits.max_wheel_speed_rad_s) return FaultReason::wheel_speed_limit;
  return FaultReason::none;
}

}  // namespace cubed::balancer
