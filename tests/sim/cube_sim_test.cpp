// The simulator as a SampleSource: independent die clocks, values at each die's conversion
// instant, determinism, and no allocation in latest().
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>

#include "alloc_counter.hpp"
#include "sim/cube_sim.hpp"
#include "sim/scenario.hpp"

namespace cubed::sim {
namespace {

using lsm9ds0::Die;
constexpr int64_t kPeriodNs = 5'000'000;
constexpr int64_t kStartNs = 5'000'000'000;  // > 2³² ns: 32-bit time bugs would show
constexpr double kAccelOdr = 200.0;
constexpr double kGyroOdr = 190.0;

std::unique_ptr<CubeSimulator> make_sim(const SensorModelParams& sensors, const char* scenario = "fall:5") {
  PlantParams plant;
  const Plant scratch(plant);
  return std::make_unique<CubeSimulator>(plant, sensors, parse_scenario(scenario, scratch, sensors.seed));
}

double odr(Die die) { return die == Die::accel ? kAccelOdr : kGyroOdr; }

TEST(CubeSimulator, SensorOneAccelConvertsExactlyAtTheEdges) {
  auto sim = make_sim(SensorModelParams{});
  sim->anchor(kStartNs);
  uint64_t previous = 0;
  for (int64_t k = 1; k <= 2000; ++k) {
    const int64_t edge = kStartNs + k * kPeriodNs;
    // Read a little after the edge, as the loop does.
    const auto r = sim->latest(0, Die::accel, edge + 150'000, kAccelOdr);
    EXPECT_EQ(sim->conversion_time_ns(0, Die::accel, r.sample_index), edge);
    if (k > 1) {
      EXPECT_EQ(r.sample_index, previous + 1) << "one conversion per edge";
    }
    previous = r.sample_index;
  }
  EXPECT_EQ(sim->die_period_ns(0, Die::accel), 5e6);
}

TEST(CubeSimulator, OtherDiesRunOnTheirOwnClocks) {
  SensorModelParams p;
  p.seed = 7;
  auto sim = make_sim(p);
  sim->anchor(kStartNs);
  struct Die_ {
    unsigned sensor;
    Die die;
  };
  const Die_ dies[] = {{0, Die::gyro}, {1, Die::accel}, {1, Die::gyro}};
  std::array<uint64_t, 3> first{}, last{};
  const int64_t edges = 4000;  // 20 s
  for (int64_t k = 1; k <= edges; ++k) {
    const int64_t now = kStartNs + k * kPeriodNs;
    for (std::size_t d = 0; d < 3; ++d) {
      const auto r = sim->latest(dies[d].sensor, dies[d].die, now, odr(dies[d].die));
      if (k == 1) {
        first[d] = r.sample_index;
      }
      last[d] = r.sample_index;
      if (r.sample_index > 0) {
        // The newest conversion is at or before the read and less than one die period old.
        const int64_t t = sim->conversion_time_ns(dies[d].sensor, dies[d].die, r.sample_index);
        EXPECT_LE(t, now);
        EXPECT_GT(t, now - static_cast<int64_t>(std::ceil(sim->die_period_ns(dies[d].sensor, dies[d].die))));
      }
    }
  }
  std::array<double, 3> rate_error{};
  for (std::size_t d = 0; d < 3; ++d) {
    const double period = sim->die_period_ns(dies[d].sensor, dies[d].die);
    rate_error[d] = 1e9 / period / odr(dies[d].die) - 1.0;
    EXPECT_LE(std::abs(rate_error[d]), p.clock_error_max + 1e-12);
    // The counted conversions match the die's own rate, not the nominal ODR.
    const double expected = static_cast<double>(edges - 1) * kPeriodNs / period;
    EXPECT_NEAR(static_cast<double>(last[d] - first[d]), expected, 1.0);
  }
  // Independent draws: not all equal, and not all zero.
  EXPECT_NE(rate_error[0], rate_error[2]);
  EXPECT_GT(std::abs(rate_error[1]), 1e-6);
  // Sensor 2's 200 Hz accelerometer drifts against the 200 Hz edges by its error: over 20 s
  // at 0.1–0.3 % that is several conversions gained or lost.
  EXPECT_NE(last[1] - first[1], static_cast<uint64_t>(edges - 1));
}

TEST(CubeSimulator, SensorTwoAccelSampleAgeAtTheEdgeSweepsAWholePeriod) {
  // Reading all dies at one edge does not give simultaneous samples: a die running 0.1–0.3 %
  // off the edge rate beats against it every 1/(200 Hz·error) = 1.7–5 s, so over 20 s the
  // age of its newest conversion at the edge takes every value in [0, 5 ms).
  SensorModelParams p;
  p.seed = 1;
  auto sim = make_sim(p, "balance");
  sim->anchor(kStartNs);
  const double rate_error = 1e9 / sim->die_period_ns(1, Die::accel) / kAccelOdr - 1.0;
  ASSERT_GT(std::abs(rate_error), 0.001) << "precondition on this seed's draw";
  int64_t age_min = INT64_MAX, age_max = 0;
  for (int64_t k = 1; k <= 4000; ++k) {
    const int64_t edge = kStartNs + k * kPeriodNs;
    const auto r = sim->latest(1, Die::accel, edge, kAccelOdr);
    const int64_t age = edge - sim->conversion_time_ns(1, Die::accel, r.sample_index);
    age_min = std::min(age_min, age);
    age_max = std::max(age_max, age);
  }
  EXPECT_LT(age_min, 100'000);
  EXPECT_GT(age_max, 4'900'000);
  EXPECT_LE(age_max, static_cast<int64_t>(sim->die_period_ns(1, Die::accel)) + 1);
}

TEST(CubeSimulator, AReadingIsThePlantAtThatDiesConversionInstant) {
  auto sim = make_sim(SensorModelParams::ideal(), "fall:5");
  sim->anchor(kStartNs);
  int compared = 0;
  for (int64_t k = 1; k <= 120; ++k) {  // 0.6 s: the cube falls fast near the floor
    const int64_t edge = kStartNs + k * kPeriodNs;
    const auto g = sim->latest(1, Die::gyro, edge, kGyroOdr);
    if (g.sample_index == 0) {
      continue;
    }
    const int64_t t_conv = sim->conversion_time_ns(1, Die::gyro, g.sample_index);
    const Truth at_conversion = sim->truth_at(t_conv);
    // Past ±245 dps (the fall ends at ~5 rad/s) the register saturates.
    const double expected_lsb = std::clamp(-at_conversion.phi_dot * 180.0 / std::numbers::pi / 8.75e-3, -32768.0, 32767.0);
    EXPECT_NEAR(g.xyz[2], expected_lsb, 0.5 + 1e-9) << "edge " << k;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(CubeSimulator, SameSeedSameReadingsWhateverTheCallPattern) {
  SensorModelParams p;
  p.seed = 11;
  auto a = make_sim(p, "balance");
  auto b = make_sim(p, "balance");
  a->anchor(kStartNs);
  b->anchor(kStartNs);
  for (int64_t k = 1; k <= 1000; ++k) {
    const int64_t edge = kStartNs + k * kPeriodNs;
    // a reads every die at every edge; b only every third edge, and in another order.
    std::array<lsm9ds0::DieReading, 4> ra{};
    for (unsigned s = 0; s < 2; ++s) {
      ra[2 * s] = a->latest(s, Die::accel, edge, kAccelOdr);
      ra[2 * s + 1] = a->latest(s, Die::gyro, edge, kGyroOdr);
    }
    if (k % 3 == 0) {
      for (int s = 1; s >= 0; --s) {
        const auto g = b->latest(static_cast<unsigned>(s), Die::gyro, edge, kGyroOdr);
        const auto acc = b->latest(static_cast<unsigned>(s), Die::accel, edge, kAccelOdr);
        EXPECT_EQ(g.sample_index, ra[2 * s + 1].sample_index);
        EXPECT_EQ(acc.sample_index, ra[2 * s].sample_index);
        for (int i = 0; i < 3; ++i) {
          EXPECT_EQ(g.xyz[i], ra[2 * s + 1].xyz[i]);
          EXPECT_EQ(acc.xyz[i], ra[2 * s].xyz[i]);
        }
      }
    }
  }
  EXPECT_EQ(a->truth_at(kStartNs + 1000 * kPeriodNs).phi, b->truth_at(kStartNs + 1000 * kPeriodNs).phi);
}

TEST(CubeSimulator, LatestDoesNotAllocate) {
  auto sim = make_sim(SensorModelParams{}, "jumpup");
  sim->anchor(kStartNs);
  // Warm up: every die has converted and its clock is running.
  for (int64_t k = 1; k <= 10; ++k) {
    for (unsigned s = 0; s < 2; ++s) {
      sim->latest(s, Die::accel, kStartNs + k * kPeriodNs, kAccelOdr);
      sim->latest(s, Die::gyro, kStartNs + k * kPeriodNs, kGyroOdr);
    }
  }
  cubed::test::reset_allocation_counts();
  cubed::test::count_allocations_on_this_thread(true);
  uint64_t sum = 0;
  for (int64_t k = 11; k <= 1000; ++k) {
    for (unsigned s = 0; s < 2; ++s) {
      sum += sim->latest(s, Die::accel, kStartNs + k * kPeriodNs, kAccelOdr).sample_index;
      sum += sim->latest(s, Die::gyro, kStartNs + k * kPeriodNs, kGyroOdr).sample_index;
    }
    sim->set_motor_torque(0.0);
    sim->apply_impulse(0.0);
  }
  cubed::test::count_allocations_on_this_thread(false);
  EXPECT_EQ(cubed::test::allocation_counts().total_allocations(), 0u);
  EXPECT_GT(sum, 0u);
}

TEST(CubeSimulator, FirstCallAnchorsTimeZeroAndPoweredDownDiesHold) {
  auto sim = make_sim(SensorModelParams::ideal(), "static:-30");
  const int64_t t0 = 123'456'789'012'345;  // an arbitrary CLOCK_MONOTONIC value
  EXPECT_FALSE(sim->anchored());
  const auto r0 = sim->latest(0, Die::accel, t0, kAccelOdr);
  EXPECT_TRUE(sim->anchored());
  EXPECT_EQ(sim->anchor_ns(), t0);
  EXPECT_EQ(r0.sample_index, 1u);
  EXPECT_EQ(sim->conversion_time_ns(0, Die::accel, 1), t0);
  // Held at −30°: f_x = −g·sin(−30°)·cos Θ = +499.83 mg; chip x inverted: −8193.9 → −8194.
  EXPECT_EQ(r0.xyz[0], -8194);
  const Truth truth = sim->truth_at(t0 + 100 * kPeriodNs);
  EXPECT_NEAR(truth.phi, -30.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(truth.theta, 1.5 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(truth.t_ns, t0 + 100 * kPeriodNs);
  // Powered down (ODR 0): the registers keep the last conversion.
  const auto before = sim->latest(1, Die::gyro, t0 + 10 * kPeriodNs, kGyroOdr);
  const auto held = sim->latest(1, Die::gyro, t0 + 50 * kPeriodNs, 0.0);
  EXPECT_EQ(held.sample_index, before.sample_index);
}

}  // namespace
}  // namespace cubed::sim
