#include "sim/state_history.hpp"

#include <algorithm>

namespace cubed::sim {

StateHistory::StateHistory(std::size_t capacity, int64_t step_ns) : ring_(std::max<std::size_t>(capacity, 2)), step_ns_(step_ns) {}

void StateHistory::push(const StateSample& s) noexcept {
  ring_[head_] = s;
  head_ = (head_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
}

const StateSample& StateHistory::get(std::size_t age_from_oldest) const noexcept {
  const std::size_t oldest = (head_ + ring_.size() - size_) % ring_.size();
  return ring_[(oldest + age_from_oldest) % ring_.size()];
}

int64_t StateHistory::oldest_ns() const noexcept { return size_ == 0 ? 0 : get(0).t_ns; }
int64_t StateHistory::newest_ns() const noexcept { return size_ == 0 ? 0 : get(size_ - 1).t_ns; }

StateSample StateHistory::at(int64_t t_ns) const noexcept {
  if (size_ == 0) {
    StateSample none;
    none.t_ns = t_ns;
    return none;
  }
  if (t_ns <= oldest_ns()) {
    return get(0);
  }
  if (t_ns >= newest_ns()) {
    return get(size_ - 1);
  }
  const std::size_t i = static_cast<std::size_t>((t_ns - oldest_ns()) / step_ns_);
  const StateSample& a = get(i);
  const StateSample& b = get(i + 1);
  const double h = static_cast<double>(b.t_ns - a.t_ns) * 1e-9;
  const double u = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  // Cubic Hermite basis on [0, 1].
  const double u2 = u * u;
  const double u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1;
  const double h10 = u3 - 2 * u2 + u;
  const double h01 = -2 * u3 + 3 * u2;
  const double h11 = u3 - u2;
  StateSample s;
  s.t_ns = t_ns;
  s.phi = h00 * a.phi + h10 * h * a.phi_dot + h01 * b.phi + h11 * h * b.phi_dot;
  s.phi_dot = h00 * a.phi_dot + h10 * h * a.phi_ddot + h01 * b.phi_dot + h11 * h * b.phi_ddot;
  s.phi_ddot = a.phi_ddot + u * (b.phi_ddot - a.phi_ddot);
  s.wheel_speed = a.wheel_speed + u * (b.wheel_speed - a.wheel_speed);
  return s;
}

}  // namespace cubed::sim
