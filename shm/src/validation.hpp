#pragma once
// Internal helpers shared by the writer and the reader (not installed).
#include <cstdint>
#include <string>

#include <cubed/shm/layout.hpp>

namespace cubed::shm::detail {

// POSIX shm names as names.hpp's valid_name() (shm_open(3), NAME_MAX with the lock suffix).
// Throws SegmentError naming the bad name and the rule.
void check_segment_name(const std::string& name);

// A period in [kMinPeriodNs, kMaxPeriodNs]; throws SegmentError naming `field` otherwise.
void check_period(const std::string& name, const char* field, int64_t period_ns);
// The header fields a reader acts on beyond the layout (pid, state, generation), shared by the
// segment and the channels; throws SegmentError naming the field.
void check_writer_fields(const std::string& name, int64_t writer_pid, uint64_t generation, int64_t period_ns,
                         uint32_t writer_state);

// Checks a mapped header against this build's layout and the ranges above; throws
// SegmentError saying which field is wrong, what was found and what was expected.
// `mapped_size` is the segment's size.
void check_header(const std::string& name, const Header& h, uint64_t mapped_size);

// The header fields this build writes (all except magic, pid, generation, period, flags).
struct ExpectedLayout {
  uint32_t header_size = sizeof(Header);
  uint32_t state_block_size = sizeof(Seqlock<State>);
  uint32_t stats_block_size = sizeof(Seqlock<Stats>);
  uint32_t histograms_size = sizeof(Histograms);
  uint32_t ring_slot_size = sizeof(Seqlock<RingSample>);
  uint32_t ring_capacity = kRingCapacity;
  uint64_t state_offset = offsetof(Segment, state);
  uint64_t stats_offset = offsetof(Segment, stats);
  uint64_t histograms_offset = offsetof(Segment, histograms);
  uint64_t ring_offset = offsetof(Segment, ring);
  uint64_t total_size = sizeof(Segment);
};

}  // namespace cubed::shm::detail
