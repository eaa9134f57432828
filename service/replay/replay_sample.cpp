#include "replay/replay_sample.hpp"

#include "pipeline/state_status.hpp"

namespace cubed::replay {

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
