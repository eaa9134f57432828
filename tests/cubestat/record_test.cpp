// --record: every published sample exactly once through the ring cursor, in logfmt's
// raw-log format with the estimate columns appended; losses reported exactly.
#include <time.h>

#include <chrono>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fixed_segment.hpp"
#include "logfmt/raw_log.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

using namespace std::chrono_literals;

struct Recorded {
  std::vector<uint64_t> seq;
  std::vector<logfmt::RawRow> raw;
  std::vector<double> phi;
};

// Reads the file back with logfmt's own reader (so the format is the raw-log format) and
// the extra columns by name.
Recorded read_record(const std::string& path) {
  Recorded r;
  std::ifstream in(path);
  logfmt::RawLogReader reader(in, path);
  std::ifstream again(path);
  std::string header;
  std::getline(again, header);
  EXPECT_EQ(header,
            "t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz,"
            "phi,phi_dot,phi_ddot,theta,status,seq,wheel_speed,motor_torque_nm,brake,drive_fresh,t_s");
  logfmt::RawRow row;
  std::string line;
  while (reader.next(row)) {
    std::getline(again, line);
    std::vector<std::string> f;
    std::size_t start = 0;
    for (std::size_t c = line.find(','); c != std::string::npos; c = line.find(',', start = c + 1) )
      f.push_back(line.substr(start, c - start));
    f.push_back(line.substr(start));
    EXPECT_EQ(f.size(), 24U) << line;
    if (f.size() != 24U) break;
    // t_s is t_ns in seconds, exactly (PlotJuggler's time column).
    EXPECT_EQ(f[23].substr(0, f[23].size() - 10) + f[23].substr(f[23].size() - 9), f[0]) << line;
    r.raw.push_back(row);
    r.phi.push_back(std::stod(f[13]));
    r.seq.push_back(std::stoull(f[18]));
  }
  return r;
}

void expect_sample_content(const Recorded& r, std::size_t i, int64_t first_edge_ns) {
  const uint64_t seq = r.seq[i];
  EXPECT_EQ(r.raw[i].t_ns, first_edge_ns + static_cast<int64_t>(seq - 1) * kGrid);
  EXPECT_EQ(r.phi[i], 1e-4 * static_cast<double>(seq));  // shortest round-trip form: exact
  // The motor driver's columns, read back by logfmt's own drive reader.
  ASSERT_TRUE(r.raw[i].drive.has_value());
  EXPECT_EQ(r.raw[i].drive->wheel_speed_rad_s, 150.25);
  EXPECT_EQ(r.raw[i].drive->motor_torque_nm, -1e-5 * static_cast<double>(seq));
  EXPECT_EQ(r.raw[i].drive->fresh, seq % 2 == 0);
  EXPECT_EQ(r.raw[i].drive->brake, seq % 3 == 0);
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(r.raw[i].accel[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)], fixed_raw(seq, s, a));
      EXPECT_EQ(r.raw[i].gyro[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)], fixed_raw(seq, s, 3 + a));
    }
}

std::string temp_path(const std::string& what) {
  const char* bin = std::getenv("CUBED_BINARY_DIR");
  return std::string(bin ? bin : "/tmp") + "/cubestat_" + what + "_" + std::to_string(::getpid()) + ".csv";
}

