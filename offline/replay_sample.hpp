// One raw sample → the estimate and the status the service would publish for it. The replay
// tools call this per row of a raw log; it is pipeline::burst_from_raw (the driver's decode) →
// pipeline::estimator_input (the loop's glue) → Estimator::update(input, drive) →
// pipeline::state_status,
// i.e. exactly the service loop's path from register values to the published State.
#pragma once

#include <cstdint>

#include "estimator/estimator.hpp"
#include "logfmt/raw_log.hpp"
#include "pipeline/drive_input.hpp"
#include "pipeline/estimator_input.hpp"

namespace cubed::replay {

struct ReplayedSample {
  estimator::Output estimate;  // phi, phi_dot, phi_ddot, theta and diagnostics
  uint32_t status = 0;         // shm::StatusBit bits, as pipeline::state_status gives them
};

// Real-time safe like the loop's own call: no allocation, no exception, no system call.
// raw: [sensor][ax ay az gx gy gz] register values; flags: per-die ZYXDA / ZYXOR of the log;
// edge_time_ns: the data-ready edge (CLOCK_MONOTONIC); drive: the motor driver's values for this
// edge (replay/drive_input.hpp; only Mode::model reads them, baseline and fused ignore them; they set
// the status bits kDriveFresh and kBrakeHolding as in the loop). A
// replayed log has no edge or deadline misses to report (the raw log does not record them), so
// those status bits stay clear.
// A raw-log row's register values and fresh flags as replay_sample takes them (every die fresh
// when the row carries no fresh flags: logfmt/raw_log.hpp).
void registers_from_row(const logfmt::RawRow& row, pipeline::RawRegisters& registers,
                        pipeline::RawFreshness& flags) noexcept;

[[nodiscard]] ReplayedSample replay_sample(estimator::Estimator& estimator, const pipeline::RawRegisters& raw,
                                           const pipeline::RawFreshness& flags, int64_t edge_time_ns,
                                           const pipeline::Drive& drive) noexcept;

}  // namespace cubed::replay
