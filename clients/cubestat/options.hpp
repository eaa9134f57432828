#pragma once
// cubestat's command line (CLI11) and its manual: `cubestat --help` is the man page.
#include <cstdint>
#include <optional>
#include <string>

namespace cubed::cubestat {

struct Options {
  std::string shm;                  // segment name
  bool shm_given = false;           // --shm on the command line (else from the configuration)
  std::optional<std::string> config;  // --config FILE: the service configuration naming it
  std::string writer;               // the writer's user (name or uid) the segment must be owned by
  double interval_s = 1.0;          // [interval]
  std::optional<uint64_t> count;    // [count]; none = until Ctrl-C
  bool once = false;
  bool json = false;
  bool hist = false;
  bool watch = false;
  bool channels = false;            // every channel's writer, rate and age (like uorb top)
  bool wide = false;                // every column of the table, not just the 80 that fit
  std::optional<std::string> record;
  bool record_mcap = false;         // --format mcap, or FILE ends in .mcap: MCAP, else CSV
  std::string compression = "zstd";  // --compression none|zstd|lz4 (MCAP chunks)
  std::optional<double> duration_s;
  std::optional<uint64_t> samples;
  double poll_s = 0.2;
  double window_s = 1.0;
  bool window_given = false;
};

// Parses argv. Returns the options, or sets `exit_status` (0 after --help, 2 on a usage
// error, with the message already printed) and returns nullopt.
[[nodiscard]] std::optional<Options> parse_options(int argc, char** argv, int& exit_status);

}  // namespace cubed::cubestat
