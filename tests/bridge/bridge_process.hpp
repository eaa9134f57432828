#pragma once
// What the bridge's tests with real processes share: cube-bridge and cubed run as children
// (subprocess.hpp), waited for until they serve, stopped with SIGTERM; a millisecond clock.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "subprocess.hpp"

namespace cubed::bridge::test {

// CLOCK_MONOTONIC (steady_clock), ms.
[[nodiscard]] int64_t now_ms();

// Waits (10 s at most) until a started cube-bridge says it serves; its URL ("ws://ADDRESS:PORT"),
// or empty, with a test failure naming what it said, if it does not.
[[nodiscard]] std::string wait_until_serving(cubestat::test::Child& bridge);

// Waits (10 s at most) until cubestat --once --json on segment `name` shows a sample from
// cubed's process `pid`; false if it does not.
[[nodiscard]] bool wait_until_publishing(const std::string& name, pid_t pid);

// SIGTERM, then the child's end (killed after timeout_ms).
cubestat::test::Output stop(cubestat::test::Child& child, int timeout_ms);

// Stops cube-bridge (SIGTERM), expects it to exit 0 and prints its log: the last `log_tail`
// bytes of it, all by default.
void stop_bridge(cubestat::test::Child& bridge, std::size_t log_tail = std::string::npos);

}  // namespace cubed::bridge::test
