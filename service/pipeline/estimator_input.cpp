#include "pipeline/estimator_input.hpp"

#include <array>

#include "lsm9ds0/config_table.hpp"
#include "lsm9ds0/decode.hpp"

namespace cubed::pipeline {

estimator::Input estimator_input(const lsm9ds0::BurstResult& burst, int64_t edge_time_ns) noexcept {
  estimator::Input in;
  in.edge_time_ns = edge_time_ns;
  for (int s = 0; s < 2; ++s) {
    const lsm9ds0::SensorSample& from = burst.sensor[s];
    estimator::SensorInput& to = in.sensor[static_cast<std::size_t>(s)];
    for (int a = 0; a < 3; ++a) {
      to.accel_mps2[static_cast<std::size_t>(a)] = from.accel_mps2[a];
      to.gyro_rad_s[static_cast<std::size_t>(a)] = from.gyro_rad_s[a];
    }
    to.accel_fresh = from.accel_fresh;
    to.gyro_fresh = from.gyro_fresh;
    to.saturated = from.saturated;
    to.accel_saturated = from.accel_saturated;
    to.gyro_saturated = from.gyro_saturated;
    to.ok = from.ok && burst.error == 0;
    const lsm9ds0::SampleTiming accel = lsm9ds0::sample_timing(static_cast<unsigned>(s), lsm9ds0::Die::accel);
    const lsm9ds0::SampleTiming gyro = lsm9ds0::sample_timing(static_cast<unsigned>(s), lsm9ds0::Die::gyro);
    to.accel_age_s = accel.age_s;
    to.accel_age_spread_s = accel.spread_s;
    to.gyro_age_s = gyro.age_s;
    to.gyro_age_spread_s = gyro.spread_s;
  }
  return in;
}

void raw_registers(const lsm9ds0::BurstResult& burst, RawRegisters& out) noexcept {
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 3; ++a) {
      out[s][a] = burst.sensor[s].raw_accel[a];
      out[s][3 + a] = burst.sensor[s].raw_gyro[a];
    }
  }
}

lsm9ds0::BurstResult burst_from_raw(const RawRegisters& raw, const RawFreshness& fresh) noexcept {
  lsm9ds0::BurstResult burst;
  for (int s = 0; s < 2; ++s) {
    lsm9ds0::SensorSample& to = burst.sensor[s];
    std::array<int16_t, 3> accel{}, gyro{};
    for (int a = 0; a < 3; ++a) {
      to.raw_accel[a] = accel[static_cast<std::size_t>(a)] = raw[s][a];
      to.raw_gyro[a] = gyro[static_cast<std::size_t>(a)] = raw[s][3 + a];
      to.accel_mps2[a] = lsm9ds0::accel_mps2_from_raw(raw[s][a]);
      to.gyro_rad_s[a] = lsm9ds0::gyro_rad_s_from_raw(raw[s][3 + a]);
    }
    // The driver's rule (lsm9ds0/decode.hpp): saturated if any axis of either die is at the limit.
    to.accel_saturated = lsm9ds0::is_saturated(accel);
    to.gyro_saturated = lsm9ds0::is_saturated(gyro);
    to.saturated = to.accel_saturated || to.gyro_saturated;
    to.accel_fresh = fresh.accel_fresh[s];
    to.gyro_fresh = fresh.gyro_fresh[s];
    to.accel_overrun = fresh.accel_overrun[s];
    to.gyro_overrun = fresh.gyro_overrun[s];
    to.ok = true;
  }
  return burst;
}

}  // namespace cubed::pipeline
