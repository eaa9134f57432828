// The segment's status word from the estimate and the burst: the last line of defence before a
// sample is published as valid.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <cubed/shm/layout.hpp>

#include "pipeline/state_status.hpp"

namespace cubed::pipeline {
namespace {

lsm9ds0::BurstResult good_burst() {
  lsm9ds0::BurstResult burst;
  burst.sensor[0].ok = burst.sensor[1].ok = true;
  return burst;
}

estimator::Output valid_estimate() {
  estimator::Output e;
  e.status = estimator::status::valid | estimator::status::sensor1_ok | estimator::status::sensor2_ok;
  return e;
}

TEST(StateStatus, AValidFiniteEstimateOfAGoodBurstIsValid) {
  EXPECT_TRUE(state_status(valid_estimate(), good_burst(), CycleFlags{}) & shm::kValid);
}

TEST(StateStatus, ANonFiniteValueIsNeverValidWhateverTheEstimatorSays) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  double estimator::Output::*fields[] = {&estimator::Output::phi, &estimator::Output::phi_dot,
                                         &estimator::Output::phi_ddot, &estimator::Output::theta};
  for (double estimator::Output::*field : fields) {
    for (double bad : {nan, inf, -inf}) {
      estimator::Output e = valid_estimate();
      e.*field = bad;
      EXPECT_FALSE(state_status(e, good_burst(), CycleFlags{}) & shm::kValid);
    }
  }
}

}  // namespace
}  // namespace cubed::pipeline
