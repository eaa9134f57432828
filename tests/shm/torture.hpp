#pragma once
// The seqlock torture shared by the process and the thread test: the writer publishes, as
// fast as it can, samples whose every field is derived from sample_seq; readers check every
// accepted read against that derivation, so any torn read that slipped through is caught.
#include <atomic>
#include <cstdint>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

namespace cubed::shm::test {

inline State state_for(uint64_t seq) {
  State s{};
  s.sample_seq = seq;
  s.edge_time_ns = static_cast<int64_t>(seq) * 5'000'000 + 17;
  s.publish_time_ns = s.edge_time_ns + static_cast<int64_t>(seq % 1000);
  s.phi = static_cast<double>(seq) * 1e-3;
  s.phi_dot = -static_cast<double>(seq);
  s.phi_ddot = static_cast<double>(seq) * 0.5;
  s.theta = static_cast<double>(seq % 7919) * 0.25;
  s.status = static_cast<uint32_t>(seq * 2654435761U);
  s.missed_edges = static_cast<uint32_t>(seq >> 3);
  return s;
}

inline void raw_for(uint64_t seq, int16_t (&raw)[kSensors][kAxes]) {
  for (int i = 0; i < kSensors; ++i)
    for (int j = 0; j < kAxes; ++j) raw[i][j] = static_cast<int16_t>(seq * 31 + static_cast<uint64_t>(i * kAxes + j));
}

inline bool consistent(const State& s) {
  // Before the first publish a reader sees the segment's initial, all-zero State.
  const State e = s.sample_seq == 0 ? State{} : state_for(s.sample_seq);
  return s.edge_time_ns == e.edge_time_ns && s.publish_time_ns == e.publish_time_ns && s.phi == e.phi &&
         s.phi_dot == e.phi_dot && s.phi_ddot == e.phi_ddot && s.theta == e.theta && s.status == e.status &&
         s.missed_edges == e.missed_edges;
}

// A ring slot: the state it was published with (every field) and the raw registers.
inline bool consistent(const RingSample& r) {
  if (r.state.sample_seq == 0) return false;  // a slot is read only once written
  int16_t raw[kSensors][kAxes];
  raw_for(r.state.sample_seq, raw);
  for (int i = 0; i < kSensors; ++i)
    for (int j = 0; j < kAxes; ++j)
      if (r.raw[i][j] != raw[i][j]) return false;
  return consistent(r.state);
}

// Publishes 1, 2, 3, ... until `stop`; returns the last sample_seq published.
inline uint64_t run_writer(SegmentWriter& w, const std::atomic<bool>& stop) {
  w.set_running();
  uint64_t seq = 0;
  int16_t raw[kSensors][kAxes];
  while (!stop.load(std::memory_order_relaxed)) {
    for (int k = 0; k < 64; ++k) {
      ++seq;
      raw_for(seq, raw);
      w.publish(state_for(seq), raw);
    }
  }
  return seq;
}

struct ReaderResult {
  uint64_t state_ok = 0, state_busy = 0, state_torn = 0, state_backwards = 0;
  uint64_t first_seq = 0, last_seq = 0, advances = 0;
  uint64_t ring_samples = 0, ring_lost = 0, ring_torn = 0, ring_out_of_order = 0;
};

// `reads` state reads (one ring cursor step every 4th), or until `deadline_ns`.
inline ReaderResult run_reader(const SegmentReader& r, uint64_t reads, int64_t deadline_ns) {
  ReaderResult res;
  RingCursor cursor = r.ring_cursor();
  uint64_t expect_ring = cursor.next_seq();
  for (uint64_t i = 0; i < reads; ++i) {
    if ((i & 0xFFFF) == 0 && monotonic_ns() > deadline_ns) break;
    State s;
    if (r.read_state(s) == ReadResult::ok) {
      ++res.state_ok;
      if (!consistent(s)) ++res.state_torn;
      if (s.sample_seq < res.last_seq) ++res.state_backwards;
      if (s.sample_seq > res.last_seq) ++res.advances;
      if (res.first_seq == 0) res.first_seq = s.sample_seq;
      if (s.sample_seq > res.last_seq) res.last_seq = s.sample_seq;
    } else {
      // A busy answer comes at once while the counter stays at an odd value a read already
      // spun its budget on (a writer preempted mid-write, StuckCounter): hot-looping on it would
      // count one preempted write thousands of times and keep the writer off a shared core.
      // Like a real reader, which waits after a busy answer, this one gives the core away.
      ++res.state_busy;
      std::this_thread::yield();
    }
    if ((i & 3) == 0) {
      RingSample rs;
      const RingNext n = cursor.next(rs);
      if (n.status == RingStatus::sample) {
        ++res.ring_samples;
        if (!consistent(rs)) ++res.ring_torn;
        if (rs.state.sample_seq != expect_ring) ++res.ring_out_of_order;
        expect_ring = rs.state.sample_seq + 1;
      } else if (n.status == RingStatus::lost) {
        res.ring_lost += n.lost;
        expect_ring += n.lost;
      }
    }
  }
  return res;
}

}  // namespace cubed::shm::test
