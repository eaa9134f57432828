#pragma once
// --watch: a full-screen view redrawn at 10 Hz (like `watch`/`top`, and LinuxCNC's halmeter):
// the latest sample, status letters, rate, latency summaries, every counter, the controller,
// every channel (channel_table.hpp) and a sparkline of phi over the last seconds drawn from the ring. Ends on Ctrl-C or SIGTERM
// and always restores the terminal (terminal.hpp).
#include <cstdint>
#include <string>

#include <cubed/shm/reader.hpp>

namespace cubed::cubestat {

struct WatchOptions {
  int64_t window_ns = 1'000'000'000;      // rate statistics window
  int64_t sparkline_ns = 10'000'000'000;  // how far back the phi sparkline reaches
  int64_t refresh_ns = 100'000'000;       // 10 Hz
  bool wide = false;                      // every column (p999, theta beside phi); else 80 columns
  std::string writer_user = "cubed";      // cubestat --writer: also trusted as the motor report's writer
};

// Follows a restarted writer (follow_restart). Returns the exit status: the worst verdict seen while it ran (0 only if always healthy).
[[nodiscard]] int run_watch(shm::SegmentReader& reader, const WatchOptions& opt);

}  // namespace cubed::cubestat
