#include "record_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>
#include <utility>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "logfmt/raw_log.hpp"
#include "lsm9ds0/decode.hpp"

namespace cubed::cubecal {
namespace {

// What makes a sample unusable as calibration data (shm/layout.hpp Status). kStale is not
// among them: a die that repeats its last conversion once (its own clock against the edge's)
// still gives a true value, only an older one.
std::optional<std::string> fault_of(uint32_t status) {
  if ((status & shm::kBusError) != 0) return "a bus error (the I2C burst failed)";
  if ((status & shm::kSaturated) != 0) return "a saturated axis";
  if ((status & shm::kSensor1Ok) == 0) return "sensor 1 not ok";
  if ((status & shm::kSensor2Ok) == 0) return "sensor 2 not ok";
  return std::nullopt;
}

class Progress {
 public:
  Progress(std::ostream& out, uint64_t total, int64_t period_ns, std::string what)
      : out_(out), total_(total), period_ns_(period_ns), what_(std::move(what)), tty_(isatty(STDOUT_FILENO) != 0) {}

  void show(uint64_t done) {
    const uint64_t tenth = done * 10 / total_;
    if (!tty_ && tenth == last_tenth_ && done != total_) return;
    last_tenth_ = tenth;
    constexpr int kWidth = 40;
    const int filled = static_cast<int>(done * kWidth / total_);
    const double left_s = static_cast<double>(total_ - done) * static_cast<double>(period_ns_) * 1e-9;
    out_ << (tty_ ? "\r" : "")
         << fmt::format("{} [{}{}] {}/{} samples, {:.0f} s left", what_, std::string(filled, '#'),
                        std::string(kWidth - filled, '.'), done, total_, left_s)
         << (tty_ ? "" : "\n") << std::flush;
  }
  void finish() {
    if (tty_) out_ << '\n';
  }

 private:
  std::ostream& out_;
  uint64_t total_;
  int64_t period_ns_;
  std::string what_;
  bool tty_;
  uint64_t last_tenth_ = ~uint64_t{0};
};

// The first second of a face recording (or all of it, if shorter): is the cube lying on a face?
class FaceCheck {
 public:
  explicit FaceCheck(uint64_t samples) : samples_(samples) {}
  // Nothing until the samples are in, then once the verdict: a reason to refuse, or nothing.
  std::optional<std::string> add(const int16_t (&raw)[2][6]) {
    if (done_ >= samples_) return std::nullopt;
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) sum_[s][a] += raw[s][a];
    }
    if (++done_ < samples_) return std::nullopt;
    std::array<std::array<double, 3>, 2> mean{};
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) mean[s][a] = sum_[s][a] / static_cast<double>(done_) * lsm9ds0::kAccelMps2PerLsb;
    }
    return offline::off_face_reason(mean, lsm9ds0::kStandardGravity_mps2);
  }

 private:
  uint64_t samples_;
  uint64_t done_ = 0;
  std::array<std::array<double, 3>, 2> sum_{};
};

}  // namespace

int run_record(const RecordOptions& options, std::ostream& progress, std::ostream& errors) {
  std::optional<shm::SegmentReader> reader;
  try {
    reader.emplace(shm::SegmentReader::open(options.shm_name));
  } catch (const shm::SegmentError& e) {
    errors << "cubecal record: " << e.what() << '\n';
    return 1;
  }
  const shm::LivenessReport live = reader->liveness(shm::monotonic_ns());
  if (live.liveness != shm::Liveness::running) {
    errors << fmt::format("cubecal record: {}: the service is not publishing (state {}); start cubed first\n",
                          options.shm_name, static_cast<int>(live.liveness));
    return 1;
  }
  std::ofstream file(options.out_path, std::ios::binary | std::ios::trunc);
  if (!file) {
    errors << fmt::format("cubecal record: {}: cannot open for writing\n", options.out_path);
    return 1;
  }
  // The ring has no STATUS ZYXDA flags: the log carries the registers only.
  logfmt::RawLogWriter writer(file, false);
  const int64_t period_ns = reader->period_ns();
  const std::string what = options.face ? fmt::format("face {}", offline::face_name(*options.face))
                                        : fmt::format("pose {:+.1f} deg", options.angle_deg);
  Progress bar(progress, options.samples, period_ns, what);
  StillnessCheck still(options.limits);
  FaceCheck on_face(std::min<uint64_t>(options.samples, options.limits.block_samples));
  shm::RingCursor cursor = reader->ring_cursor();
  uint64_t done = 0;
  int64_t last_sample_ns = shm::monotonic_ns();
  auto refuse = [&](const std::string& why) {
    bar.finish();
    file.close();
    std::remove(options.out_path.c_str());  // no half recording that fit might take for a pose
    errors << fmt::format("cubecal record: refused after {} samples: {}\n", done, why);
    return 1;
  };
  bar.show(0);
  while (done < options.samples) {
    shm::RingSample sample{};
    const shm::RingNext next = cursor.next(sample);
    if (next.status == shm::RingStatus::lost) {
      return refuse(fmt::format("{} samples were overwritten before they were read (the recorder was starved)",
                                next.lost));
    }
    if (next.status == shm::RingStatus::none_yet) {
      const int64_t now = shm::monotonic_ns();
      if (now - last_sample_ns > options.silence_timeout_ns) {
        return refuse(fmt::format("no new sample for {:.1f} s: the service stopped or hangs",
                                  static_cast<double>(now - last_sample_ns) * 1e-9));
      }
      bar.show(done);
      std::this_thread::sleep_for(std::chrono::nanoseconds(options.poll_ns));
      continue;
    }
    last_sample_ns = shm::monotonic_ns();
    if (const auto fault = fault_of(sample.state.status)) {
      return refuse(
          fmt::format("sample {} has {} (status 0x{:x})", sample.state.sample_seq, *fault, sample.state.status));
    }
    if (!options.moving) {
      if (const auto moved = still.add(sample.raw)) {
        return refuse(fmt::format("the cube is moving: {}; let it rest (or raise the limit, see --help)", *moved));
      }
    }
    if (options.face) {
      if (const auto off = on_face.add(sample.raw)) {
        return refuse(fmt::format("{} (cubecal record --face {} is for the cube lying still on that face)", *off,
                                  offline::face_name(*options.face)));
      }
    }
    logfmt::RawRow row;
    row.t_ns = sample.state.edge_time_ns;
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        row.accel[s][a] = sample.raw[s][a];
        row.gyro[s][a] = sample.raw[s][3 + a];
      }
    }
    writer.write(row);
    ++done;
  }
  if (!options.moving) {
    if (const auto moved = still.finish()) {
      return refuse(fmt::format("the cube is moving: {}; let it rest (or raise the limit, see --help)", *moved));
    }
  }
  bar.show(done);
  bar.finish();
  if (!file.flush()) {
    errors << fmt::format("cubecal record: {}: write failed\n", options.out_path);
    return 1;
  }
  progress << fmt::format("{}: {} samples, {}\n", options.out_path, done, what);
  return 0;
}

}  // namespace cubed::cubecal
