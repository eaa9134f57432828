// Records every sample a running cubed publishes, from outside the service: a SegmentReader and
// its ring cursor from sample 1, polled by this (non-real-time) process, plus the service's own
// Stats block and histograms once it stops. What the latency test and benchmark compare the
// service's own figures against.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <cubed/shm/layout.hpp>

namespace cubed::latency {

struct RecordedSample {
  uint64_t sample_seq = 0;
  int64_t edge_time_ns = 0;
  int64_t publish_time_ns = 0;
  int64_t seen_ns = 0;  // when this reader found it in the ring (CLOCK_MONOTONIC)
  uint32_t status = 0;
  int64_t wake_time_ns = 0;  // the writer's cycle (shm::CycleTiming)
  int64_t bus_ns = 0;
};

struct RecordOptions {
  std::string segment;               // e.g. "/cubed.latency.1234"
  int64_t open_timeout_ns = 5'000'000'000;   // the service may take this long to create it
  int64_t idle_timeout_ns = 2'000'000'000;   // no new sample for this long: give up
  int64_t poll_interval_ns = 1'000'000;      // the ring holds 10 s; 1 ms keeps seen_ns close
  uint64_t expected_samples = 0;             // stop after this many (0: until the writer stops)
  std::function<bool()> writer_alive;        // optional: false ends the recording early
};

struct Recording {
  bool opened = false;
  std::string error;            // why the segment could not be opened, if it could not
  std::vector<RecordedSample> samples;
  uint64_t lost = 0;            // samples the cursor reported overwritten before read
  uint64_t out_of_order = 0;    // samples whose sample_seq was not the previous + 1
  uint64_t header_flags = 0;    // shm::WriterFlag bits
  int64_t period_ns = 0;        // the header's nominal period
  bool stats_read = false;
  shm::Stats stats{};           // the service's Stats block at the end
  std::array<shm::BinCounts, shm::kMetricCount> histograms{};  // the segment's, at the end
};

Recording record_segment(const RecordOptions& options);

}  // namespace cubed::latency
