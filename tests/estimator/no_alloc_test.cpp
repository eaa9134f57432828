// update() must not allocate: counted on this thread by the shared counter (tests/support).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "alloc_counter.hpp"
#include "estimator/estimator.hpp"
#include "synthetic_cube.hpp"

namespace cubed::estimator {
namespace {

void run_without_allocating(Mode mode) {
  Params p;
  p.mode = mode;
  Estimator e(p, Calibration{});
  test::SyntheticImus imus(p, {p.accel_noise_mps2, p.gyro_noise_rad_s});
  const test::BalancingMotion motion;
  // Inputs prepared first, including bad ones, so every branch of update() runs.
  std::vector<Input> inputs;
  for (int k = 0; k < 600; ++k) inputs.push_back(imus.read(motion.at(k * 0.005), k * test::period_ns));
  inputs[200].sensor[0].accel_mps2[0] += 3.0;        // implausible
  inputs[201].sensor[1].gyro_rad_s[1] = std::nan(""); // non-finite
  inputs[202].sensor[0].accel_fresh = false;         // stale
  for (int k = 300; k < 320; ++k) inputs[k].sensor[1].ok = false;  // restart
  inputs[400].edge_time_ns += 3 * test::period_ns;   // irregular dt

  // Probe: the counter does see allocations.
  cubed::test::reset_allocation_counts();
  cubed::test::count_allocations_on_this_thread(true);
  int* volatile probe = new int(1);  // volatile: the new/delete pair may not be elided
  delete probe;
  cubed::test::count_allocations_on_this_thread(false);
  ASSERT_EQ(cubed::test::allocation_counts().operator_new, 1u);

  uint32_t seen = 0;
  cubed::test::reset_allocation_counts();
  cubed::test::count_allocations_on_this_thread(true);
  for (const Input& in : inputs) seen |= e.update(in).status;
  cubed::test::count_allocations_on_this_thread(false);
  EXPECT_EQ(cubed::test::allocation_counts().total_allocations(), 0u);
  EXPECT_TRUE(seen & status::valid);
  EXPECT_TRUE(seen & status::implausible);
  EXPECT_TRUE(seen & status::stale);
  EXPECT_TRUE(seen & status::warming_up);
}

TEST(NoAllocation, FusedUpdate) { run_without_allocating(Mode::fused); }
TEST(NoAllocation, BaselineUpdate) { run_without_allocating(Mode::baseline); }

}  // namespace
}  // namespace cubed::estimator
