#pragma once
// --record FILE: every published sample, in order, exactly once, through the segment's ring
// cursor (RingCursor), in the CSV recording format (record_csv.hpp), or for FILE.mcap in MCAP
// (mcap_recorder.hpp). The ring holds kRingCapacity samples (10.24 s at 200 Hz): a recorder
// that polls less often than that loses samples, and says exactly how many, per event and at
// the end.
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
  std::string writer_user = shm::kServiceUser;  // --writer: whose segment the MCAP reader trusts
  mcap::Compression compression = mcap::Compression::zstd;
};

// Records until Ctrl-C / SIGTERM, the duration, the sample count, or the writer stopping.
// Returns the exit status: 0 nothing lost, 1 samples lost, 2 the file could not be written.
[[nodiscard]] int run_record(const shm::SegmentReader& reader, const RecordOptions& opt);

}  // namespace cubed::cubestat
