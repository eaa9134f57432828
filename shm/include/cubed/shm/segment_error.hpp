#pragma once
// The one error type of the segment: every message names the segment and says what was
// found and what was expected, so an operator can act on it without reading code.
#include <stdexcept>
#include <string>

namespace cubed::shm {

class SegmentError : public std::runtime_error {
 public:
  // What a retrying reader (ChannelFollower, cubestat --watch) makes of it.
  enum class Cause {
    invalid,     // something is there and is refused: a squatter, a header out of range
    absent,      // nothing has the name
    unfinished,  // created but not yet filled (size 0 or magic 0): a writer starting, or one
                 // that died creating it; only the second persists
  };

  SegmentError(const std::string& segment, const std::string& what, Cause cause = Cause::invalid);
  [[nodiscard]] const std::string& segment() const noexcept { return segment_; }
  [[nodiscard]] Cause cause() const noexcept { return cause_; }

 private:
  std::string segment_;
  Cause cause_;
};

}  // namespace cubed::shm
