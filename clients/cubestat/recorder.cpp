#include "recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

#include "mcap_recorder.hpp"
#include "record_csv.hpp"
#include "stop_signal.hpp"

namespace cubed::cubestat {
namespace {

int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

// The CSV recording (record_csv.hpp) into the file, which it names in its errors.
class RecordFile {
 public:
  explicit RecordFile(const std::string& path) : path_(path), out_(path, std::ios::out | std::ios::trunc) {
    if (!out_) throw std::runtime_error(fmt::format("cannot create {}: {}", path_, std::strerror(errno)));
    csv_.emplace(out_);
  }

  void write(const shm::RingSample& s) { csv_->write(s); }

  void flush() {
    out_.flush();
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  }

 private:
  std::string path_;
  std::ofstream out_;
  std::optional<RecordCsvWriter> csv_;
};

}  // namespace

int run_record(const shm::SegmentReader& reader, const RecordOptions& opt) {
  if (opt.mcap) return run_mcap_record(reader, opt);
  std::optional<RecordFile> file;
  try {
    file.emplace(opt.path);
  } catch (const std::exception& e) {
    fmt::print(stderr, "cubestat: --record: {}\n", e.what());
    return 2;
  }
  shm::RingCursor cursor = reader.ring_cursor();
  const uint64_t first_wanted = cursor.next_seq();
  const int64_t poll_ns = seconds_to_ns(opt.poll_s);
  const int64_t start_ns = shm::monotonic_ns();
  // INT64_MAX: no --duration (292 years of CLOCK_MONOTONIC).
  const int64_t end_ns = opt.duration_s ? start_ns + seconds_to_ns(*opt.duration_s) : INT64_MAX;
  fmt::print(stderr, "cubestat: recording {} to {} from sample {} (the ring holds {} samples; polling every {} s)\n",
             reader.name(), opt.path, first_wanted, shm::kRingCapacity, opt.poll_s);
  if (reader.header().flags & shm::kModelEstimator)
    fmt::print(stderr, "cubestat: note: cubed runs estimator.mode = \"model\": phi_ddot is predicted from the "
                       "identified dynamics, so this recording cannot identify them (cubeid fit); record in \"fused\" "
                       "mode for that\n");
  std::fflush(stderr);

  uint64_t recorded = 0, first_seq = 0, last_seq = 0;
  const char* why = "stopped by signal";
  try {
    for (;;) {
      bool limit = false;
      shm::RingSample s{};
      for (;;) {
        if (opt.samples && recorded >= *opt.samples) {
          limit = true;
          break;
        }
        const shm::RingNext n = cursor.next(s);
        if (n.status == shm::RingStatus::none_yet) break;
        if (n.status == shm::RingStatus::lost) {
          const uint64_t resume = cursor.next_seq();
          fmt::print(stderr,
                     "cubestat: lost {} samples (seq {}..{}): the writer overwrote them in the ring before they were "
                     "read; poll more often (--poll)\n",
                     n.lost, resume - n.lost, resume - 1);
          continue;
        }
        file->write(s);
        if (recorded == 0) first_seq = s.state.sample_seq;
        last_seq = s.state.sample_seq;
        ++recorded;
      }
      file->flush();
      if (limit) {
        why = "sample count reached";
        break;
      }
      const int64_t now = shm::monotonic_ns();
      if (now >= end_ns) {
        why = "duration reached";
        break;
      }
      if (stop_requested()) break;
      if (reader.writer_state() == shm::WriterState::stopped) {
        why = "the writer stopped";
        break;
      }
      const int64_t wake = std::min(now + poll_ns, end_ns);
      sleep_until_ns(wake);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "cubestat: --record: {}\n", e.what());
    return 2;
  }
  const uint64_t lost = cursor.lost_total();
  if (recorded > 0)
    fmt::print(stderr, "cubestat: recorded {} samples (seq {}..{}) to {}, lost {} ({})\n", recorded, first_seq, last_seq,
               opt.path, lost, why);
  else
    fmt::print(stderr, "cubestat: recorded 0 samples to {}, lost {} ({})\n", opt.path, lost, why);
  return lost == 0 ? 0 : 1;
}

}  // namespace cubed::cubestat
