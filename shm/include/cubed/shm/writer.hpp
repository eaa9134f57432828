#pragma once
// SegmentWriter: the single writer of the state segment (the cubed service).
//
// create() takes the writer's lock, flock(LOCK_EX) on <lock dir>/<name>.lock (mode 0600, in a
// directory of the writer's own: readers cannot open it, so no reader can hold it), for the
// writer's lifetime: a second live writer is refused, while a segment left behind by a dead
// writer (kill -9: the kernel drops its lock) is unlinked and replaced with a new generation.
// A clean end removes the segment, then the lock file (LockFile, mapping.hpp).
// The segment is mode 0640: only the writer's user may write it, resize it or take it over.
// The sequence counters live in the writer's own memory (seqlock.hpp). Everything after
// create() is noexcept, allocation-free and syscall-free: it is called from the real-time loop.
#include <cstdint>
#include <memory>
#include <string>

#include <cubed/shm/layout.hpp>
#include <cubed/shm/mapping.hpp>
#include <cubed/shm/names.hpp>

namespace cubed::shm {

// Where writers keep their lock files when none is given: $RUNTIME_DIRECTORY (systemd sets it
// from the unit's RuntimeDirectory=, e.g. /run/cubed), else $XDG_RUNTIME_DIR (a login
// session's /run/user/UID), else /tmp (a lock file found there of another user is refused).
[[nodiscard]] std::string default_lock_dir();

struct WriterInfo {
  int64_t period_ns = 5'000'000;  // nominal sample period (200 Hz), [kMinPeriodNs, kMaxPeriodNs]
  uint64_t flags = 0;             // WriterFlag bits
};

class SegmentWriter {
 public:
  // Throws SegmentError: bad name, segment held by another live writer (names its pid), the
  // lock file or the name taken by something else (a FIFO, another user's file: names it), or
  // the segment could not be created / sized / mapped (names the errno text).
  // `lock_dir`: the lock file's directory; "" = default_lock_dir().
  [[nodiscard]] static SegmentWriter create(std::string name, const WriterInfo& info,
                                            const std::string& lock_dir = {});

  SegmentWriter(SegmentWriter&& other) noexcept;
  SegmentWriter& operator=(SegmentWriter&&) = delete;
  SegmentWriter(const SegmentWriter&) = delete;
  SegmentWriter& operator=(const SegmentWriter&) = delete;
  // Marks the segment stopped and unlinks it; readers still mapping it see "stopped".
  ~SegmentWriter();

  // The hot block and the ring slot sample_seq % kRingCapacity (ring first, so a ring
  // cursor never waits for a sample the hot block already shows).
  void publish(const State& state) noexcept;
  void publish(const State& state, const int16_t (&raw)[kSensors][kAxes], const CycleTiming& timing = {}) noexcept;
  void publish_stats(const Stats& stats) noexcept;
  void add_latency(Metric metric, int64_t ns) noexcept { seg_->histograms.metric[metric].add(ns); }
  [[nodiscard]] Histograms& histograms() noexcept { return seg_->histograms; }

  void set_running() noexcept;
  void mark_stopped() noexcept;  // clean shutdown; idempotent

  [[nodiscard]] const Header& header() const noexcept { return seg_->header; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  SegmentWriter(std::string name, LockFile lock, Mapping mapping) noexcept;

  std::string name_;
  LockFile lock_;  // holds the flock; removed at a clean end
  Mapping mapping_;
  Segment* seg_ = nullptr;
  // The writer's own copies of the sequence counters (seqlock.hpp): state, stats, ring slots.
  uint64_t state_seq_ = 0;
  uint64_t stats_seq_ = 0;
  std::unique_ptr<uint64_t[]> ring_seq_;
};

}  // namespace cubed::shm
