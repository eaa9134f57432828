// The operator's commands as the balancer's cycle sees them (the signal handlers' atomics):
// a stop always wins over a start, whether the start is still waiting for a usable sample or
// arrives in the same cycle; a fault cancels a waiting start; a start after the stop works.
// The mode machine alone: a writer found gone while braking faults at once.
#include <gtest/gtest.h>

#include <ostream>

#include <cubed/shm/controller_status.hpp>

#include "loop_on_segment.hpp"

namespace cubed::balancer {
// Names in a failure message, not bytes.
void PrintTo(Mode m, std::ostream* os) { *os << to_string(m); }
void PrintTo(FaultReason r, std::ostream* os) { *os << to_string(r); }
}  // namespace cubed::balancer

namespace cubed::test {
namespace {

using balancer::FaultReason;
using balancer::Mode;

class Operator : public LoopOnSegment {
 protected:
  Operator() : LoopOnSegment("operator") {}
  // n cycles on fresh upright samples of the given status.
  void cycles(int n, uint32_t status = shm::kValid) {
    for (int i = 0; i < n; ++i) {
      publish(0.01, 0.0, status);
      loop_.cycle();
    }
  }
};

// SIGUSR1 and SIGUSR2 between two cycles (both sent while the loop was busy, or before it
// ran): a stop, and nothing left over to start later.
TEST_F(Operator, AStartAndAStopInTheSameCycleAreAStop) {
  requests_.start = true;
  requests_.stop = true;
  cycles(20);
  EXPECT_FALSE(actuator_.ever_enabled) << "the start outlived the stop that came with it";
  EXPECT_EQ(loop_.mode(), Mode::idle);
  EXPECT_EQ(loop_.reason(), FaultReason::stopped);
  EXPECT_EQ(loop_.status().flags & shm::kControllerMotorEnabled, 0u);
  // A start in a later cycle is acted on.
  requests_.start = true;
  cycles(1);
  EXPECT_EQ(loop_.mode(), Mode::balance) << balancer::to_string(loop_.reason());
  EXPECT_TRUE(actuator_.enabled);
}

// A start given while cubed warms up (no valid sample yet) waits up to kStartWaitNs for one;
// a stop meanwhile cancels it: the first valid sample after the stop starts nothing.
TEST_F(Operator, AStopCancelsAStartWaitingForAValidSample) {
  requests_.start = true;
  cycles(5, 0);  // warming up: kValid clear
  ASSERT_EQ(loop_.mode(), Mode::idle) << "an invalid sample must not start anything";
  requests_.stop = true;
  cycles(5, 0);
  cycles(20);
  EXPECT_FALSE(actuator_.ever_enabled) << "the waiting start survived the stop";
  EXPECT_EQ(loop_.mode(), Mode::idle);
  EXPECT_EQ(loop_.reason(), FaultReason::stopped);
  requests_.start = true;
  cycles(1);
  EXPECT_EQ(loop_.mode(), Mode::balance) << balancer::to_string(loop_.reason());
}

// Before cubed's first sample at all (the balancer started first): the same.
TEST_F(Operator, AStopCancelsAStartGivenBeforeAnySample) {
  requests_.start = true;
  loop_.cycle();  // no sample: the wait ends at its deadline
  requests_.stop = true;
  loop_.cycle();
  cycles(20);
  EXPECT_FALSE(actuator_.ever_enabled);
  EXPECT_EQ(loop_.mode(), Mode::idle);
}

// SIGTERM with a start waiting, or in the same cycle as a start: the motor stays off and the
// loop ends.
TEST_F(Operator, TerminateWinsOverAStart) {
  requests_.start = true;
  requests_.terminate = true;
  publish(0.01, 0.0, shm::kValid);
  EXPECT_FALSE(loop_.cycle());
  EXPECT_FALSE(actuator_.ever_enabled);
  EXPECT_EQ(loop_.mode(), Mode::idle);
}

// A start that waits (the sample it came with was not usable) while the balancer faults is
// not acted on after the fault: the motor stays off until a start given after the fault.
TEST_F(Operator, AFaultCancelsAWaitingStart) {
  requests_.start = true;
  cycles(1);
  ASSERT_EQ(loop_.mode(), Mode::balance);
  // Balancing, rejected samples ridden through; a second start comes with one (not usable).
  requests_.start = true;
  cycles(1, shm::kSaturated);
  ASSERT_EQ(loop_.mode(), Mode::balance);
  cycles(static_cast<int>(config_.limits.max_rejected_samples), shm::kSaturated);
  ASSERT_EQ(loop_.mode(), Mode::fault);
  ASSERT_EQ(loop_.reason(), FaultReason::invalid_state);
  cycles(20);
  EXPECT_EQ(loop_.mode(), Mode::fault) << "the motor came back on after a fault without a new start";
  EXPECT_FALSE(actuator_.enabled);
  EXPECT_EQ(loop_.reason(), FaultReason::invalid_state);
  requests_.start = true;
  cycles(1);
  EXPECT_EQ(loop_.mode(), Mode::balance);
}

// The same for a device fault while idle with a start waiting for cubed.
TEST_F(Operator, AnActuatorFaultCancelsAWaitingStart) {
  requests_.start = true;
  actuator_.apply_ok = false;
  cycles(3, 0);
  ASSERT_EQ(loop_.reason(), FaultReason::actuator_error);
  actuator_.apply_ok = true;
  cycles(20);
  EXPECT_FALSE(actuator_.ever_enabled) << "a start given before the actuator failed was acted on after it";
  EXPECT_EQ(loop_.mode(), Mode::fault);
}

// The mode machine alone, through a jump.
using Brake = MachineOnClock;

// The brake sits out the samples its jolt makes invalid, never a lost writer: nothing will
// come to catch the cube on, so it faults at once instead of waiting for brake_timeout_s.
TEST_F(Brake, AWriterLostWhileBrakingFaultsAtOnce) {
  to_brake();
  balancer::Observation o = obs(-40.0, shm::kValid, 0.0);
  o.fresh = false;
  o.writer_lost = true;
  const balancer::MotorOutput out = machine_.step(o, balancer::Request::none);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_EQ(machine_.mode(), Mode::fault);
  EXPECT_EQ(machine_.reason(), FaultReason::writer_lost);
}

// A stop and a terminate (Request::stop) in spin-up or brake: motor off, idle, at once.
TEST_F(Brake, AStopInSpinUpOrBrakeTurnsTheMotorOffAtOnce) {
  machine_.step(obs(-45.0, shm::kValid, 0.0), balancer::Request::start);
  ASSERT_EQ(machine_.mode(), Mode::spin_up);
  balancer::MotorOutput out = machine_.step(obs(-45.0, shm::kValid, 10.0), balancer::Request::stop);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_EQ(machine_.mode(), Mode::idle);
  to_brake();
  out = machine_.step(obs(-30.0, shm::kValid, 0.0), balancer::Request::stop);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_EQ(machine_.mode(), Mode::idle);
  EXPECT_EQ(machine_.reason(), FaultReason::stopped);
}

}  // namespace
}  // namespace cubed::test
