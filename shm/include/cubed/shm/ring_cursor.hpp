#pragma once
// RingCursor: a recorder's position in the segment's ring of the last kRingCapacity samples.
// next() hands out every sample exactly once, in order; when the writer has lapped the
// cursor it skips to the oldest sample still in the ring and reports exactly how many it
// lost. A slot that holds what the writer cannot have put there (another slot's sample, one
// from beyond the writer's newest, a counter stuck odd on a sample published long ago: a
// foreign or broken write) costs that one sample: skipped, reported as lost 1 and counted in
// corrupt_total(); the cursor never stalls on it, never jumps by its value. No syscall, no
// allocation. A recorder polling at least every ~10 s (2048 samples at 200 Hz) loses nothing.
#include <cstdint>

#include <cubed/shm/layout.hpp>

namespace cubed::shm {

class SegmentReader;

enum class RingStatus : uint8_t {
  sample,    // `out` holds sample number next_seq() - 1
  none_yet,  // the next sample is not published yet (or its slot is mid-write): poll again
  lost,      // `lost` samples were overwritten (or their slot corrupt) before they were read; skipped
};

struct RingNext {
  RingStatus status;
  uint64_t lost;  // with RingStatus::lost: how many sample_seq values were skipped, else 0
};

class RingCursor {
 public:
  // The reader must outlive the cursor and stay at its address (reopen() is fine: the
  // cursor notices the new generation and starts again at that writer's sample 1).
  RingCursor(const SegmentReader& reader, uint64_t next_seq) noexcept;

  [[nodiscard]] RingNext next(RingSample& out) noexcept;

  [[nodiscard]] uint64_t next_seq() const noexcept { return next_seq_; }
  // Every sample skipped: lapped by the writer, and corrupt slots.
  [[nodiscard]] uint64_t lost_total() const noexcept { return lost_total_; }
  // Of those, the samples whose slot held what no writer could have put there.
  [[nodiscard]] uint64_t corrupt_total() const noexcept { return corrupt_total_; }

 private:
  [[nodiscard]] RingNext skip(uint64_t resume, bool corrupt) noexcept;
  [[nodiscard]] bool newest_published(uint64_t& newest) const noexcept;

  const SegmentReader* reader_;
  uint64_t generation_;
  uint64_t next_seq_;
  uint64_t lost_total_ = 0;
  uint64_t corrupt_total_ = 0;
  StuckCounter slot_stuck_;  // of the slot of next_seq_
};

}  // namespace cubed::shm
