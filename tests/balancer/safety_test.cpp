// The safety logic against a state segment written by the test: stale, invalid and
// implausible states turn the motor off, and it stays off without a new start command.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/segment_error.hpp>

#include "loop_on_segment.hpp"
#include "sim_actuator.hpp"

namespace cubed::test {
namespace {

using balancer::FaultReason;
using balancer::Mode;

class Safety : public LoopOnSegment {
 protected:
  Safety() : LoopOnSegment("safety") {}
  // Upright, balancing: the motor is on.
  void balance() {
    publish(0.01, 0.0, shm::kValid);
    requests_.start = true;
    loop_.cycle();
    ASSERT_EQ(loop_.mode(), Mode::balance) << balancer::to_string(loop_.reason());
    ASSERT_TRUE(actuator_.enabled);
  }
};

// The writer (this process) lives: no sample within 2 periods is a late sample. The output
// is held for max_late_periods more periods, then the motor goes off: stale.
TEST_F(Safety, ALateSampleIsHeldForMaxLatePeriodsThenTheStaleStateTurnsTheMotorOff) {
  balance();
  publish(0.02, 0.0, shm::kValid);
  loop_.cycle();
  const double held = actuator_.torque_nm;
  ASSERT_NE(held, 0.0);
  const int64_t last = shm::monotonic_ns();
  const uint32_t late = config_.limits.max_late_periods;
  ASSERT_EQ(late, 3u) << "the shipped default";
  for (uint32_t i = 0; i < late; ++i) {
    loop_.cycle();  // each wait ends one period later: 2, 3, 4 periods after the last sample
    EXPECT_TRUE(actuator_.enabled) << "late period " << i + 1;
    EXPECT_EQ(actuator_.torque_nm, held) << "the last command is held";
    EXPECT_EQ(loop_.mode(), Mode::balance);
    EXPECT_NE(loop_.status().flags & shm::kControllerHolding, 0u);
  }
  loop_.cycle();
  const int64_t took = shm::monotonic_ns() - last;
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::fault);
  EXPECT_EQ(loop_.reason(), FaultReason::stale_state);
  EXPECT_EQ(loop_.status().held_cycles, late);
  EXPECT_EQ(loop_.status().writer_lost, 0u);
  EXPECT_GE(took, (2 + int64_t{late}) * kPeriod - kPeriod) << "declared stale before its time";
  EXPECT_LE(took, (2 + int64_t{late}) * kPeriod + 20'000'000) << "the waits overran their deadlines badly";
}

TEST_F(Safety, ALateSampleThatComesIsActedOnAndCounted) {
  balance();
  loop_.cycle();  // late: held
  ASSERT_TRUE(actuator_.enabled);
  publish(0.01, 0.0, shm::kValid);
  loop_.cycle();
  EXPECT_TRUE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::balance);
  EXPECT_EQ(loop_.status().late_samples, 1u);
  EXPECT_EQ(loop_.status().flags & shm::kControllerHolding, 0u);
  EXPECT_GE(loop_.status().longest_gap_ns, 2 * kPeriod);
}

// A writer that marked its segment stopped is gone: the motor goes off at the 2-period
// deadline, no late allowance.
TEST_F(Safety, AStoppedWriterTurnsTheMotorOffWithinTwoPeriods) {
  balance();
  const int64_t last = shm::monotonic_ns();
  writer_.mark_stopped();
  loop_.cycle();
  const int64_t took = shm::monotonic_ns() - last;
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::fault);
  EXPECT_EQ(loop_.reason(), FaultReason::writer_lost);
  EXPECT_EQ(loop_.status().writer_lost, 1u);
  EXPECT_NE(loop_.status().flags & shm::kControllerWriterLost, 0u);
  EXPECT_STREQ(loop_.status().mode_text, "fault");
  EXPECT_LE(took, 2 * kPeriod + 20'000'000) << "the wait overran its 2-period deadline badly";
  EXPECT_GE(took, kPeriod) << "declared lost before 2 periods had passed";
}

TEST_F(Safety, ZeroLatePeriodsFaultsAtTheFirstDeadline) {
  config_.limits.max_late_periods = 0;
  balancer::BalancerLoop strict(config_, reader_, actuator_, requests_);
  publish(0.01, 0.0, shm::kValid);
  requests_.start = true;
  strict.cycle();
  ASSERT_EQ(strict.mode(), Mode::balance);
  strict.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(strict.reason(), FaultReason::stale_state);
}

TEST_F(Safety, InvalidStateTurnsTheMotorOffAfterTheRideThrough) {
  balance();
  publish(0.05, 0.1, shm::kValid);
  loop_.cycle();
  const double held = actuator_.torque_nm;
  ASSERT_NE(held, 0.0);
  const uint32_t ride = config_.limits.max_rejected_samples;
  ASSERT_EQ(ride, 2u) << "the shipped default";
  for (uint32_t i = 0; i < ride; ++i) {
    publish(-0.08, 0.0, shm::kWarmingUp);  // kValid clear: its phi must not be acted on
    loop_.cycle();
    EXPECT_TRUE(actuator_.enabled) << "rejected sample " << i + 1 << " of " << ride << " is ridden through";
    EXPECT_EQ(actuator_.torque_nm, held) << "the last good command is held";
    EXPECT_EQ(loop_.mode(), Mode::balance);
  }
  publish(0.01, 0.0, shm::kWarmingUp);
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::invalid_state);
}

