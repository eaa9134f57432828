#include <cubed/shm/segment_error.hpp>

namespace cubed::shm {

SegmentError::SegmentError(const std::string& segment, const std::string& what, Cause cause)
    : std::runtime_error("shared-memory segment '" + segment + "': " + what), segment_(segment), cause_(cause) {}

}  // namespace cubed::shm
