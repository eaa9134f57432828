#include <cubed/shm/ring_cursor.hpp>

#include <cubed/shm/reader.hpp>

namespace cubed::shm {

RingCursor::RingCursor(const SegmentReader& reader, uint64_t next_seq) noexcept
    : reader_(&reader), generation_(reader.header().generation), next_seq_(next_seq == 0 ? 1 : next_seq) {}

RingNext RingCursor::next(RingSample& out) noexcept {
  const Segment& seg = reader_->segment();
  if (seg.header.generation != generation_) {  // reader reopened on a restarted writer
    generation_ = seg.header.generation;
    next_seq_ = 1;
  }
  RingSample s;
  if (seg.ring[next_seq_ % kRingCapacity].load(s) != ReadResult::ok) return {RingStatus::none_yet, 0};
  if (s.state.sample_seq == next_seq_) {
    out = s;
    ++next_seq_;
    return {RingStatus::sample, 0};
  }
  if (s.state.sample_seq < next_seq_) return {RingStatus::none_yet, 0};  // slot still holds an older lap
  // Lapped. The writer fills slots in sample order and the ring before the hot block, so
  // once sample n is published every sample <= n - capacity is overwritten; nothing newer is
  // counted lost, which makes the count exact.
  uint64_t newest = s.state.sample_seq;
  State st;
  if (seg.state.load(st) == ReadResult::ok && st.sample_seq > newest) newest = st.sample_seq;
  const uint64_t resume = newest - kRingCapacity + 1;
  const uint64_t lost = resume - next_seq_;
  next_seq_ = resume;
  lost_total_ += lost;
  return {RingStatus::lost, lost};
}

}  // namespace cubed::shm
