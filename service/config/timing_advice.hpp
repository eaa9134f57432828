// What the configuration's timing asks of the bus: the burst a steady-state cycle needs at the
// configured SCL rate (lsm9ds0.bus_clock_hz) under the plan the adapter will get, and whether a
// fixed [service] deadline_ms leaves room for it. cubed --check-config prints the advice, and
// cubed logs it at start-up (docs/timing.md "The bus plan").
#pragma once

#include <cstdint>
#include <string>

#include "config/config.hpp"

namespace cubed::config {

// The bus plan's estimate of one I2C_RDWR's cost beyond its wire time on a Pi 4 (the syscall,
// the controller's set-up, the completion interrupt's wake-up); cubed measures the real one.
inline constexpr int64_t kEstimatedTransferOverheadNs = 50'000;

struct BurstNeed {
  uint32_t transfers = 0;   // per steady-state cycle: 4 (per_transaction, every Pi; "auto" on
                            // the real bus is assumed to end there) or 1 (combined)
  int64_t wire_ns = 0;      // the cycle's bits at the configured SCL rate
  int64_t overhead_ns = 0;  // transfers × the per-transfer cost (the fake's, or the estimate)
  int64_t total_ns() const noexcept { return wire_ns + overhead_ns; }
};

BurstNeed burst_need(const Config& config);

// Empty, or the operator's warning that a fixed deadline is below what the burst needs.
std::string deadline_advice(const Config& config);

}  // namespace cubed::config
