#include "id_log.hpp"

#include <fmt/format.h>

#include <cubed/shm/layout.hpp>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "logfmt/drive_columns.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "recording_input.hpp"

namespace cubed::cubeid {
namespace {

[[noreturn]] void no_drive(const std::string& path) {
  throw std::runtime_error(fmt::format(
      "{}: no drive columns (wheel_speed, motor_torque_nm): record with `cubestat --record` while the motor "
      "driver reports (status letter M), or use cube-sim's --truth log",
      path));
}

// cubestat --record: raw registers, then the estimate and the drive as extra columns.
std::vector<IdSample> read_recording(std::istream& in, const std::string& path) {
  logfmt::RawLogReader reader(in, path);
  for (const char* column : {"phi", "phi_dot", "phi_ddot", "status"})
    if (!reader.has_column(column))
      throw std::runtime_error(fmt::format("{}: a raw log without the estimate column '{}': cubeid needs "
                                           "`cubestat --record`'s recording, not a raw log",
                                           path, column));
  std::vector<IdSample> samples;
  logfmt::RawRow row;
  while (reader.next(row)) {
    if (!row.drive) no_drive(path);
    const auto status = static_cast<uint32_t>(reader.extra("status"));
    IdSample s{row.t_ns, reader.extra("phi"), reader.extra("phi_dot"), reader.extra("phi_ddot"),
               row.drive->wheel_speed_rad_s, row.drive->motor_torque_nm, row.drive->brake, true};
    s.usable = (status & shm::kValid) != 0 && row.drive->fresh;
    samples.push_back(s);
  }
  return samples;
}

std::vector<IdSample> read_state_log(std::istream& in, const std::string& path) {
  logfmt::StateLogReader reader(in, path);
  std::vector<IdSample> samples;
  logfmt::StateRow row;
  while (reader.next(row)) {
    const std::optional<logfmt::DriveRow> d = reader.drive();
    if (!d) no_drive(path);
    samples.push_back({{row, d->wheel_speed_rad_s}, d->motor_torque_nm, d->brake, d->fresh});
  }
  return samples;
}

}  // namespace

std::vector<IdSample> read_id_log(const std::string& path) {
  const std::unique_ptr<std::istream> in = mcap::open_recording(path);  // CSV, or MCAP as its CSV rows
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the log for reading", path));
  // The header says which of the two formats it is.
  std::string header;
  std::getline(*in, header);
  in->seekg(0);
  const bool recording = header.rfind("t_ns,s1_ax,", 0) == 0;
  std::vector<IdSample> samples = recording ? read_recording(*in, path) : read_state_log(*in, path);
  if (samples.empty()) throw std::runtime_error(fmt::format("{}: the log holds no row", path));
  return samples;
}

}  // namespace cubed::cubeid
