// What the balancer's logic tests share: an actuator that records what the loop commands, the
// loop on a state segment this test writes, and the mode machine alone on a synthetic clock.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "actuator.hpp"
#include "balancer_config.hpp"
#include "balancer_loop.hpp"
#include "mode_machine.hpp"
#include "sim_cube.hpp"

namespace cubed::test {

// Records what the loop commands, and whether the motor was ever enabled; the wheel reads as
// a fresh report at rest.
class RecordingActuator final : public balancer::Actuator {
 public:
  bool apply(const balancer::MotorOutput& out, balancer::Mode, balancer::FaultReason, int64_t) noexcept override {
    enabled = out.motor_enabled;
    ever_enabled = ever_enabled || out.motor_enabled;
    torque_nm = out.torque_nm;
    ++applies;
    return apply_ok;
  }
  balancer::WheelReading wheel_speed(int64_t now_ns) noexcept override { return {wheel_ok, wheel_rad_s, now_ns}; }
  void disable(balancer::FaultReason, int64_t) noexcept override { enabled = false; }
  bool brake_applied(const balancer::MotorOutput& out) const noexcept override {
    return out.brake || (!out.motor_enabled && brake_safe_engaged);
  }
  const char* name() const noexcept override { return "recording"; }
  bool brake_safe_engaged = false;  // as a hardware actuator with brake_safe = "engaged"
  bool enabled = false;
  bool ever_enabled = false;
  bool wheel_ok = true;  // false: the driver's report is absent (the read failed)
  bool apply_ok = true;  // false: the device refused the write
  double wheel_rad_s = 0;
  double torque_nm = 0;
  int applies = 0;
};

// The balancer's loop reading a segment that this test writes, one sample per publish().
class LoopOnSegment : public ::testing::Test {
 protected:
  static constexpr int64_t kPeriod = 5'000'000;
  explicit LoopOnSegment(const char* what)
      : name_(unique_name(what)),
        writer_(shm::SegmentWriter::create(name_, shm::WriterInfo{kPeriod, 0})),
        reader_(shm::SegmentReader::open(name_)),
        loop_(config_, reader_, actuator_, requests_) {}

  void publish(double phi, double phi_dot, uint32_t status) {
    shm::State s{};
    s.sample_seq = ++seq_;
    s.edge_time_ns = s.publish_time_ns = shm::monotonic_ns();
    s.phi = phi;
    s.phi_dot = phi_dot;
    s.status = status;
    writer_.publish(s);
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

// The mode machine alone (no jump-up settle time), one 5 ms sample per step.
class MachineOnClock : public ::testing::Test {
 protected:
  static balancer::BalancerConfig config() {
    balancer::BalancerConfig c;
    c.jump_up.settle_s = 0.0;
    return c;
  }
  balancer::Observation obs(double phi_deg, uint32_t status, double wheel, bool fresh = true) {
    now_ += 5'000'000;
    balancer::Observation o;
    o.now_ns = now_;
    o.fresh = fresh;
    o.state.sample_seq = ++seq_;
    o.state.publish_time_ns = now_;
    o.state.phi = phi_deg * M_PI / 180.0;
    o.state.status = status;
    o.wheel = {true, wheel, now_};
    return o;
  }
  balancer::MotorOutput step(double phi_deg, uint32_t status, double wheel, bool fresh = true,
                             balancer::Request r = balancer::Request::none) {
    return machine_.step(obs(phi_deg, status, wheel, fresh), r);
  }
  // Lying at -45°: a start spins the wheel up, at 213 rad/s the brake jolts the cube up.
  void to_brake() {
    auto out = step(-45.0, shm::kValid, 0.0, true, balancer::Request::start);
    ASSERT_EQ(machine_.mode(), balancer::Mode::spin_up);
    EXPECT_TRUE(out.motor_enabled);
    EXPECT_GT(out.torque_nm, 0.0) << "lying at -45°, the wheel spins positive (presses the cube onto its face)";
    EXPECT_LE(out.torque_nm, 4.0 * 0.005 + 1e-12) << "the spin-up torque must ramp (slew limit), not step";
    out = step(-45.0, shm::kValid, 213.0);
    ASSERT_EQ(machine_.mode(), balancer::Mode::brake);
    EXPECT_FALSE(out.motor_enabled);
    EXPECT_TRUE(out.brake);
  }
  balancer::ModeMachine machine_{config()};
  int64_t now_ = 1'000'000'000;
  uint64_t seq_ = 0;
};

}  // namespace cubed::test