// A writer publishing at 200 Hz for 10 s while the recorder drains the ring only every
// 2 s (400 samples per poll, a fifth of the ring): every sample 1..2000 arrives exactly once.
TEST(CubestatRecord, LosesNothingOverTenSecondsAt200HzWhilePollingSlowly) {
  FixedSegment seg("record", kGrid, /*samples=*/0);
  const std::string path = temp_path("lossless");
  constexpr uint64_t kSamples = 2000;
  Child c({"--shm", seg.name, "--record", path, "--samples", std::to_string(kSamples), "--poll", "2"});
  ASSERT_TRUE(c.wait_for_stderr("from sample 1 ", 10'000)) << c.finish().err;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const int64_t first_edge = shm::monotonic_ns();
  for (uint64_t seq = 1; seq <= kSamples; ++seq) {
    publish_sample(seg.writer, seq, first_edge + static_cast<int64_t>(seq - 1) * kGrid);
    next.tv_nsec += kGrid;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const Output o = c.finish(30'000);
  EXPECT_EQ(o.exit_status, 0) << o.err;
  EXPECT_NE(o.err.find("recorded 2000 samples (seq 1..2000)"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("lost 0 "), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("lost 0 ") , o.err.rfind("lost ")) << "no loss event: " << o.err;
  const Recorded r = read_record(path);
  ASSERT_EQ(r.seq.size(), kSamples);
  for (std::size_t i = 0; i < r.seq.size(); ++i) {
    ASSERT_EQ(r.seq[i], i + 1) << "every sample_seq once, in order";
    expect_sample_content(r, i, first_edge);
  }
  std::remove(path.c_str());
}

// A starved recorder: the writer publishes 5000 samples while the recorder sleeps, lapping
// the 2048-slot ring. Exactly 5000 - 2048 = 2952 are lost (seq 1..2952), reported when it
// happens and at the end; the file holds 2953..5000 and the exit status is 1.
TEST(CubestatRecord, StarvedRecorderReportsExactlyHowManyItLost) {
  FixedSegment seg("starved", kGrid, /*samples=*/0);
  const std::string path = temp_path("starved");
  Child c({"--shm", seg.name, "--record", path, "--poll", "3", "--duration", "4"});
  ASSERT_TRUE(c.wait_for_stderr("from sample 1 ", 10'000)) << c.finish().err;
  std::this_thread::sleep_for(1s);  // the recorder's first (empty) drain is long done
  const int64_t first_edge = shm::monotonic_ns();
  for (uint64_t seq = 1; seq <= 5000; ++seq)
    publish_sample(seg.writer, seq, first_edge + static_cast<int64_t>(seq - 1) * kGrid);
  const Output o = c.finish(30'000);
  EXPECT_EQ(o.exit_status, 1) << o.err;
  EXPECT_NE(o.err.find("cubestat: lost 2952 samples (seq 1..2952)"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("recorded 2048 samples (seq 2953..5000)"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("lost 2952 (duration reached)"), std::string::npos) << o.err;
  const Recorded r = read_record(path);
  ASSERT_EQ(r.seq.size(), 2048U);
  for (std::size_t i = 0; i < r.seq.size(); ++i) {
    ASSERT_EQ(r.seq[i], 2953 + i);
    expect_sample_content(r, i, first_edge);
  }
  std::remove(path.c_str());
}

// Ctrl-C ends a recording with the file flushed and the summary printed.
TEST(CubestatRecord, CtrlCStopsAndFlushes) {
  FixedSegment seg("sigint", kGrid, /*samples=*/0);
  const std::string path = temp_path("sigint");
  Child c({"--shm", seg.name, "--record", path, "--poll", "0.05"});
  ASSERT_TRUE(c.wait_for_stderr("from sample 1 ", 10'000)) << c.finish().err;
  const int64_t first_edge = shm::monotonic_ns();
  for (uint64_t seq = 1; seq <= 300; ++seq)
    publish_sample(seg.writer, seq, first_edge + static_cast<int64_t>(seq - 1) * kGrid);
  std::this_thread::sleep_for(500ms);
  c.signal(SIGINT);
  const Output o = c.finish(10'000);
  EXPECT_EQ(o.exit_status, 0) << o.err;
  EXPECT_NE(o.err.find("recorded 300 samples (seq 1..300)"), std::string::npos) << o.err;
  EXPECT_EQ(read_record(path).seq.size(), 300U);
  std::remove(path.c_str());
}

// A recording of cubed in model mode cannot identify the model: the recorder says so, and only
// then (the fixed segments are fused-mode ones).
TEST(CubestatRecord, WarnsThatAModelModeRecordingCannotIdentifyTheModel) {
  const std::string path = temp_path("model_note");
  const FixedSegment fused("fused_note");
  const Output plain = run({"--shm", fused.name, "--record", path, "--duration", "0.1"});
  EXPECT_EQ(plain.err.find("cannot identify"), std::string::npos) << plain.err;

  const std::string name = fused.name + ".model";
  boost::interprocess::shared_memory_object::remove(name.c_str());
  shm::SegmentWriter model =
      shm::SegmentWriter::create(name, shm::WriterInfo{kGrid, shm::kSimulated | shm::kModelEstimator});
  model.set_running();
  const Output o = run({"--shm", name, "--record", path, "--duration", "0.1"});
  EXPECT_NE(o.err.find("estimator.mode = \"model\": phi_ddot is predicted from the identified dynamics, so this "
                       "recording cannot identify them"),
            std::string::npos)
      << o.err;
  std::remove(path.c_str());
}

TEST(CubestatRecord, UnwritableFileIsTwoAndNamesIt) {
  const FixedSegment seg("badfile");
  const Output o = run({"--shm", seg.name, "--record", "/nonexistent-dir/x.csv", "--samples", "1"});
  EXPECT_EQ(o.exit_status, 2);
  EXPECT_NE(o.err.find("/nonexistent-dir/x.csv"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace cubed::cubestat::test
