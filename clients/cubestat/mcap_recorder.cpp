#include "mcap_recorder.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

#include "segment_source.hpp"
#include "stop_signal.hpp"
#include "topics.hpp"
#include "writer.hpp"

namespace cubed::cubestat {
namespace {

int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * shm::kNsPerSecond + ts.tv_nsec;
}

}  // namespace

int run_mcap_record(const shm::SegmentReader& reader, const RecordOptions& opt) {
  std::optional<mcap::Writer> file;
  std::array<uint16_t, topics::kStatusChannel + 1> channel_of{};  // topic id -> the file's channel id
  try {
    mcap::WriterOptions wo;
    wo.compression = opt.compression;
    wo.library = "cubestat (cubed)";
    file.emplace(opt.path, wo);
    for (const topics::ChannelInfo& c : topics::channel_infos())
      channel_of.at(c.id) = file->add_channel(c.topic, c.schema_name, c.schema);
    const int64_t mono = shm::monotonic_ns(), unix_ns = clock_ns(CLOCK_REALTIME);
    file->add_metadata("cubed", {{"segment", reader.name()},
                                 {"writer_pid", std::to_string(reader.header().writer_pid)},
                                 {"log_time_clock", "CLOCK_MONOTONIC"},
                                 {"unix_minus_monotonic_ns", std::to_string(unix_ns - mono)}});
  } catch (const std::exception& e) {
    fmt::print(stderr, "cubestat: --record: {}\n", e.what());
    return 2;
  }
  const std::string& name = reader.name();
  topics::SegmentSource source({name, name + ".command", name + ".motor", name + ".controller", opt.writer_user},
                               [](const std::string& line) { fmt::print(stderr, "cubestat: {}\n", line); });
  const int64_t poll_ns = seconds_to_ns(opt.poll_s);
  const int64_t start_ns = shm::monotonic_ns();
  const int64_t end_ns = opt.duration_s ? start_ns + seconds_to_ns(*opt.duration_s) : INT64_MAX;
  uint64_t recorded = 0, first_seq = 0, last_seq = 0;
  const char* why = "stopped by signal";
  std::vector<topics::Message> out;
  try {
    // The first poll maps the segment and places the ring cursor: the recording holds every
    // sample published after the line below.
    source.poll(start_ns, topics::BridgeCounters{}, out);
    fmt::print(stderr, "cubestat: recording {} to {} (MCAP, {} chunks; the ring holds {} samples; polling every {} s)\n",
               name, opt.path, mcap::to_string(opt.compression), shm::kRingCapacity, opt.poll_s);
    std::fflush(stderr);
    uint64_t lost_said = 0;
    for (bool last_round = false, first = true;; first = false) {
      if (!first) {
        out.clear();
        source.poll(shm::monotonic_ns(), topics::BridgeCounters{}, out);
      }
      if (const uint64_t lost = source.counters().ring_lost; lost > lost_said) {
        fmt::print(stderr, "cubestat: lost {} samples: the writer overwrote them in the ring before they were read; "
                           "poll more often (--poll)\n", lost - lost_said);
        lost_said = lost;
      }
      bool limit = false;
      for (const topics::Message& m : out) {
        if (m.channel == topics::kStateChannel) {
          if (opt.samples && recorded >= *opt.samples) {
            limit = true;
            continue;  // past the count: not recorded (and not lost)
          }
          if (recorded == 0) first_seq = m.sample_seq;
          last_seq = m.sample_seq;
          ++recorded;
        }
        file->write(channel_of.at(m.channel), static_cast<uint32_t>(m.sample_seq), m.timestamp_ns, m.timestamp_ns,
                    *m.payload);
      }
      if (limit || (opt.samples && recorded >= *opt.samples)) {
        why = "sample count reached";
        break;
      }
      if (last_round) break;
      if (shm::monotonic_ns() >= end_ns) {
        why = "duration reached";
        break;
      }
      if (stop_requested()) break;
      if (reader.writer_state() == shm::WriterState::stopped) {
        why = "the writer stopped";
        last_round = true;  // what it published before it stopped: one more drain
        continue;
      }
      sleep_until_ns(std::min(shm::monotonic_ns() + poll_ns, end_ns));
    }
    file->close();
  } catch (const std::exception& e) {
    fmt::print(stderr, "cubestat: --record: {}\n", e.what());
    return 2;
  }
  const uint64_t lost = source.counters().ring_lost;
  fmt::print(stderr, "cubestat: recorded {} samples (seq {}..{}) to {} ({} messages, {} chunks, {} bytes), lost {} ({})\n",
             recorded, first_seq, last_seq, opt.path, file->messages(), file->chunks(), file->bytes_written(), lost, why);
  return lost == 0 ? 0 : 1;
}

}  // namespace cubed::cubestat
