// cubecal record against a segment this test publishes with the service's own writer: every
// sample exactly once and in order, and the refusals (moving cube, faulted sample, no service,
// a service that stops) with their messages. Publishes at 1 kHz so a test takes < 1 s.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/writer.hpp>

#include "logfmt/raw_log.hpp"
#include "record_command.hpp"

namespace {

using namespace cubed;
namespace fs = std::filesystem;

constexpr uint32_t kGood = shm::kValid | shm::kSensor1Ok | shm::kSensor2Ok;

// A cube at rest: a fixed pose with a few LSB of deterministic jitter; raw derived from seq so
// the test can check every recorded value.
int16_t still_value(uint64_t seq, int sensor, int axis) {
  static constexpr int16_t kBase[6] = {-400, -16000, 500, 10, -20, 60};
  return static_cast<int16_t>(kBase[axis] + sensor * 7 + static_cast<int>(seq % 5) - 2);
}

struct Publisher {
  enum class Mode { still, moving, sensor2_fails_at_300, stops_at_300, on_face };
  Publisher(std::string name, Mode mode)
      : writer(shm::SegmentWriter::create(name, {5'000'000, shm::kSimulated})), mode_(mode) {
    writer.set_running();
    thread = std::jthread([this](std::stop_token stop) { run(stop); });
    // Wait for the first sample so the recorder sees a running service.
    while (seq_.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void run(std::stop_token stop) {
    for (uint64_t seq = 1; !stop.stop_requested(); ++seq) {
      if (mode_ == Mode::stops_at_300 && seq > 300) break;
      shm::State st{};
      st.sample_seq = seq;
      st.edge_time_ns = 10'000'000'000 + static_cast<int64_t>(seq) * 5'000'000;
      st.publish_time_ns = shm::monotonic_ns();
      st.status = (mode_ == Mode::sensor2_fails_at_300 && seq >= 300) ? (kGood & ~shm::kSensor2Ok) : kGood;
      int16_t raw[shm::kSensors][shm::kAxes];
      for (int s = 0; s < 2; ++s) {
        for (int a = 0; a < 6; ++a) raw[s][a] = still_value(seq, s, a);
      }
      if (mode_ == Mode::moving && seq > 100) raw[1][0] = static_cast<int16_t>(raw[1][0] + (seq % 2 ? 3000 : -3000));
      if (mode_ == Mode::on_face) {  // lying on a large face: about 1 g on z, little on x and y
        for (int s = 0; s < 2; ++s) {
          raw[s][0] = static_cast<int16_t>(raw[s][0] + 200);
          raw[s][1] = static_cast<int16_t>(raw[s][1] + 16000);
          raw[s][2] = static_cast<int16_t>(raw[s][2] + 16000);
        }
      }
      writer.publish(st, raw);
      seq_.store(seq);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  shm::SegmentWriter writer;
  Mode mode_;
  std::atomic<uint64_t> seq_{0};
  std::jthread thread;  // last: joined before the writer goes
};

class Record : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "/cubecal_rec_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    out_ = (fs::temp_directory_path() / (name_.substr(1) + ".csv")).string();
    opt_.shm_name = name_;
    opt_.out_path = out_;
    opt_.samples = 600;
    opt_.poll_ns = 20'000'000;
    opt_.silence_timeout_ns = 300'000'000;
  }
  void TearDown() override { fs::remove(out_); }
  int record() { return cubecal::run_record(opt_, progress_, errors_); }

  std::string name_, out_;
  cubecal::RecordOptions opt_;
  std::ostringstream progress_, errors_;
};

TEST_F(Record, RecordsEverySampleOnceAndInOrderInTheRawLogFormat) {
  Publisher pub(name_, Publisher::Mode::still);
  ASSERT_EQ(record(), 0) << errors_.str();
  std::ifstream in(out_);
  logfmt::RawLogReader reader(in, out_);
  logfmt::RawRow row;
  uint64_t n = 0;
  int64_t previous = 0;
  while (reader.next(row)) {
    // Consecutive edges: nothing lost, nothing twice.
    if (n > 0) {
      EXPECT_EQ(row.t_ns - previous, 5'000'000) << "row " << n;
    }
    previous = row.t_ns;
    const auto seq = static_cast<uint64_t>((row.t_ns - 10'000'000'000) / 5'000'000);
    for (int s = 0; s < 2; ++s) {
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(row.accel[s][a], still_value(seq, s, a));
        ASSERT_EQ(row.gyro[s][a], still_value(seq, s, 3 + a));
      }
    }
    ++n;
  }
  EXPECT_EQ(n, 600u);
  EXPECT_NE(progress_.str().find("600/600 samples"), std::string::npos) << progress_.str();
  EXPECT_NE(progress_.str().find("s left"), std::string::npos);
}

TEST_F(Record, RecordsAFaceAndSaysWhichOne) {
  Publisher pub(name_, Publisher::Mode::on_face);
  opt_.face = offline::Face::z_down;
  ASSERT_EQ(record(), 0) << errors_.str();
  EXPECT_NE(progress_.str().find("face z-down ["), std::string::npos) << progress_.str();
  EXPECT_NE(progress_.str().find("600 samples, face z-down"), std::string::npos) << progress_.str();
  EXPECT_TRUE(fs::exists(out_));
}

TEST_F(Record, RefusesAFaceRecordingOfACubeNotLyingOnAFace) {
  Publisher pub(name_, Publisher::Mode::still);  // standing on its edge: y reads about 1 g
  opt_.face = offline::Face::z_up;
  EXPECT_EQ(record(), 1);
  EXPECT_NE(errors_.str().find("refused after 199 samples: sensor1 accel reads"), std::string::npos) << errors_.str();
  EXPECT_NE(errors_.str().find("not lying on a large face"), std::string::npos) << errors_.str();
  EXPECT_NE(errors_.str().find("--face z-up"), std::string::npos) << errors_.str();
  EXPECT_FALSE(fs::exists(out_));
}

TEST_F(Record, RefusesAMovingCubeAndLeavesNoFile) {
  Publisher pub(name_, Publisher::Mode::moving);
  EXPECT_EQ(record(), 1);
  EXPECT_NE(errors_.str().find("the cube is moving: sensor2 accel x"), std::string::npos) << errors_.str();
  EXPECT_FALSE(fs::exists(out_));
}

TEST_F(Record, RefusesAFaultedSample) {
  Publisher pub(name_, Publisher::Mode::sensor2_fails_at_300);
  EXPECT_EQ(record(), 1);
  EXPECT_NE(errors_.str().find("sensor 2 not ok"), std::string::npos) << errors_.str();
}

TEST_F(Record, RefusesWhenTheServiceStopsPublishing) {
  Publisher pub(name_, Publisher::Mode::stops_at_300);
  EXPECT_EQ(record(), 1);
  EXPECT_NE(errors_.str().find("no new sample for"), std::string::npos) << errors_.str();
}

TEST_F(Record, RefusesWithoutAService) {
  EXPECT_EQ(record(), 1);
  EXPECT_NE(errors_.str().find(name_), std::string::npos) << errors_.str();
  EXPECT_FALSE(fs::exists(out_));
}

}  // namespace
