#pragma once
// The CSV recording format of cubestat --record, one row per ring sample: logfmt's raw-log
// columns (t_ns = edge time, the twelve raw register values), the estimate
// phi,phi_dot,phi_ddot,theta,status,seq, the motor driver's report as the estimator took it
// (logfmt/drive_columns.hpp) and t_s, the edge time in seconds. What cube-replay, cubecal and
// cubeid read; an MCAP recording is read by turning it back into exactly these rows
// (clients/mcap/recording_input.hpp).
#include <array>
#include <ostream>
#include <sstream>

#include <cubed/shm/layout.hpp>

#include "logfmt/raw_log.hpp"

namespace cubed::cubestat {

inline constexpr std::array<const char*, 6> kRecordExtraColumns = {"phi", "phi_dot", "phi_ddot", "theta", "status",
                                                                   "seq"};
// The last column: t_ns again, in seconds (exact, 9 decimals), for tools that take the time axis
// in seconds (PlotJuggler: pick t_s as the time column; it would read t_ns as seconds too).
inline constexpr const char* kRecordSecondsColumn = "t_s";

class RecordCsvWriter {
 public:
  explicit RecordCsvWriter(std::ostream& out);  // writes the header at once
  void write(const shm::RingSample& s);

 private:
  std::ostream& out_;
  // The raw columns come from logfmt's own RawLogWriter (into a scratch line), so the format
  // exists once; the other columns are appended to each line.
  std::ostringstream scratch_;
  logfmt::RawLogWriter raw_writer_{scratch_, /*with_fresh_flags=*/false};
};

}  // namespace cubed::cubestat
