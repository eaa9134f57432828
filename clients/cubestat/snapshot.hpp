#pragma once
// One consistent look at the segment: the hot State, the Stats block, the writer's state
// and liveness, read back to back with the same clock value, and the verdict that becomes
// cubestat's exit status. No syscall (seqlock loads and the vDSO clock), no allocation.
#include <cstdint>

#include <cubed/shm/reader.hpp>

namespace cubed::cubestat {

// Why the state is or is not healthy, worst last. Exit status: ok -> 0, all others -> 1.
enum class Verdict : uint8_t {
  ok,        // running, and the latest sample has Status::kValid
  polled,    // running and valid, but most recent samples came without a data-ready edge
             // (kEdgeMissed): the line does not fire (wrong [data_ready] chip or line, a wire)
  invalid,   // running, but the latest sample is not valid (faulted, warming up)
  starting,  // the writer has published no sample yet
  stale,     // no new sample within 2 nominal periods (writer hangs or died)
  busy,      // the seqlock stayed odd: the writer died mid-write
  stopped,   // the writer shut down (WriterState::stopped)
};

struct Snapshot {
  int64_t now_ns = 0;
  shm::State state{};
  bool state_ok = false;   // `state` is a consistent read
  shm::Stats stats{};
  bool stats_ok = false;   // `stats` is a consistent read
  shm::LivenessReport live{};
  shm::WriterState writer_state{};
  // Of the last kRecentSamples samples in the ring (fewer just after a start), how many were
  // read and how many of them polled for want of an edge.
  uint32_t recent_samples = 0, recent_polled = 0;
  Verdict verdict = Verdict::starting;
};

// 0.2 s at 200 Hz. More than half of them polled makes the verdict `polled`: an edge lost now and
// then (a fault the loop rides through, counted in missed_edges) does not.
inline constexpr uint32_t kRecentSamples = 40;

[[nodiscard]] Snapshot take_snapshot(const shm::SegmentReader& reader) noexcept;

// A restarted service creates a new segment under the same name; our mapping keeps showing
// the old one (stopped or stale). Only then — the path with syscalls — look for a new
// generation and map it. True if the reader now shows the new writer.
[[nodiscard]] bool follow_restart(shm::SegmentReader& reader, const Snapshot& snap);

[[nodiscard]] const char* verdict_name(Verdict v) noexcept;    // "ok", "INVALID", "STALE", ...
[[nodiscard]] const char* liveness_name(shm::Liveness l) noexcept;
[[nodiscard]] const char* writer_state_name(shm::WriterState w) noexcept;
[[nodiscard]] constexpr int exit_code(Verdict v) noexcept { return v == Verdict::ok ? 0 : 1; }
// "No new sample is coming": everything but a running writer.
[[nodiscard]] constexpr bool is_stale(const shm::LivenessReport& l) noexcept {
  return l.liveness != shm::Liveness::running;
}

inline constexpr int kExitHealthy = 0;
inline constexpr int kExitUnhealthy = 1;
inline constexpr int kExitUsage = 2;  // bad command line, missing segment, ABI mismatch, file errors

}  // namespace cubed::cubestat
