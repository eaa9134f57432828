#include "offline/replay_sample.hpp"

#include "pipeline/state_status.hpp"

namespace cubed::replay {

void registers_from_row(const logfmt::RawRow& row, pipeline::RawRegisters& registers,
                        pipeline::RawFreshness& flags) noexcept {
  flags = pipeline::RawFreshness{};  // all fresh
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<std::size_t>(s);
    for (int a = 0; a < 3; ++a) {
      const auto au = static_cast<std::size_t>(a);
      registers[s][a] = row.accel[su][au];
      registers[s][3 + a] = row.gyro[su][au];
    }
    if (row.has_fresh) {
      flags.accel_fresh[s] = row.fresh[su][0];
      flags.gyro_fresh[s] = row.fresh[su][1];
    }
  }
}

ReplayedSample replay_sample(estimator::Estimator& estimator, const pipeline::RawRegisters& raw,
                             const pipeline::RawFreshness& flags, int64_t edge_time_ns,
                             const pipeline::Drive& drive) noexcept {
  const lsm9ds0::BurstResult burst = pipeline::burst_from_raw(raw, flags);
  ReplayedSample out;
  out.estimate = estimator.update(pipeline::estimator_input(burst, edge_time_ns), pipeline::drive_input(drive));
  out.status = pipeline::state_status(out.estimate, burst, pipeline::CycleFlags{}) | pipeline::drive_status(drive);
  return out;
}

}  // namespace cubed::replay
