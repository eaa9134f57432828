#pragma once
// The two messages between a controller and the motor driver, each carried by its own
// Channel<T> (channel.hpp):
//   MotorCommand  controller -> driver  (cube-balancer writes "<state>.command"; the simulated
//                 driver inside cubed reads it; a real driver would get the same over its bus)
//   MotorReport   driver -> controller  (the motor driver writes "<state>.motor": the wheel
//                 speed as a real driver reports it to the controller, not through cubed's state)
// Both carry their own write time: the reader's watchdog judges freshness from it (the clock is
// CLOCK_MONOTONIC, shared by processes on one machine). Bump kChannelVersion on any change.
#include <cstdint>
#include <type_traits>

#include <cubed/shm/channel.hpp>

namespace cubed::shm {

// The names derived from the default state segment, "/cubed.state" ([shm] name).
inline constexpr const char* kDefaultCommandChannel = "/cubed.state.command";
inline constexpr const char* kDefaultMotorChannel = "/cubed.state.motor";
// The user cube-balancer runs as (systemd/cubed.sysusers.conf, in group cubed): the one writer
// of the command channel, and on the cube (its hardware actuator) of the motor report. On the
// simulated cube cubed itself writes the motor report: its readers there are cubed (itself)
// and cube-balancer, which names kServiceUser instead.
inline constexpr const char* kControllerUser = "cube-balancer";

// MotorCommand::flags
enum MotorCommandFlag : uint32_t {
  kMotorEnable = 1U << 0,  // the driver may apply torque_nm; clear = driver output off
  kBrakeOn = 1U << 1,      // engage the wheel brake
};

struct MotorCommand {
  static constexpr uint64_t kChannelKind = channel_kind("MOTORCMD");
  static constexpr uint32_t kChannelVersion = 1;
  static constexpr const char* kWriterUser = kControllerUser;
  uint64_t seq;       // 1, 2, 3, ... per command: the controller's heartbeat
  int64_t time_ns;    // when it was written, CLOCK_MONOTONIC
  double torque_nm;   // T_M on the wheel, N m (+ accelerates the wheel relative to the body)
  uint32_t flags;     // MotorCommandFlag
  uint32_t mode;      // the controller's mode, for monitors (cube-balancer: its Mode value)
  uint32_t reason;    // why the motor is off, for monitors (cube-balancer: its FaultReason)
  uint32_t reserved;
};
static_assert(std::is_trivially_copyable_v<MotorCommand> && sizeof(MotorCommand) == 40);

// MotorReport::flags
enum MotorReportFlag : uint32_t {
  kReportMotorEnabled = 1U << 0,  // the driver's output stage is on
  kReportBrakeOn = 1U << 1,
  kReportWatchdog = 1U << 2,      // the driver turned itself off: command absent, stale or busy
};

// Why a driver's watchdog turned the motor off (MotorReport::watchdog).
enum class DriverWatchdog : uint32_t {
  ok = 0,
  absent = 1,   // no command channel (no controller running), or it was stopped
  stale = 2,    // no command written within 2 periods
  busy = 3,     // the command stayed mid-write (controller died in a write)
  never = 4,    // the channel exists but no command was written yet
};

struct MotorReport {
  static constexpr uint64_t kChannelKind = channel_kind("MOTORREP");
  static constexpr uint32_t kChannelVersion = 1;
  static constexpr const char* kWriterUser = kControllerUser;
  uint64_t seq;                // 1, 2, 3, ... per report
  int64_t time_ns;             // when measured, CLOCK_MONOTONIC
  double wheel_speed_rad_s;    // wheel relative to the body (the encoder's speed)
  double applied_torque_nm;    // what the driver applies now (0 when off)
  uint64_t command_seq;        // the MotorCommand::seq last acted on (0 = none)
  uint32_t flags;              // MotorReportFlag
  uint32_t watchdog;           // DriverWatchdog
};
static_assert(std::is_trivially_copyable_v<MotorReport> && sizeof(MotorReport) == 48);

}  // namespace cubed::shm
