#pragma once
// Internal helpers shared by the writer and the reader (not installed).
#include <cstddef>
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

// The header's layout fields and the value this build gives each: calls
// f(name, &Header::field, value) for every one. The writer stores each value, the reader checks
// each and names the field that differs, so the two walk one list.
template <class F>
constexpr void for_each_layout_field(F&& f) {
  f("header size", &Header::header_size, sizeof(Header));
  f("State block size", &Header::state_block_size, sizeof(Seqlock<State>));
  f("Stats block size", &Header::stats_block_size, sizeof(Seqlock<Stats>));
  f("Histograms block size", &Header::histograms_size, sizeof(Histograms));
  f("ring slot size", &Header::ring_slot_size, sizeof(Seqlock<RingSample>));
  f("ring capacity", &Header::ring_capacity, kRingCapacity);
  f("State offset", &Header::state_offset, offsetof(Segment, state));
  f("Stats offset", &Header::stats_offset, offsetof(Segment, stats));
  f("Histograms offset", &Header::histograms_offset, offsetof(Segment, histograms));
  f("ring offset", &Header::ring_offset, offsetof(Segment, ring));
  f("total size in header", &Header::total_size, sizeof(Segment));
}

// The header field `field` of h set to `value` (its own unsigned type).
template <class Owner, class Field>
void store_field(Owner& h, Field Owner::*field, uint64_t value) noexcept {
  h.*field = static_cast<Field>(value);
}

}  // namespace cubed::shm::detail
