#include "raw_samples.hpp"

#include <fmt/format.h>

#include <fstream>
#include <memory>
#include <stdexcept>

#include "logfmt/raw_log.hpp"
#include "pipeline/estimator_input.hpp"
#include "recording_input.hpp"

namespace cubed::cubecal {

std::vector<estimator::Input> read_raw_samples(const std::string& path) {
  const std::unique_ptr<std::istream> in = mcap::open_recording(path);  // CSV, or MCAP as its CSV rows
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the raw log for reading", path));
  logfmt::RawLogReader reader(*in, path);
  std::vector<estimator::Input> samples;
  logfmt::RawRow row;
  while (reader.next(row)) {
    pipeline::RawRegisters raw{};
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        raw[s][a] = row.accel[s][a];
        raw[s][3 + a] = row.gyro[s][a];
      }
    }
    pipeline::RawFreshness fresh;
    if (row.has_fresh) {
      for (std::size_t s = 0; s < 2; ++s) {
        fresh.accel_fresh[s] = row.fresh[s][0];
        fresh.gyro_fresh[s] = row.fresh[s][1];
      }
    }
    samples.push_back(pipeline::estimator_input(pipeline::burst_from_raw(raw, fresh), row.t_ns));
  }
  if (samples.empty()) throw std::runtime_error(fmt::format("{}: the raw log holds no sample", path));
  return samples;
}

}  // namespace cubed::cubecal
