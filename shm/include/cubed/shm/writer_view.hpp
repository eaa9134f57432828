#pragma once
// How a monitor (cubestat, cube-bridge, a dashboard) sees the writer of a segment or channel: one
// rule for every monitor, so no two show the same writer differently. A monitor shows a writer's
// values as current only while it is live: a killed writer's last message stays readable for
// ever and must never be repeated as if it were current.
//
//   stopped  the writer marked it stopped (a clean shutdown);
//   gone     its process exited, was killed, is a zombie, or the pid is another process's (one
//            that has not lived since the segment was created, alive_since). Asked when a writer
//            is first seen, when it stops being live, then every kWriterCheckEveryNs while it is
//            not. Gone is for good: only a new generation (a restarted writer) replaces it;
//   none     nothing written yet;
//   live     its newest message is at most late_after_ns(period) old (and not stamped further
//            ahead of this clock): 10 of the writer's periods, at least 50 ms, so a VM stall of a
//            few periods does not make a monitor flicker;
//   late     otherwise, its process alive: stopped by a signal, hung, starved. A read that stays
//            busy (the writer stuck mid-write) keeps the last message, which ages the same way.
//
// Not a controller's rule: a controller acts on a sample only while it is fresh() (2 periods,
// reader.hpp), long before a monitor says late.
#include <algorithm>
#include <cstdint>
#include <optional>

#include <cubed/shm/layout.hpp>

namespace cubed::shm {

enum class WriterView : uint8_t { none, live, late, gone, stopped };
// "none", "live", "late", "gone", "stopped".
[[nodiscard]] const char* to_string(WriterView v) noexcept;

inline constexpr int64_t kLateAfterPeriods = 10;
inline constexpr int64_t kMinLateNs = 50'000'000;
// How often a writer that is not live has its process looked at (/proc: syscalls).
inline constexpr int64_t kWriterCheckEveryNs = 100'000'000;
// How often a monitor looks for a channel again while it is absent, gone or stopped (open: syscalls).
inline constexpr int64_t kLookAgainEveryNs = 1'000'000'000;

// A message older than this is late. The period is clamped to what a reader accepts at open.
[[nodiscard]] constexpr int64_t late_after_ns(int64_t period_ns) noexcept {
  return std::max(kMinLateNs, kLateAfterPeriods * std::clamp(period_ns, kMinPeriodNs, kMaxPeriodNs));
}

// The writer a header names (a state segment's Header or a ChannelHeader).
struct WriterStamp {
  int64_t pid = 0;
  uint64_t generation = 0;
  int64_t created_ns = 0;
  int64_t period_ns = 0;
  WriterState state = WriterState::starting;
};
template <class H>
[[nodiscard]] WriterStamp writer_stamp(const H& h) noexcept {
  return {h.writer_pid, h.generation, h.created_time_ns, h.period_ns,
          static_cast<WriterState>(h.writer_state.load(std::memory_order_acquire))};
}

// The rule above for one writer, kept across a monitor's polls: when its process was last looked
// at, and whether it was found gone. A stamp of another writer (generation, pid or creation time)
// starts afresh. No allocation; view() makes syscalls only when it looks at the process.
class WriterWatch {
 public:
  // newest_ns: the newest message's own time stamp (CLOCK_MONOTONIC), nullopt if none was read.
  [[nodiscard]] WriterView view(const WriterStamp& w, std::optional<int64_t> newest_ns, int64_t now_ns) noexcept;
  [[nodiscard]] bool gone() const noexcept { return gone_; }

 private:
  WriterStamp judged_{};
  bool seen_ = false;
  bool gone_ = false;
  int64_t next_check_ns_ = 0;
};

}  // namespace cubed::shm
