#include "sim/raw_sampler.hpp"

#include "lsm9ds0/config_table.hpp"

namespace cubed::sim {

RawSampler RawSampler::as_configured(int64_t period_ns) noexcept {
  using lsm9ds0::configured_odr_hz;
  using lsm9ds0::Die;
  const double accel1_hz = 1e9 / static_cast<double>(period_ns);
  const double ratio = configured_odr_hz(1, Die::accel) / configured_odr_hz(0, Die::accel);
  return RawSampler({accel1_hz, ratio * accel1_hz}, configured_odr_hz(0, Die::gyro));
}

logfmt::RawRow RawSampler::sample(CubeSimulator& sim, int64_t edge_ns) noexcept {
  logfmt::RawRow row;
  row.t_ns = edge_ns;
  row.has_fresh = true;
  for (unsigned s = 0; s < 2; ++s) {
    const lsm9ds0::DieReading a = sim.latest(s, lsm9ds0::Die::accel, edge_ns, accel_odr_hz_[s]);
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
