#pragma once
// --record FILE.mcap: every published sample, lossless through the ring as the CSV recording,
// on the topics and JSON Schemas cube-bridge serves (clients/topics): /cube/state (log time =
// the sample's edge time, sequence = its sample number), /cube/jitter, /cube/controller and
// /cube/status, read by the bridge's own SegmentSource, so a recording opens in Foxglove with
// the live layout. A Metadata record "cubed" says which segment, and the CLOCK_MONOTONIC ->
// Unix offset at the start (the log times are CLOCK_MONOTONIC).
#include <cubed/shm/reader.hpp>

#include "recorder.hpp"

namespace cubed::cubestat {

// Records until Ctrl-C / SIGTERM, the duration, the sample count, or the writer stopping.
// Returns the exit status: 0 nothing lost, 1 samples lost, 2 the file could not be written.
[[nodiscard]] int run_mcap_record(const shm::SegmentReader& reader, const RecordOptions& opt);

}  // namespace cubed::cubestat
