// A small deterministic SampleSource for the driver and fake-bus tests: each die converts at
// t = phase + k / odr on its own clock, and its values are what the test set.
#pragma once

#include <array>
#include <cstdint>

#include "sim/sample_source.hpp"

namespace cubed::lsm9ds0::test {

class TestSource final : public SampleSource {
 public:
  struct DieState {
    int64_t phase_ns = 0;            // this die's clock offset
    std::array<int16_t, 3> xyz{};    // the value of every conversion
    double last_odr_hz = -1;         // what the chip model last asked with
    uint64_t calls = 0;
  };

  DieReading latest(unsigned sensor, Die die, int64_t now_ns, double odr_hz) noexcept override {
    DieState& d = state(sensor, die);
    d.last_odr_hz = odr_hz;
    ++d.calls;
    DieReading r;
    if (odr_hz > 0 && now_ns >= d.phase_ns) {
      // Exact integer arithmetic for the rates in use: index = floor((t − phase)·odr).
      const long double t_s = static_cast<long double>(now_ns - d.phase_ns) * 1e-9L;
      r.sample_index = static_cast<uint64_t>(t_s * static_cast<long double>(odr_hz) + 1e-9L);
    }
    for (int k = 0; k < 3; ++k) r.xyz[k] = d.xyz[static_cast<std::size_t>(k)];
    return r;
  }

  DieState& state(unsigned sensor, Die die) noexcept { return dies_[sensor * 2 + static_cast<unsigned>(die)]; }

 private:
  std::array<DieState, 4> dies_{};
};

}  // namespace cubed::lsm9ds0::test
