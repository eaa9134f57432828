// The actuator of the simulated cube: commands go to the simulated motor driver inside
// `cubed` (sim/commanded_plant.hpp) through the command channel, which this process
// creates and alone writes (its flock refuses a second balancer); the wheel speed comes back
// on the driver's motor channel (read-only). Every apply() publishes a command stamped with
// its time: that is the heartbeat the driver's watchdog checks (2 periods).
#pragma once

#include <optional>
#include <string>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "actuator.hpp"

namespace cubed::balancer {

class SimActuator final : public Actuator {
 public:
  // Creates the command channel (throws shm::SegmentError if another balancer holds it) and
  // publishes "motor off". The motor channel is opened now if it exists, else on first use
  // (reopen_motor_channel, off the real-time path).
  SimActuator(std::string command_channel, std::string motor_channel, int64_t period_ns);

  bool apply(const MotorOutput& out, Mode mode, FaultReason reason, int64_t now_ns) noexcept override;
  WheelReading wheel_speed(int64_t now_ns) noexcept override;
  void disable(FaultReason reason, int64_t now_ns) noexcept override;
  void recover() noexcept override { reopen_motor_channel(); }
  const char* name() const noexcept override { return "simulator"; }

  // (Re)opens the driver's report channel if absent or of an old generation (cubed restarted).
  // Syscalls and allocation: for the stale path only. Returns true if a channel is mapped.
  bool reopen_motor_channel() noexcept;

 private:
  shm::ChannelWriter<shm::MotorCommand> command_;
  std::string motor_name_;
  std::optional<shm::ChannelReader<shm::MotorReport>> motor_;
  uint64_t seq_ = 0;
};

}  // namespace cubed::balancer
