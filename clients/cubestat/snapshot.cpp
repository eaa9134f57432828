#include "snapshot.hpp"

#include <cubed/shm/clock.hpp>
#include <cubed/shm/ring_cursor.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::cubestat {
namespace {

// Reads the ring's samples up to `latest` (at most kRecentSamples) and counts the polled ones.
void count_recent(const shm::SegmentReader& reader, uint64_t latest, Snapshot& s) noexcept {
  const uint64_t first = latest > kRecentSamples ? latest - kRecentSamples + 1 : 1;
  shm::RingCursor cursor = reader.ring_cursor_from(first);
  shm::RingSample sample{};
  for (uint32_t i = 0; i < 2 * kRecentSamples && cursor.next_seq() <= latest; ++i) {
    const shm::RingNext next = cursor.next(sample);
    if (next.status == shm::RingStatus::none_yet) break;
    if (next.status != shm::RingStatus::sample) continue;
    ++s.recent_samples;
    if (sample.state.status & shm::kEdgeMissed) ++s.recent_polled;
  }
}

}  // namespace

Snapshot take_snapshot(const shm::SegmentReader& reader) noexcept {
  Snapshot s;
  s.now_ns = shm::monotonic_ns();
  s.writer_state = reader.writer_state();
  s.live = reader.liveness(s.now_ns);
  s.state_ok = reader.read_state(s.state) == shm::ReadResult::ok;
  s.stats_ok = reader.read_stats(s.stats) == shm::ReadResult::ok;
  switch (s.live.liveness) {
    case shm::Liveness::starting: s.verdict = Verdict::starting; break;
    case shm::Liveness::stale: s.verdict = Verdict::stale; break;
    case shm::Liveness::busy: s.verdict = Verdict::busy; break;
    case shm::Liveness::stopped: s.verdict = Verdict::stopped; break;
    case shm::Liveness::running:
      s.verdict = s.state_ok && (s.state.status & shm::kValid) ? Verdict::ok : Verdict::invalid;
      break;
  }
  if (s.state_ok && s.state.sample_seq > 0) count_recent(reader, s.state.sample_seq, s);
  if (s.verdict == Verdict::ok && 2 * s.recent_polled > s.recent_samples) s.verdict = Verdict::polled;
  return s;
}

bool follow_restart(shm::SegmentReader& reader, const Snapshot& snap) {
  if (snap.verdict != Verdict::stopped && snap.verdict != Verdict::stale && snap.verdict != Verdict::busy) return false;
  if (!reader.generation_changed()) return false;
  try {
    reader.reopen();
    return true;
  } catch (const shm::SegmentError&) {
    return false;  // the new writer is still creating it: try again next time
  }
}

const char* verdict_name(Verdict v) noexcept {
  switch (v) {
    case Verdict::ok: return "ok";
    case Verdict::polled: return "POLLED";
    case Verdict::invalid: return "INVALID";
    case Verdict::starting: return "STARTING";
    case Verdict::stale: return "STALE";
    case Verdict::busy: return "BUSY";
    case Verdict::stopped: return "STOPPED";
  }
  return "?";
}

const char* liveness_name(shm::Liveness l) noexcept {
  switch (l) {
    case shm::Liveness::starting: return "starting";
    case shm::Liveness::running: return "running";
    case shm::Liveness::stale: return "stale";
    case shm::Liveness::busy: return "busy";
    case shm::Liveness::stopped: return "stopped";
  }
  return "?";
}

const char* writer_state_name(shm::WriterState w) noexcept {
  switch (w) {
    case shm::WriterState::starting: return "starting";
    case shm::WriterState::running: return "running";
    case shm::WriterState::stopped: return "stopped";
  }
  return "unknown";
}

}  // namespace cubed::cubestat
