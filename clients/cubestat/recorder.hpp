#pragma once
// --record FILE (CSV; FILE.mcap: mcap_recorder.hpp): every published sample, in order, exactly once, through the segment's ring
// cursor (RingCursor), written in the raw-log CSV format of service/logfmt (t_ns = edge
// time, the twelve raw register values) with the estimate as extra columns
// phi,phi_dot,phi_ddot,theta,status,seq and then the motor driver's report as the estimator
// took it, wheel_speed,motor_torque_nm,brake,drive_fresh (logfmt/drive_columns.hpp): a
// recording replays through cube-replay and identifies through cubeid fit as it is. The ring holds kRingCapacity samples (10.24 s at
// 200 Hz): a recorder that polls less often than that loses samples, and says exactly
// how many, per event and at the end.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <cubed/shm/reader.hpp>

#include "writer.hpp"

namespace cubed::cubestat {

struct RecordOptions {
  std::string path;
  std::optional<double> duration_s;  // stop after this long
  std::optional<uint64_t> samples;   // stop after this many recorded samples
  double poll_s = 0.2;               // sleep between drains of the ring
  bool mcap = false;                 // MCAP (mcap_recorder.hpp) instead of CSV
  mcap::Compression compression = mcap::Compression::zstd;
};

inline constexpr std::array<const char*, 6> kRecordExtraColumns = {"phi", "phi_dot", "phi_ddot", "theta", "status",
                                                                   "seq"};
// The last column: t_ns again, in seconds (exact, 9 decimals), for tools that take the time axis
// in seconds (PlotJuggler: pick t_s as the time column; it would read t_ns as seconds too).
inline constexpr const char* kRecordSecondsColumn = "t_s";

// Records until Ctrl-C / SIGTERM, the duration, the sample count, or the writer stopping.
// Returns the exit status: 0 nothing lost, 1 samples lost, 2 the file could not be written.
[[nodiscard]] int run_record(const shm::SegmentReader& reader, const RecordOptions& opt);

}  // namespace cubed::cubestat
