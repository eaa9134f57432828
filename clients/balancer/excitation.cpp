#include "excitation.hpp"

#include <cmath>
#include <numbers>

namespace cubed::balancer {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

int64_t to_ns(double s) noexcept { return std::llround(s * 1e9); }

// splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA
// 2014): a stateless hash of the pair index, so every run draws the same sign sequence.
uint64_t mix(uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

const char* to_string(ExcitationPhase p) noexcept {
  switch (p) {
    case ExcitationPhase::off: return "off";
    case ExcitationPhase::settle: return "settle";
    case ExcitationPhase::steps: return "steps";
    case ExcitationPhase::fall: return "fall";
    case ExcitationPhase::ended: return "ended";
  }
  return "unknown";
}

Excitation::Excitation(const Identify& c) noexcept
    : step_nm_(c.step_nm),
      step_interval_ns_(to_ns(c.step_interval_s)),
      steps_ns_(to_ns(c.steps_s)),
      settle_ns_(to_ns(c.settle_s)),
      fall_max_ns_(to_ns(c.fall_max_s)),
      duration_ns_(to_ns(c.duration_s)),
      fall_rad_(c.fall_deg * kDegToRad),
      start_phi_rad_(c.fall_start_phi_deg * kDegToRad),
      start_phi_dot_rad_s_(c.fall_start_phi_dot_rad_s) {
  if (step_interval_ns_ <= 0) step_interval_ns_ = 1;  // the loader keeps it ≥ 10 ms; never divide by 0
}

double Excitation::step_sign(uint64_t index) noexcept {
  const uint64_t first_is_minus = mix(index / 2) & 1U;
  return (index & 1U) == first_is_minus ? 1.0 : -1.0;
}

void Excitation::arm() noexcept {
  if (phase_ == ExcitationPhase::off || phase_ == ExcitationPhase::ended) {
    armed_ = true;
    ended_by_ = ExcitationEnd::none;
  }
}

void Excitation::end(ExcitationEnd why) noexcept {
  if (why != ExcitationEnd::fault) armed_ = false;
  if (phase_ == ExcitationPhase::off || phase_ == ExcitationPhase::ended) return;
  phase_ = ExcitationPhase::ended;
  ended_by_ = why;
}

void Excitation::enter(ExcitationPhase p, int64_t now_ns) noexcept {
  phase_ = p;
  since_ns_ = now_ns;
}

ExcitationCommand Excitation::step(int64_t now_ns, double phi, double phi_dot) noexcept {
  if (phase_ == ExcitationPhase::off || phase_ == ExcitationPhase::ended) {
    if (!armed_) return {};
    // Begins with plain balancing: after a jump-up the catch has to settle first.
    armed_ = false;
    started_ns_ = now_ns;
    steps_ = burst_first_step_ = falls_ = falls_timed_out_ = 0;
    after_settle_ = ExcitationPhase::steps;
    enter(ExcitationPhase::settle, now_ns);
  }
  if (duration_ns_ > 0 && now_ns - started_ns_ >= duration_ns_) {
    end(ExcitationEnd::duration);
    return {};  // mid-fall too: the LQR catches it from this cycle on
  }
  const int64_t in_phase_ns = now_ns - since_ns_;
  switch (phase_) {
    case ExcitationPhase::settle:
      if (in_phase_ns < settle_ns_) return {};
      if (after_settle_ == ExcitationPhase::steps) {
        enter(ExcitationPhase::steps, now_ns);
        return step(now_ns, phi, phi_dot);  // the first step from this very cycle
      }
      // A fall only from near upright and slow: from anywhere else it would reach fall_deg
      // fast and hard, and the catch could exceed what the motor can do.
      if (std::abs(phi) < start_phi_rad_ && std::abs(phi_dot) < start_phi_dot_rad_s_) {
        ++falls_;
        enter(ExcitationPhase::fall, now_ns);
        return {true, 0.0};
      }
      return {};
    case ExcitationPhase::steps: {
      if (in_phase_ns >= steps_ns_) {
        burst_first_step_ = steps_;
        after_settle_ = ExcitationPhase::fall;
        enter(ExcitationPhase::settle, now_ns);
        return {};
      }
      const uint64_t index = burst_first_step_ + static_cast<uint64_t>(in_phase_ns / step_interval_ns_);
      if (index + 1 > steps_) steps_ = index + 1;
      return {false, step_sign(index) * step_nm_};
    }
    case ExcitationPhase::fall:
      if (std::abs(phi) >= fall_rad_ || in_phase_ns >= fall_max_ns_) {
        if (std::abs(phi) < fall_rad_) ++falls_timed_out_;
        after_settle_ = ExcitationPhase::steps;
        enter(ExcitationPhase::settle, now_ns);
        return {};  // the LQR catches it from this cycle on
      }
      return {true, 0.0};
    default:
      return {};
  }
}

}  // namespace cubed::balancer
