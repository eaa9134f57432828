// Lost-edge arithmetic: a gap of k periods is k − 1 edges between, minus those drained.
#include "hw/edge_gap.hpp"

#include <gtest/gtest.h>

namespace cubed::hw {
namespace {

constexpr int64_t kP = 5'000'000;

TEST(EdgeGap, LostEdgesFromTimestampGaps) {
  EXPECT_EQ(lost_edges(0, kP, 0, kP), 0u);                     // consecutive
  EXPECT_EQ(lost_edges(0, kP + kP / 10, 0, kP), 0u);           // 10 % jitter is not a loss
  EXPECT_EQ(lost_edges(0, 3 * kP, 0, kP), 2u);                 // two missing
  EXPECT_EQ(lost_edges(0, 3 * kP, 2, kP), 0u);                 // ... both were drained
  EXPECT_EQ(lost_edges(0, 3 * kP, 1, kP), 1u);
  EXPECT_EQ(lost_edges(0, 20 * kP - kP / 5, 15, kP), 4u);      // queue of 16 overflowed
  // Past 2^32 ns (cactusdynamics/cactus-rt#148: 32-bit latency arithmetic).
  const int64_t t = int64_t{5} << 32;
  EXPECT_EQ(lost_edges(t, t + 4 * kP, 0, kP), 3u);
  EXPECT_EQ(lost_edges(t, t - kP, 0, kP), 0u) << "time never runs backwards: no count";
  EXPECT_EQ(lost_edges(0, 3 * kP, 0, 0), 0u) << "period unknown: no count";
}

}  // namespace
}  // namespace cubed::hw
