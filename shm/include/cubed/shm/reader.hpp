#pragma once
// SegmentReader: a read-only view of the state segment, for cubestat, the controller and
// outside controllers. open() checks what it opens before mapping it (a regular file, owned by
// the service's user, root or this user, writable by its owner alone; opened without blocking
// or following links) and validates the header (magic, ABI version, every size and offset, the
// period and the writer's pid in range), throwing SegmentError otherwise; all reads after that
// are noexcept and make no syscall (the clock is the vDSO), except where a function says so.
#include <cstddef>
#include <cstdint>
#include <string>

#include <cubed/shm/layout.hpp>
#include <cubed/shm/mapping.hpp>
#include <cubed/shm/ring_cursor.hpp>
#include <cubed/shm/writer_process.hpp>

namespace cubed::shm {

enum class Liveness : uint8_t {
  starting,  // the writer created the segment but has published no sample yet
  running,   // a sample was published within the last 2 nominal periods
  stale,     // no publish within 2 periods: the writer hangs or died (kill -9); or the latest
             // publish time is ahead of this clock by more than a period (not of this clock)
  busy,      // the counter stayed odd for a whole bounded read: writer died mid-write
  stopped,   // the writer shut down cleanly
};

struct LivenessReport {
  Liveness liveness;
  int64_t age_ns;       // now - publish_time_ns of the latest sample; -1 if none could be read
  uint64_t sample_seq;  // latest sample read, 0 if none
};

enum class WaitResult : uint8_t { sample, timeout };

class SegmentReader {
 public:
  // Opens `name` read-only. Throws SegmentError: missing ("is cubed running?"), not
  // permitted, not a regular file or owned by another user than root, this one or
  // `writer_user` (a user name or a numeric uid; a squatter), too small, not initialised, wrong magic, other ABI version or
  // layout, a header value out of range (naming the field).
  [[nodiscard]] static SegmentReader open(std::string name = kDefaultSegmentName,
                                          std::string writer_user = kServiceUser);

  SegmentReader(SegmentReader&&) noexcept = default;
  SegmentReader& operator=(SegmentReader&&) noexcept = default;

  // busy: the writer stayed mid-write for a whole read budget (kDefaultReadBudgetNs); once a
  // block's counter outlasted one budget at one odd value, reads answer busy at once while it
  // stays there (StuckCounter, seqlock.hpp), and read again as soon as it moves.
  [[nodiscard]] ReadResult read_state(State& out) const noexcept { return seg_->state.load(out, state_stuck_); }
  [[nodiscard]] ReadResult read_stats(Stats& out) const noexcept { return seg_->stats.load(out, stats_stuck_); }
  // Bins may be up to one writer cycle apart from each other (see Histograms).
  // A Metric beyond kMetricCount reads as empty.
  [[nodiscard]] BinCounts read_histogram(Metric m) const noexcept {
    return m < kMetricCount ? seg_->histograms.metric[m].snapshot() : BinCounts{};
  }

  [[nodiscard]] const Header& header() const noexcept { return seg_->header; }
  // The header's period as validated at open()/reopen(), in [kMinPeriodNs, kMaxPeriodNs]: what
  // a reader's deadlines are computed from.
  [[nodiscard]] int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] WriterState writer_state() const noexcept {
    return static_cast<WriterState>(seg_->header.writer_state.load(std::memory_order_acquire));
  }
  [[nodiscard]] LivenessReport liveness(int64_t now_ns) const noexcept;
  // Whether a controller may act on `s` at `now_ns`: a sample, published within the last 2
  // nominal periods by this clock (liveness()'s rule). wait_for_new_sample() hands out any sample
  // newer than its last_seq however old it is: right after open() that is the newest sample of a
  // writer that may have died long before.
  [[nodiscard]] bool fresh(const State& s, int64_t now_ns) const noexcept {
    const int64_t age_ns = now_ns - s.publish_time_ns;
    return s.sample_seq != 0 && age_ns <= 2 * period_ns_ && age_ns >= -period_ns_;
  }

  // For a controller whose samples stopped coming: is the writer alive? The segment's
  // writer_state, then the writer's process (writer_process.hpp: /proc, its start time as
  // identified when this reader opened the segment; a process found then under writer_pid that
  // has not lived since the segment was created is a reused pid: gone). Syscalls, no allocation:
  // the late path only.
  [[nodiscard]] WriterCheck check_writer() const noexcept;

  // Writer restart: a new writer unlinks the old segment and creates a new one, so this
  // mapping never changes. These two open the name again — syscalls, for the stale path only.
  [[nodiscard]] bool generation_changed() const;  // a valid segment of another generation exists
  void reopen();                                  // map it (throws SegmentError like open())

  // A cursor that starts after the newest published sample, or at `first_seq`.
  [[nodiscard]] RingCursor ring_cursor() const noexcept;
  [[nodiscard]] RingCursor ring_cursor_from(uint64_t first_seq) const noexcept { return {*this, first_seq}; }

  // For a controller: returns as soon as a sample newer than `last_seq` is published, or at
  // `deadline_ns` (CLOCK_MONOTONIC). Spins (no syscall) for up to kWaitSpinNs, then sleeps
  // in kWaitSleepNs nanosleep steps — syscalls, and wake-up latency up to one step.
  static constexpr int64_t kWaitSpinNs = 50'000;
  static constexpr int64_t kWaitSleepNs = 100'000;
  [[nodiscard]] WaitResult wait_for_new_sample(uint64_t last_seq, int64_t deadline_ns, State& out) const noexcept;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const Segment& segment() const noexcept { return *seg_; }
  // The mapping, so a caller (or test) can check it is read-only (/proc/self/maps "r--s").
  [[nodiscard]] const void* mapping_address() const noexcept { return mapping_.address(); }
  [[nodiscard]] std::size_t mapping_size() const noexcept { return mapping_.size(); }
  [[nodiscard]] bool mapped_read_only() const noexcept { return !mapping_.writable(); }

 private:
  SegmentReader(std::string name, std::string writer_user, Mapping mapping) noexcept;
  void adopt(Mapping mapping) noexcept;

  std::string name_;
  std::string writer_user_;
  Mapping mapping_;
  const Segment* seg_ = nullptr;
  int64_t period_ns_ = 0;
  ProcessIdentity writer_;  // writer_pid's process as found at open()/reopen()
  bool writer_since_created_ = true;  // that process has lived since created_time_ns
  mutable StuckCounter state_stuck_, stats_stuck_;  // this reader's, reset by reopen()
};

}  // namespace cubed::shm