// The wheel checks do not pause for a ride-through: a stale wheel report faults at once.
TEST_F(Safety, ARideThroughStillFaultsOnABadWheel) {
  balance();
  actuator_.wheel_ok = false;
  publish(0.01, 0.0, shm::kWarmingUp);  // rejected: would be ridden through with a good wheel
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::wheel_report_stale);
}

TEST_F(Safety, AGoodSampleEndsARideThroughAndZeroRidesNone) {
  balance();
  for (int round = 0; round < 5; ++round) {  // bad, bad, good, ... never three in a row
    publish(0.01, 0.0, shm::kWarmingUp);
    loop_.cycle();
    publish(0.01, 0.0, shm::kWarmingUp);
    loop_.cycle();
    publish(0.01, 0.0, shm::kValid);
    loop_.cycle();
    ASSERT_TRUE(actuator_.enabled) << "round " << round;
  }
  config_.limits.max_rejected_samples = 0;
  balancer::BalancerLoop strict(config_, reader_, actuator_, requests_);
  publish(0.01, 0.0, shm::kValid);
  requests_.start = true;
  strict.cycle();
  ASSERT_EQ(strict.mode(), Mode::balance);
  publish(0.01, 0.0, shm::kValid | shm::kImplausible);
  strict.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(strict.reason(), FaultReason::implausible_state);
}

TEST_F(Safety, ImplausibleStatesTurnTheMotorOff) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    double phi, phi_dot;
    uint32_t status;
  };
  for (const Case c : {Case{0.01, 0.0, shm::kValid | shm::kImplausible}, Case{nan, 0.0, shm::kValid},
                       Case{0.01, nan, shm::kValid}, Case{0.01, 50.0, shm::kValid}, Case{2.0, 0.0, shm::kValid}}) {
    balance();
    for (uint32_t i = 0; i <= config_.limits.max_rejected_samples; ++i) {  // the ride-through, then the fault
      publish(c.phi, c.phi_dot, c.status);
      loop_.cycle();
    }
    EXPECT_FALSE(actuator_.enabled) << "phi " << c.phi << " phi_dot " << c.phi_dot << " status " << c.status;
    EXPECT_EQ(loop_.reason(), FaultReason::implausible_state);
  }
}

TEST_F(Safety, TiltBeyondTheLimitTurnsTheMotorOff) {
  balance();
  publish(20.0 * M_PI / 180.0, 0.0, shm::kValid);
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::tilt_limit);
}

TEST_F(Safety, AFaultStaysOffUntilANewStartCommand) {
  balance();
  for (uint32_t i = 0; i <= config_.limits.max_rejected_samples; ++i) {
    publish(0.01, 0.0, shm::kValid | shm::kImplausible);
    loop_.cycle();
  }
  ASSERT_FALSE(actuator_.enabled);
  for (int i = 0; i < 20; ++i) {  // good samples again: still off
    publish(0.01, 0.0, shm::kValid);
    loop_.cycle();
    EXPECT_FALSE(actuator_.enabled);
  }
  publish(0.01, 0.0, shm::kValid);
  requests_.start = true;
  loop_.cycle();
  EXPECT_TRUE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::balance);
}

TEST_F(Safety, StartInAPoseThatIsNeitherAFaceNorUprightIsRefused) {
  publish(25.0 * M_PI / 180.0, 0.0, shm::kValid);
  requests_.start = true;
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::start_refused);
}

TEST_F(Safety, StopRequestAndTerminateTurnTheMotorOff) {
  balance();
  requests_.stop = true;
  publish(0.01, 0.0, shm::kValid);
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::idle);
  balance();
  requests_.terminate = true;
  publish(0.01, 0.0, shm::kValid);
  EXPECT_FALSE(loop_.cycle());
  EXPECT_FALSE(actuator_.enabled);
}

TEST_F(Safety, AWheelFasterThanItsLimitTurnsTheMotorOff) {
  balance();
  actuator_.wheel_rad_s = config_.limits.max_wheel_speed_rad_s * 1.01;
  publish(0.01, 0.0, shm::kValid);
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::wheel_speed_limit);
}

// A refused write leaves the device's state unknown: the loop faults and disables at once.
TEST_F(Safety, ARefusedActuatorWriteFaultsAndDisables) {
  balance();
  actuator_.apply_ok = false;
  publish(0.01, 0.0, shm::kValid);
  loop_.cycle();
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.mode(), Mode::fault);
  EXPECT_EQ(loop_.reason(), FaultReason::actuator_error);
  EXPECT_EQ(loop_.status().flags & shm::kControllerMotorEnabled, 0U);
}

