// The operator's commands as the balancer's cycle sees them (the signal handlers' atomics):
// a stop always wins over a start, whether the start is still waiting for a usable sample or
// arrives in the same cycle; a fault cancels a waiting start; a start after the stop works.
// The mode machine alone: a writer found gone while braking faults at once.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "actuator.hpp"
#include "balancer_config.hpp"
#include "balancer_loop.hpp"
#include "mode_machine.hpp"
#include "sim_cube.hpp"

namespace cubed::balancer {
// Names in a failure message, not bytes.
void PrintTo(Mode m, std::ostream* os) { *os << to_string(m); }
void PrintTo(FaultReason r, std::ostream* os) { *os << to_string(r); }
}  // namespace cubed::balancer

namespace cubed::test {
namespace {

using balancer::FaultReason;
using balancer::Mode;

// Records what the loop commands, and whether the motor was ever enabled.
class RecordingActuator final : public balancer::Actuator {
 public:
  bool apply(const balancer::MotorOutput& out, Mode, FaultReason, int64_t) noexcept override {
    enabled = out.motor_enabled;
    ever_enabled = ever_enabled || out.motor_enabled;
    return apply_ok;
  }
  balancer::WheelReading wheel_speed(int64_t now_ns) noexcept override { return {true, 0.0, now_ns}; }
  void disable(FaultReason, int64_t) noexcept override { enabled = false; }
  const char* name() const noexcept override { return "recording"; }
  bool enabled = false;
  bool ever_enabled = false;
  bool apply_ok = true;
};

class Operator : public ::testing::Test {
 protected:
  static constexpr int64_t kPeriod = 5'000'000;
  Operator()
      : name_(unique_name("operator")),
        writer_(shm::SegmentWriter::create(name_, shm::WriterInfo{kPeriod, 0})),
        reader_(shm::SegmentReader::open(name_)),
        loop_(config_, reader_, actuator_, requests_) {}

  void publish(double phi, uint32_t status) {
    shm::State s{};
    s.sample_seq = ++seq_;
    s.edge_time_ns = s.publish_time_ns = shm::monotonic_ns();
    s.phi = phi;
    s.status = status;
    writer_.publish(s);
  }
  // n cycles on fresh upright samples of the given status.
  void cycles(int n, uint32_t status = shm::kValid) {
    for (int i = 0; i < n; ++i) {
      publish(0.01, status);
      loop_.cycle();
    }
  }

  balancer::BalancerConfig config_{};
  std::string name_;
  shm::SegmentWriter writer_;
  shm::SegmentReader reader_;
  RecordingActuator actuator_;
  balancer::Requests requests_;
  balancer::BalancerLoop loop_;
  uint64_t seq_ = 0;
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
  publish(0.01, shm::kValid);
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
class Brake : public ::testing::Test {
 protected:
  static balancer::BalancerConfig config() {
    balancer::BalancerConfig c;
    c.jump_up.settle_s = 0.0;
    return c;
  }
  balancer::Observation obs(double phi_deg, uint32_t status, double wheel) {
    now_ += 5'000'000;
    balancer::Observation o;
    o.now_ns = now_;
    o.fresh = true;
    o.state.sample_seq = ++seq_;
    o.state.publish_time_ns = now_;
    o.state.phi = phi_deg * M_PI / 180.0;
    o.state.status = status;
    o.wheel = {true, wheel, now_};
    return o;
  }
  void to_brake() {
    machine_.step(obs(-45.0, shm::kValid, 0.0), balancer::Request::start);
    ASSERT_EQ(machine_.mode(), Mode::spin_up);
    machine_.step(obs(-45.0, shm::kValid, 213.0), balancer::Request::none);
    ASSERT_EQ(machine_.mode(), Mode::brake);
  }
  balancer::ModeMachine machine_{config()};
  int64_t now_ = 1'000'000'000;
  uint64_t seq_ = 0;
};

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
