#include "sim/raw_sampler.hpp"

namespace cubed::sim {

logfmt::RawRow RawSampler::sample(CubeSimulator& sim, int64_t edge_ns) noexcept {
  logfmt::RawRow row;
  row.t_ns = edge_ns;
  row.has_fresh = true;
  for (unsigned s = 0; s < 2; ++s) {
    const lsm9ds0::DieReading a = sim.latest(s, lsm9ds0::Die::accel, edge_ns, accel_odr_hz_);
    const lsm9ds0::DieReading g = sim.latest(s, lsm9ds0::Die::gyro, edge_ns, gyro_odr_hz_);
    for (unsigned i = 0; i < 3; ++i) {
      row.accel[s][i] = a.xyz[i];
      row.gyro[s][i] = g.xyz[i];
    }
    row.fresh[s] = {a.sample_index != last_index_[s][0], g.sample_index != last_index_[s][1]};
    last_index_[s] = {a.sample_index, g.sample_index};
  }
  return row;
}

}  // namespace cubed::sim