// The controller status shows the brake the actuator set, not the one the mode asked for: with
// brake_safe engaged, idle and a fault show it engaged, balancing released.
TEST_F(Safety, TheStatusShowsTheBrakeTheActuatorSet) {
  actuator_.brake_safe_engaged = true;
  publish(0.01, 0.0, shm::kValid);
  loop_.cycle();
  ASSERT_EQ(loop_.mode(), Mode::idle);
  EXPECT_NE(loop_.status().flags & shm::kControllerBrakeOn, 0U) << "idle, brake_safe engaged";
  balance();
  EXPECT_EQ(loop_.status().flags & shm::kControllerBrakeOn, 0U) << "balancing";
  publish(20.0 * M_PI / 180.0, 0.0, shm::kValid);
  loop_.cycle();
  ASSERT_EQ(loop_.mode(), Mode::fault);
  EXPECT_NE(loop_.status().flags & shm::kControllerBrakeOn, 0U) << "fault, brake_safe engaged";
}

TEST(MotorOffGuard, DisablesOnScopeExitByException) {
  RecordingActuator a;
  a.enabled = true;
  try {
    balancer::MotorOffGuard guard(a);
    throw std::runtime_error("an error path");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(a.enabled);
}

TEST(SecondInstance, IsRefusedByTheCommandChannelsLock) {
  const std::string name = unique_name("second");
  balancer::SimActuator first(name + ".command", name + ".motor", 5'000'000);
  try {
    balancer::SimActuator second(name + ".command", name + ".motor", 5'000'000);
    FAIL() << "a second balancer got the command channel";
  } catch (const shm::SegmentError& e) {
    EXPECT_NE(std::string(e.what()).find("live writer (pid " + std::to_string(::getpid())), std::string::npos)
        << e.what();
  }
}

// The simulated driver's watchdog: a balancer that stops commanding (kill -9) leaves the motor off.
TEST(DriverWatchdog, TurnsTheMotorOffWhenCommandsStop) {
  const std::string name = unique_name("watchdog");
  SimCube cube(name, "external:0");
  auto actuator = std::make_unique<balancer::SimActuator>(name + ".command", name + ".motor", 5'000'000);
  int64_t t = shm::monotonic_ns();
  for (int i = 0; i < 50 && cube.driver().watchdog() != shm::DriverWatchdog::ok; ++i) {
    actuator->apply({true, 0.1, false}, Mode::balance, FaultReason::none, t);
    cube.step(t);
    std::this_thread::sleep_for(std::chrono::milliseconds(25));  // the helper opens the channel
    t = shm::monotonic_ns();
  }
  actuator->apply({true, 0.1, false}, Mode::balance, FaultReason::none, t);
  cube.driver().update(t + 1'000'000);
  ASSERT_EQ(cube.driver().watchdog(), shm::DriverWatchdog::ok);
  EXPECT_TRUE(cube.driver().motor_enabled());
  cube.driver().update(t + 10'000'000);  // exactly 2 periods: still fresh
  EXPECT_TRUE(cube.driver().motor_enabled());
  cube.driver().update(t + 10'000'001);  // older than 2 periods: off
  EXPECT_FALSE(cube.driver().motor_enabled());
  EXPECT_EQ(cube.driver().watchdog(), shm::DriverWatchdog::stale);
  actuator.reset();  // the balancer exits: channel stopped
  cube.driver().update(t + 20'000'000);
  EXPECT_FALSE(cube.driver().motor_enabled());
}

}  // namespace
}  // namespace cubed::test

namespace cubed::test {
namespace {

// The mode machine alone, driven through a jump: the brake phase sits out samples the
// brake's jolt makes invalid, but never a stale state, and balances only on a valid one.
using Jump = MachineOnClock;

TEST_F(Jump, BrakeSitsOutInvalidSamplesAndBalancesOnAValidOne) {
  to_brake();
  auto out = step(-30.0, shm::kSaturated | shm::kImplausible, 0.0);
  EXPECT_EQ(machine_.mode(), Mode::brake);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_TRUE(out.brake);
  out = step(-5.0, shm::kSaturated, 0.0);  // inside the catch angle, but not valid: still no torque
  EXPECT_EQ(machine_.mode(), Mode::brake);
  EXPECT_FALSE(out.motor_enabled);
  out = step(-5.0, shm::kValid, 0.0);
  EXPECT_EQ(machine_.mode(), Mode::balance);
  EXPECT_TRUE(out.motor_enabled);
  EXPECT_FALSE(out.brake);
}

TEST_F(Jump, BrakeFaultsOnAStaleState) {
  to_brake();
  step(-30.0, shm::kValid, 0.0, /*fresh=*/false);
  EXPECT_EQ(machine_.mode(), Mode::fault);
  EXPECT_EQ(machine_.reason(), FaultReason::stale_state);
}

TEST_F(Jump, BrakeFaultsWhenSamplesStayInvalidPastItsTimeout) {
  to_brake();
  int steps = 0;
  for (; steps < 400 && machine_.mode() == Mode::brake; ++steps) step(-30.0, shm::kImplausible, 0.0);
  EXPECT_EQ(machine_.mode(), Mode::fault) << "invalid samples for longer than brake_timeout_s";
  EXPECT_GE(steps, 195) << "faulted before brake_timeout_s (1 s = 200 samples)";
}

}  // namespace
}  // namespace cubed::test
