#include "sim_actuator.hpp"

#include <cmath>
#include <utility>

#include <cubed/shm/clock.hpp>

namespace cubed::balancer {
namespace {
// The control loop's read of the wheel speed must not wait on a preempted or dead writer.
constexpr int64_t kMotorReadBudgetNs = 20'000;
}  // namespace

SimActuator::SimActuator(std::string command_channel, std::string motor_channel, int64_t period_ns)
    : command_(shm::ChannelWriter<shm::MotorCommand>::create(std::move(command_channel), period_ns)),
      motor_name_(std::move(motor_channel)) {
  disable(FaultReason::none, shm::monotonic_ns());
  reopen_motor_channel();
}

bool SimActuator::apply(const MotorOutput& out, Mode mode, FaultReason reason, int64_t now_ns) noexcept {
  shm::MotorCommand c{};
  c.seq = ++seq_;
  c.time_ns = now_ns;
  const bool on = out.motor_enabled && std::isfinite(out.torque_nm);
  c.torque_nm = on ? out.torque_nm : 0.0;
  c.flags = (on ? shm::kMotorEnable : 0U) | (out.brake ? shm::kBrakeOn : 0U);
  c.mode = static_cast<uint32_t>(mode);
  c.reason = static_cast<uint32_t>(reason);
  command_.publish(c);
  return on == out.motor_enabled;  // a non-finite torque is refused: the caller faults
}

WheelReading SimActuator::wheel_speed(int64_t) noexcept {
  shm::MotorReport r{};
  if (!motor_ || motor_->writer_state() == shm::WriterState::stopped || motor_->read(r, kMotorReadBudgetNs) != shm::ReadResult::ok ||
      r.seq == 0)
    return {};
  return {true, r.wheel_speed_rad_s, r.time_ns};
}

void SimActuator::disable(FaultReason reason, int64_t now_ns) noexcept {
  apply(MotorOutput{}, Mode::fault, reason, now_ns);
}

bool SimActuator::reopen_motor_channel() noexcept {
  try {
    if (!motor_ || motor_->writer_state() == shm::WriterState::stopped || motor_->generation_changed()) {
      motor_.reset();
      // On the simulated cube the report's writer is cubed's simulated driver.
      motor_.emplace(shm::ChannelReader<shm::MotorReport>::open(motor_name_, shm::kServiceUser));
    }
  } catch (const std::exception&) {
    motor_.reset();
  }
  return motor_.has_value();
}

}  // namespace cubed::balancer
