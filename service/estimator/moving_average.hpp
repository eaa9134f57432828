// Mean of the last N values (the commissioning report smooths every angle with n = 5,
// docs/physics.md §7). Fixed storage: no allocation. Until N values have arrived it averages
// those it has.
#pragma once

#include <array>
#include <cstddef>

namespace cubed::estimator {

template <std::size_t N>
class MovingAverage {
 public:
  double push(double value) noexcept {
    sum_ += value - values_[next_];
    values_[next_] = value;
    next_ = (next_ + 1) % N;
    if (count_ < N) ++count_;
    // Re-sum from the stored values once a lap so rounding in the running sum cannot drift.
    if (next_ == 0) {
      sum_ = 0;
      for (double v : values_) sum_ += v;
    }
    return sum_ / static_cast<double>(count_);
  }
  void reset() noexcept { *this = MovingAverage{}; }
  bool full() const noexcept { return count_ == N; }

 private:
  std::array<double, N> values_{};
  double sum_ = 0;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

}  // namespace cubed::estimator
