#include "pipeline/state_status.hpp"

#include <cmath>

#include <cubed/shm/layout.hpp>

#include "lsm9ds0/config_table.hpp"

namespace cubed::pipeline {

uint32_t state_status(const estimator::Output& estimate, const lsm9ds0::BurstResult& burst,
                      CycleFlags flags) noexcept {
  namespace es = estimator::status;
  const uint32_t e = estimate.status;
  uint32_t s = 0;
  if (e & es::sensor1_ok) s |= shm::kSensor1Ok;
  if (e & es::sensor2_ok) s |= shm::kSensor2Ok;
  if (e & es::stale) s |= shm::kStale;
  if (e & es::saturated) s |= shm::kSaturated;
  if (e & es::implausible) s |= shm::kImplausible;
  if (e & es::warming_up) s |= shm::kWarmingUp;
  // Dies that convert faster than the loop reads overrun by design (lsm9ds0/config_table.hpp);
  // only a die that converts once per cycle loses a sample when it overruns.
  for (unsigned i = 0; i < 2; ++i) {
    const lsm9ds0::SensorSample& sensor = burst.sensor[i];
    if ((sensor.accel_overrun && !lsm9ds0::overrun_expected(i, lsm9ds0::Die::accel)) ||
        (sensor.gyro_overrun && !lsm9ds0::overrun_expected(i, lsm9ds0::Die::gyro)))
      s |= shm::kOverrun;
  }
  if (burst.error != 0) s |= shm::kBusError;
  if (burst.register_mismatch || burst.reconfigured) s |= shm::kReconfigured;
  if (flags.edge_missed) s |= shm::kEdgeMissed;
  if (flags.deadline_missed) s |= shm::kDeadlineMissed;

  const bool upstream_ok = burst.error == 0 && !burst.register_mismatch && burst.sensor[0].ok && burst.sensor[1].ok;
  // The last line of defence: whatever the estimator says, a non-finite value is never valid.
  const bool finite = std::isfinite(estimate.phi) && std::isfinite(estimate.phi_dot) &&
                      std::isfinite(estimate.phi_ddot) && std::isfinite(estimate.theta);
  if ((e & es::valid) && upstream_ok && finite) s |= shm::kValid;
  return s;
}

}  // namespace cubed::pipeline
