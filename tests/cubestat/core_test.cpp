// The pieces behind the columns, on a segment written here: the ring's period statistics
// (ros2 topic hz style), the status letters, the sparkline.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <cubed/shm/reader.hpp>

#include "fixed_segment.hpp"
#include "rate_window.hpp"
#include "sparkline.hpp"
#include "status_letters.hpp"

namespace cubed::cubestat::test {
namespace {

// Periods alternate 4 ms / 6 ms: mean 5 ms (200 Hz), min 4, max 6, sigma exactly 1 ms.
// Edge times past 2^32 ns (cactusdynamics/cactus-rt#148: 32-bit latency arithmetic).
TEST(CubestatCore, RateWindowGivesMeanMinMaxAndSigmaOfThePeriod) {
  const std::string name = unique_name("core_rate");
  shm::SegmentWriter w = FixedSegment::create(name, kHour);
  const shm::SegmentReader r = shm::SegmentReader::open(name);
  int64_t edge = int64_t{5} << 32;
  for (uint64_t seq = 1; seq <= 1001; ++seq) {
    w.publish(fixed_state(seq, edge));
    edge += seq % 2 ? 4'000'000 : 6'000'000;
  }
  const RateStats all = rate_over_window(r.segment(), 1001, 10 * shm::kNsPerSecond);
  EXPECT_EQ(all.periods, 1000U);
  EXPECT_DOUBLE_EQ(all.period_mean_ns, 5e6);
  EXPECT_DOUBLE_EQ(all.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(all.period_min_ns, 4e6);
  EXPECT_DOUBLE_EQ(all.period_max_ns, 6e6);
  EXPECT_NEAR(all.period_stddev_ns, 1e6, 1e-3);
  // A 1 s window holds the last 200 periods (1 s exactly: the edge at -1 s is included).
  const RateStats one = rate_over_window(r.segment(), 1001, shm::kNsPerSecond);
  EXPECT_EQ(one.periods, 200U);
  // No samples: no figure rather than a fake one.
  EXPECT_EQ(rate_over_window(r.segment(), 0, shm::kNsPerSecond).periods, 0U);
}

// The walk stops at the ring's capacity (older slots are overwritten) and at a lapped slot.
TEST(CubestatCore, RateWindowStaysInsideTheRing) {
  const std::string name = unique_name("core_ring");
  shm::SegmentWriter w = FixedSegment::create(name, kHour);
  const shm::SegmentReader r = shm::SegmentReader::open(name);
  for (uint64_t seq = 1; seq <= 5000; ++seq) w.publish(fixed_state(seq, static_cast<int64_t>(seq) * kGrid));
  const RateStats s = rate_over_window(r.segment(), 5000, 3600 * shm::kNsPerSecond);
  EXPECT_EQ(s.periods, shm::kRingCapacity - 1);
  EXPECT_DOUBLE_EQ(s.period_mean_ns, 5e6);
}

// The 80-column table's status: the set letters only.
TEST(CubestatCore, StatusSetLettersOnlyTheSetBits) {
  EXPECT_EQ(status_set_letters(0), "-");
  EXPECT_EQ(status_set_letters(kHealthy), "V12");
  EXPECT_EQ(status_set_letters(kHealthy | shm::kDriveFresh), "V12M");
  EXPECT_EQ(status_set_letters(shm::kBusError | shm::kEdgeMissed), "BE");
  EXPECT_EQ(status_set_letters(shm::kValid | 0x4000), "V+") << "a bit without a letter is not silent";
}

TEST(CubestatCore, StatusLettersOnePositionPerBit) {
  EXPECT_EQ(status_letters(0), "..............");
  EXPECT_EQ(status_column(kHealthy), "V12........... 0x0007");
  EXPECT_EQ(status_column(shm::kBusError | shm::kEdgeMissed | shm::kDeadlineMissed), ".......B.E.D.. 0x0a80");
  EXPECT_EQ(status_letters(0x3fff), "V12SOXIBREWDMH");
  EXPECT_EQ(status_column(shm::kValid | shm::kDriveFresh | shm::kBrakeHolding), "V...........MH 0x3001");
  EXPECT_EQ(status_column(0x4000), ".............. 0x4000") << "a bit without a letter still shows in the mask";
}

TEST(CubestatCore, SparklineMapsMinToLowestAndMaxToHighestBlock) {
  const Sparkline s = sparkline({0.0, 1.0, 0.5, NAN});
  EXPECT_EQ(s.text, "\u2581\u2588\u2585 ");
  EXPECT_DOUBLE_EQ(s.lo, 0.0);
  EXPECT_DOUBLE_EQ(s.hi, 1.0);
  EXPECT_EQ(sparkline({2.0, 2.0}).text, "\u2584\u2584") << "flat: the middle block";
}

TEST(CubestatCore, PhiSparklineAveragesRingSamplesIntoColumns) {
  const std::string name = unique_name("core_spark");
  shm::SegmentWriter w = FixedSegment::create(name, kHour);
  const shm::SegmentReader r = shm::SegmentReader::open(name);
  for (uint64_t seq = 1; seq <= 100; ++seq) {
    shm::State st = fixed_state(seq, static_cast<int64_t>(seq) * kGrid);
    st.phi = seq <= 50 ? -0.1 : 0.3;  // a step half way
    w.publish(st);
  }
  const Sparkline s = phi_sparkline(r.segment(), 100, 100, 4);
  EXPECT_EQ(s.samples, 100U);
  EXPECT_EQ(s.text, "\u2581\u2581\u2588\u2588");
  EXPECT_DOUBLE_EQ(s.lo, -0.1);
  EXPECT_DOUBLE_EQ(s.hi, 0.3);
}

}  // namespace
}  // namespace cubed::cubestat::test
