#pragma once
// The default mode (vmstat-like lines or --json objects every interval), --once, --channels
// and --hist.
#include <cubed/shm/reader.hpp>

#include "options.hpp"

namespace cubed::cubestat {

// Returns the exit status: the worst verdict over all lines (0 healthy, 1 otherwise).
// Follows a restarted writer (follow_restart), so a long-running monitor survives it.
[[nodiscard]] int run_table(shm::SegmentReader& reader, const Options& opt);
// --channels: the channel table every interval (--json: one object per interval), --once one
// table from two looks --poll seconds apart. Exit status: 0 if the state and every present
// channel's writer runs, 1 otherwise.
[[nodiscard]] int run_channels(shm::SegmentReader& reader, const Options& opt);
// --hist (text, or with --json one object with "histograms" added). Exit status as --once.
[[nodiscard]] int run_hist(const shm::SegmentReader& reader, const Options& opt);

}  // namespace cubed::cubestat
