// `cubecal record`: one pose's raw samples from the running service, lossless through the
// segment's ring (shm::RingCursor), written in the raw-log format (logfmt/raw_log.hpp) that
// `cubecal fit` and cube-replay read. Shows a progress bar with the time left, and refuses
// (exit 1, with the reason) when the service is not running, a sample is faulted (a sensor
// not ok, bus error, saturation), samples were lost, or the cube moves (stillness.hpp) — on
// the first block and all through the recording. A face recording (--face, for the z axes)
// is also refused when its first second does not read like a cube lying on a large face
// (offline/face_fit.hpp: |z| >= 0.8 g, |x| and |y| <= 0.2 g on both chips).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include <cubed/shm/layout.hpp>

#include "offline/face_fit.hpp"
#include "stillness.hpp"

namespace cubed::cubecal {

struct RecordOptions {
  double angle_deg = 0;             // the pose, for the progress line
  std::optional<offline::Face> face;         // a face recording instead of a pose at angle_deg
  uint64_t samples = 10'000;        // docs/physics.md §7: m = 10,000 (50 s at 5 ms)
  std::string out_path;
  std::string shm_name = shm::kDefaultSegmentName;
  StillnessLimits limits;
  bool moving = false;              // a motion recording for fit --motion: no stillness check
  int64_t poll_ns = 50'000'000;     // drain the ring this often (it holds 10 s)
  int64_t silence_timeout_ns = 1'000'000'000;  // no new sample this long: the service stopped
};

// Returns the exit status: 0 recorded, 1 refused or failed. progress: the bar (a terminal
// gets one updating line, anything else a line per 10 %); errors: the reason for a refusal.
int run_record(const RecordOptions& options, std::ostream& progress, std::ostream& errors);

}  // namespace cubed::cubecal
