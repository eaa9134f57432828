// Mode::model runs in the loop like the other modes: Estimator::update(input, drive) must not
// allocate, also through bad samples, restarts and cycles without the drive inputs. Counted on
// this thread by the shared counter (tests/support), in its own executable.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "estimator/estimator.hpp"
#include "id_experiment.hpp"
#include "pipeline/estimator_input.hpp"

namespace {

using namespace cubed;

TEST(ModelModeNoAlloc, UpdateAllocatesNothing) {
  sim::PlantParams plant;
  // Noise and clocks, no chip errors: the calibration is the mounting's signs.
  sim::SensorModelParams sensors;
  sensors.accel_bias_sigma_mg = sensors.gyro_bias_sigma_dps = 0;
  estimator::Calibration cal;
  for (std::size_t c = 0; c < 2; ++c) {
    auto& chip = sensors.chips[c];
    chip.accel_offset_mg = chip.accel_gain_error = chip.gyro_zero_rate_dps = chip.gyro_gain_error = {0, 0, 0};
    for (std::size_t a = 0; a < 3; ++a) {
      cal.sensor[c].accel.axis[a].sign = cal.sensor[c].gyro.axis[a].sign = sensors.chips[c].axis_sign[a];
    }
  }
  const auto rows = cubeid::testing::run_experiment(plant, sensors, 5'000'000, 5.0, 2);
  // Inputs prepared first, bad ones included, so every branch of the model path runs.
  std::vector<std::pair<estimator::Input, estimator::DriveInput>> inputs;
  for (const auto& r : rows) {
    pipeline::RawRegisters raw{};
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        raw[s][a] = r.raw.accel[s][a];
        raw[s][3 + a] = r.raw.gyro[s][a];
      }
    }
    inputs.emplace_back(pipeline::estimator_input(pipeline::burst_from_raw(raw), r.raw.t_ns),
                        estimator::DriveInput{true, r.truth.wheel_speed, r.torque_nm});
  }
  inputs[200].first.sensor[0].accel_mps2[0] += 3.0;  // implausible
  for (std::size_t k = 300; k < 320; ++k) inputs[k].first.sensor[1].ok = false;  // restart
  for (std::size_t k = 500; k < 520; ++k) inputs[k].second.valid = false;       // no drive
  inputs[600].first.edge_time_ns += 15'000'000;                                // irregular dt

  estimator::Params p;
  p.mode = estimator::Mode::model;
  estimator::Estimator est(p, cal);
  test::reset_allocation_counts();
  test::count_allocations_on_this_thread(true);
  int* volatile probe = new int(1);  // the counter does see allocations
  delete probe;
  test::count_allocations_on_this_thread(false);
  ASSERT_EQ(test::allocation_counts().operator_new, 1u);

  uint32_t seen = 0;
  test::reset_allocation_counts();
  test::count_allocations_on_this_thread(true);
  for (const auto& [in, drive] : inputs) seen |= est.update(in, drive).status;
  test::count_allocations_on_this_thread(false);
  EXPECT_EQ(test::allocation_counts().total_allocations(), 0u);
  // The run went through valid, implausible, stale and warming-up cycles.
  EXPECT_NE(seen & estimator::status::valid, 0u);
  EXPECT_NE(seen & estimator::status::implausible, 0u);
  EXPECT_NE(seen & estimator::status::stale, 0u);
  EXPECT_NE(seen & estimator::status::warming_up, 0u);
}

}  // namespace
