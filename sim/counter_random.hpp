// Counter-based random numbers: the value for (seed, stream, index) is a pure function, so a
// die's noise at conversion k is the same however often or in which order the simulator is
// asked (determinism without sequential RNG state), and drawing one allocates nothing.
// splitmix64 finaliser: Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014 (constants from there).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace cubed::sim {

constexpr uint64_t mix64(uint64_t z) noexcept {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

constexpr uint64_t hash_key(uint64_t seed, uint64_t stream, uint64_t index) noexcept {
  return mix64(mix64(mix64(seed) ^ stream) ^ index);
}

// Uniform in [0, 1), 53 bits.
constexpr double uniform01(uint64_t seed, uint64_t stream, uint64_t index) noexcept {
  return static_cast<double>(hash_key(seed, stream, index) >> 11) * 0x1.0p-53;
}

// Standard normal by Box–Muller from two independent uniforms.
inline double standard_normal(uint64_t seed, uint64_t stream, uint64_t index) noexcept {
  const double u1 = 1.0 - uniform01(seed, stream, 2 * index);  // (0, 1]: log is finite
  const double u2 = uniform01(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace cubed::sim
