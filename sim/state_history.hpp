// The plant's recent states on its fixed integration grid, so a die's conversion instant
// (which never coincides with the grid, see die_clock.hpp) gets the state *at that instant*:
// cubic Hermite interpolation of φ (with φ̇ as slope) and of φ̇ (with φ̈), linear for φ̈ and
// the wheel speed. The ring is allocated once; push and at never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "logfmt/motion.hpp"

namespace cubed::sim {

using StateSample = logfmt::WheelMotion;

class StateHistory {
 public:
  // capacity: grid points kept (≥ 2); step_ns: the grid spacing.
  StateHistory(std::size_t capacity, int64_t step_ns);

  // Appends the next grid point (t_ns must be the previous one + step_ns).
  void push(const StateSample& s) noexcept;
  // State at t_ns, clamped to the oldest / newest point held.
  StateSample at(int64_t t_ns) const noexcept;

  bool empty() const noexcept { return size_ == 0; }
  int64_t oldest_ns() const noexcept;
  int64_t newest_ns() const noexcept;

 private:
  const StateSample& get(std::size_t age_from_oldest) const noexcept;

  std::vector<StateSample> ring_;
  int64_t step_ns_;
  std::size_t head_ = 0;  // next slot to write
  std::size_t size_ = 0;
};

}  // namespace cubed::sim
