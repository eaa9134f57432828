#include <cubed/shm/ring_cursor.hpp>

#include <cubed/shm/reader.hpp>

namespace cubed::shm {

RingCursor::RingCursor(const SegmentReader& reader, uint64_t next_seq) noexcept
    : reader_(&reader), generation_(reader.header().generation), next_seq_(next_seq == 0 ? 1 : next_seq) {}

RingNext RingCursor::skip(uint64_t resume, bool corrupt) noexcept {
  const uint64_t lost = resume - next_seq_;  // resume > next_seq_: the callers make sure
  next_seq_ = resume;
  lost_total_ += lost;
  if (corrupt) ++corrupt_total_;
  slot_stuck_.forget();
  return {RingStatus::lost, lost};
}

// The hot block's newest sample_seq, trusted only as far as its own ring slot agrees: the writer
// fills that slot before the hot block, so it holds that sample or a later lap's.
bool RingCursor::newest_published(uint64_t& newest) const noexcept {
  State st;
  if (reader_->read_state(st) != ReadResult::ok) return false;
  RingSample own;
  if (reader_->segment().ring[st.sample_seq % kRingCapacity].load(own) != ReadResult::ok) return false;
  const uint64_t own_seq = own.state.sample_seq;
  if (own_seq < st.sample_seq || (own_seq - st.sample_seq) % kRingCapacity != 0) return false;
  newest = st.sample_seq;
  return true;
}

RingNext RingCursor::next(RingSample& out) noexcept {
  const Segment& seg = reader_->segment();
  if (seg.header.generation != generation_) {  // reader reopened on a restarted writer
    generation_ = seg.header.generation;
    next_seq_ = 1;
    slot_stuck_.forget();
  }
  const Seqlock<RingSample>& slot = seg.ring[next_seq_ % kRingCapacity];
  RingSample s;
  const auto take = [&]() {
    out = s;
    ++next_seq_;
    slot_stuck_.forget();
    return RingNext{RingStatus::sample, 0};
  };
  if (slot.load(s, slot_stuck_) == ReadResult::ok && s.state.sample_seq == next_seq_) return take();
  // Not the sample wanted: not published yet (the slot holds an older lap, or anything), lapped,
  // or corrupt. The hot block tells which: the writer fills a slot before the hot block shows
  // its sample, so once the hot block shows next_seq_ or later, the slot holds next_seq_ or a
  // later lap's sample (or is mid-write of one), and a read after that one sees it.
  uint64_t newest = 0;
  if (!newest_published(newest) || newest < next_seq_) return {RingStatus::none_yet, 0};
  const ReadResult again = slot.load(s, slot_stuck_);
  if (again == ReadResult::ok && s.state.sample_seq == next_seq_) return take();
  // The hot block again, read after the slot: at most one sample behind what the slot shows.
  uint64_t now_newest = 0;
  if (!newest_published(now_newest)) return {RingStatus::none_yet, 0};
  if (now_newest > newest) newest = now_newest;
  if (again == ReadResult::ok) {
    const uint64_t seq = s.state.sample_seq;
    if (seq > next_seq_ && (seq - next_seq_) % kRingCapacity == 0 && seq <= newest + 1) {
      // Lapped: once sample n is in the ring every sample <= n - capacity is overwritten and
      // nothing newer, which makes the count exact. seq >= next_seq_ + capacity, so resume
      // > next_seq_.
      const uint64_t front = seq > newest ? seq : newest;
      return skip(front - kRingCapacity + 1, false);
    }
  } else if (newest + 1 >= next_seq_ + kRingCapacity) {
    return {RingStatus::none_yet, 0};  // the writer is lapping this slot now: lapped next time
  }
  return skip(next_seq_ + 1, true);
}

}  // namespace cubed::shm
