// A recording as the offline tools read it (cube-replay --in, cubecal fit, cubeid fit): a CSV
// recording as it is, an MCAP recording (cubestat --record FILE.mcap) turned back into exactly
// the CSV rows the recorder writes for the same samples (clients/cubestat/record_csv.hpp), one
// per /cube/state message. The same reader then reads either, so the results are the same.
#pragma once

#include <istream>
#include <memory>
#include <string>

namespace cubed::mcap {

// nullptr if a CSV cannot be opened; throws std::runtime_error naming the file for an MCAP
// recording that cannot be read or has no /cube/state samples with their raw registers.
std::unique_ptr<std::istream> open_recording(const std::string& path);

}  // namespace cubed::mcap
