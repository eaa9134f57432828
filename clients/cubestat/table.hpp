#pragma once
// The vmstat-style table of the default mode and of --once: a header line and one line per
// interval. Angles in degrees and rates in Hz / deg/s for the operator's eye; phi_ddot stays
// rad/s^2 (as the commissioning report gives it, docs/physics.md); latencies in microseconds from the Stats block's
// last-second summaries. `cubestat --help` documents every column.
#include <optional>
#include <string>

#include "rate_window.hpp"
#include "snapshot.hpp"

namespace cubed::cubestat {

// Default: 80 columns (seq, rate, phi, phi_dot, phi_ddot, the set status letters, state, the
// two p99 latencies). --wide: every column (theta, the full status letters and mask, the
// maxima, the deadline and bus counters).
struct TableOptions {
  bool wide = false;            // --wide
  bool window_columns = false;  // --window given: append the ring's period statistics
};

[[nodiscard]] std::string table_header(const TableOptions& opt);
// rate_hz: the rate of this line (nullopt: not known yet, printed "-").
[[nodiscard]] std::string table_row(const Snapshot& snap, std::optional<double> rate_hz, const RateStats& window,
                                    const TableOptions& opt);

}  // namespace cubed::cubestat
