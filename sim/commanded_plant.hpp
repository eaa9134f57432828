// The simulated cube's motor driver: it takes the controller's MotorCommand from the command
// channel (written by cube-balancer) and applies it to the CubeSimulator's actuator inputs, and
// reports the wheel speed back on the motor channel, as a real motor driver would report it to
// the controller directly (shm/motor_messages.hpp).
//
// It is the SampleSource the fake LSM9DS0 bus reads, wrapping the simulator: every bus
// transfer first brings the driver up to date, on the loop's own thread, so no extra real-time
// thread and no syscall per cycle (a seqlock read and a seqlock write).
//
// Watchdog, as a real driver has one: the motor is off (no torque, brake released) whenever
// the command is absent, stopped, busy (writer died mid-write) or stale — its write time more
// than 2 periods old. Turning the motor back on needs a fresh command with kMotorEnable.
//
// (Re)opening the command channel (shm_open, mmap, allocation) happens on a helper thread at
// SCHED_OTHER (shm::ChannelFollower): when the loop finds the channel stale or busy for
// kReopenAfterNs it lets the helper look for a restarted balancer (a new generation).
#pragma once

#include <cstdint>
#include <string>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/channel_follower.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "sim/sample_source.hpp"
#include "sim/cube_sim.hpp"

namespace cubed::sim {

struct CommandedPlantParams {
  std::string command_channel = shm::kDefaultCommandChannel;  // read: MotorCommand
  std::string motor_channel = shm::kDefaultMotorChannel;      // written: MotorReport
  int64_t period_ns = 5'000'000;                              // the loop's period
};

class CommandedPlant final : public lsm9ds0::SampleSource {
 public:
  // How long a bad command channel is tolerated before the helper reopens it.
  static constexpr int64_t kReopenAfterNs = 100'000'000;

  // Creates the motor channel (throws shm::SegmentError, e.g. another cubed holds it) and
  // starts following the command channel. The simulator must outlive this object.
  CommandedPlant(CubeSimulator& simulator, CommandedPlantParams params);
  CommandedPlant(const CommandedPlant&) = delete;
  CommandedPlant& operator=(const CommandedPlant&) = delete;

  // Brings the driver up to date (at most twice a period), then asks the simulator.
  lsm9ds0::DieReading latest(unsigned sensor, lsm9ds0::Die die, int64_t now_ns, double odr_hz) noexcept override;

  // Advances the simulator to now_ns, judges the newest command, sets the simulator's motor,
  // torque and brake inputs, and publishes a MotorReport. No syscall, no allocation.
  void update(int64_t now_ns) noexcept;

  // The last update's verdict (loop thread only).
  [[nodiscard]] shm::DriverWatchdog watchdog() const noexcept { return watchdog_; }
  [[nodiscard]] bool motor_enabled() const noexcept { return motor_enabled_; }

 private:
  shm::DriverWatchdog judge(int64_t now_ns, shm::MotorCommand& cmd) noexcept;

  CubeSimulator& sim_;
  CommandedPlantParams params_;
  shm::ChannelWriter<shm::MotorReport> report_;
  shm::ChannelFollower<shm::MotorCommand> command_;
  // Loop thread only.
  shm::DriverWatchdog watchdog_ = shm::DriverWatchdog::absent;
  bool motor_enabled_ = false;
  bool bad_ = true;
  int64_t bad_since_ns_ = 0;
  int64_t last_update_ns_ = 0;  // not INT64_MIN: now - INT64_MIN would overflow
  uint64_t report_seq_ = 0;
};

}  // namespace cubed::sim
