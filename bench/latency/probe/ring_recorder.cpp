#include "ring_recorder.hpp"

#include <optional>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::latency {

namespace {

RecordedSample recorded(const shm::RingSample& s, int64_t seen_ns) {
  return {s.state.sample_seq, s.state.edge_time_ns, s.state.publish_time_ns, seen_ns, s.state.status,
          s.timing.wake_time_ns, s.timing.bus_ns};
}

void sleep_ns(int64_t ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); }

}  // namespace

Recording record_segment(const RecordOptions& options) {
  Recording rec;
  const int64_t open_deadline = shm::monotonic_ns() + options.open_timeout_ns;
  std::optional<shm::SegmentReader> reader;
  while (!reader) {
    try {
      reader.emplace(shm::SegmentReader::open(options.segment));
    } catch (const shm::SegmentError& e) {
      rec.error = e.what();
      if (shm::monotonic_ns() > open_deadline || (options.writer_alive && !options.writer_alive())) return rec;
      sleep_ns(10'000'000);
    }
  }
  rec.opened = true;
  rec.error.clear();
  rec.header_flags = reader->header().flags;
  rec.period_ns = reader->header().period_ns;
  rec.samples.reserve(options.expected_samples != 0 ? options.expected_samples : 1 << 16);

  shm::RingCursor cursor = reader->ring_cursor_from(1);
  int64_t last_progress = shm::monotonic_ns();
  uint64_t expected_seq = 1;
  for (;;) {
    shm::RingSample s{};
    const shm::RingNext next = cursor.next(s);
    const int64_t now = shm::monotonic_ns();
    if (next.status == shm::RingStatus::sample) {
      if (s.state.sample_seq != expected_seq) ++rec.out_of_order;
      expected_seq = s.state.sample_seq + 1;
      rec.samples.push_back(recorded(s, now));
      last_progress = now;
      if (options.expected_samples != 0 && rec.samples.size() >= options.expected_samples) break;
      continue;
    }
    if (next.status == shm::RingStatus::lost) {
      rec.lost += next.lost;
      continue;
    }
    // Nothing new: finished if the writer stopped (it publishes before it marks stopped).
    if (reader->writer_state() == shm::WriterState::stopped) break;
    if (now - last_progress > options.idle_timeout_ns) break;
    if (options.writer_alive && !options.writer_alive()) {
      // Dead without marking stopped: take what is left in the ring, then end.
      shm::RingSample rest{};
      while (cursor.next(rest).status == shm::RingStatus::sample)
        rec.samples.push_back(recorded(rest, now));
      break;
    }
    sleep_ns(options.poll_interval_ns);
  }

  // The last cycle publishes its Stats after its sample: wait for the writer to finish.
  const int64_t stop_deadline = shm::monotonic_ns() + options.idle_timeout_ns;
  while (reader->writer_state() != shm::WriterState::stopped && shm::monotonic_ns() < stop_deadline &&
         !(options.writer_alive && !options.writer_alive()))
    sleep_ns(options.poll_interval_ns);
  for (int attempt = 0; attempt < 100 && !rec.stats_read; ++attempt)
    rec.stats_read = reader->read_stats(rec.stats) == shm::ReadResult::ok;
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) rec.histograms[m] = reader->read_histogram(static_cast<shm::Metric>(m));
  return rec;
}

}  // namespace cubed::latency
