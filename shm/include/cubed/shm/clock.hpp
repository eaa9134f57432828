#pragma once
// The one clock of the system: CLOCK_MONOTONIC in int64_t nanoseconds (the GPIO edge
// timestamps are CLOCK_MONOTONIC too, the uAPI default since Linux 5.7). clock_gettime on this
// clock is served by the vDSO on x86-64 and arm64, so it is no syscall on the read path.
#include <cstdint>
#include <ctime>

namespace cubed::shm {

inline constexpr int64_t kNsPerSecond = 1'000'000'000;

[[nodiscard]] inline int64_t monotonic_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  // 64-bit arithmetic throughout: a 32-bit product wraps after 4.3 s (cactusdynamics/cactus-rt#148).
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + static_cast<int64_t>(ts.tv_nsec);
}

}  // namespace cubed::shm
