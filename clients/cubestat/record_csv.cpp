#include "record_csv.hpp"

#include <cstdlib>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "logfmt/csv_row.hpp"
#include "logfmt/drive_columns.hpp"

namespace cubed::cubestat {

RecordCsvWriter::RecordCsvWriter(std::ostream& out) : out_(out) {
  scratch_.str({});  // the raw writer's own header went there; the recording's goes to out
  std::vector<std::string_view> columns(logfmt::kRawColumns.begin(), logfmt::kRawColumns.end());
  columns.insert(columns.end(), kRecordExtraColumns.begin(), kRecordExtraColumns.end());
  columns.insert(columns.end(), logfmt::kDriveColumns.begin(), logfmt::kDriveColumns.end());
  columns.emplace_back(kRecordSecondsColumn);
  logfmt::write_header(out_, columns);
}

void RecordCsvWriter::write(const shm::RingSample& s) {
  logfmt::RawRow row;
  row.t_ns = s.state.edge_time_ns;
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      row.accel[k][a] = s.raw[k][a];  // RingSample::raw axes: ax ay az gx gy gz
      row.gyro[k][a] = s.raw[k][3 + a];
    }
  scratch_.str({});
  raw_writer_.write(row);
  std::string line = scratch_.str();
  if (!line.empty() && line.back() == '\n') line.pop_back();
  // {} is fmt's shortest representation that reads back to the same double.
  const shm::State& st = s.state;
  fmt::format_to(std::back_inserter(line), ",{},{},{},{},{},{}", st.phi, st.phi_dot, st.phi_ddot, st.theta, st.status,
                 st.sample_seq);
  line += logfmt::format_drive({st.wheel_speed_rad_s, st.motor_torque_nm, (st.status & shm::kBrakeHolding) != 0,
                                (st.status & shm::kDriveFresh) != 0});
  const int64_t whole = st.edge_time_ns / shm::kNsPerSecond, frac = st.edge_time_ns % shm::kNsPerSecond;
  fmt::format_to(std::back_inserter(line), ",{}{}.{:09d}", st.edge_time_ns < 0 ? "-" : "", std::abs(whole),
                 std::abs(frac));
  line.push_back('\n');
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
}

}  // namespace cubed::cubestat
