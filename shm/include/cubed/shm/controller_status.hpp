#pragma once
// ControllerStatus: what a controller tells monitors about itself, on its own Channel<T>
// ("<state>.controller"; cube-balancer writes it every cycle, cubestat shows it). The mode and
// reason come as text as well as numbers, so a monitor needs no knowledge of the controller.
// The counters say how the controller has fared with the state it reads: samples that came
// late while their writer lived (the last command held meanwhile), writers found gone, and the
// longest gap between two samples. Bump kChannelVersion on any change.
#include <cstdint>
#include <type_traits>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/motor_messages.hpp>

namespace cubed::shm {

// ControllerStatus::flags
enum ControllerFlag : uint32_t {
  kControllerMotorEnabled = 1U << 0,  // this cycle's output has the motor on
  kControllerBrakeOn = 1U << 1,
  kControllerHolding = 1U << 2,       // no new sample this cycle: the last command is held
  kControllerWriterLost = 1U << 3,    // the state's writer is gone (stopped, exited, killed)
};

struct ControllerStatus {
  static constexpr uint64_t kChannelKind = channel_kind("CTRLSTAT");
  static constexpr uint32_t kChannelVersion = 1;
  static constexpr const char* kWriterUser = kControllerUser;  // cube-balancer
  uint64_t seq;                // 1, 2, 3, ... per cycle
  int64_t time_ns;             // when written, CLOCK_MONOTONIC
  uint64_t sample_seq;         // the newest state sample the controller has
  double torque_nm;            // the torque commanded this cycle (0 when the motor is off)
  uint32_t flags;              // ControllerFlag
  uint32_t mode;               // the controller's own mode and fault reason values
  uint32_t reason;
  uint32_t reserved;
  char mode_text[16];          // e.g. "balance"
  char reason_text[64];        // e.g. "none", "writer lost (cubed stopped or died)"
  uint64_t late_samples;       // samples that came after the 2-period deadline, writer alive
  uint64_t held_cycles;        // cycles that held the last command for want of a sample
  uint64_t writer_lost;        // times the writer was found stopped or gone
  uint64_t rejected_ridden;    // samples not valid or implausible, ridden through
  uint64_t faults;             // entries into the controller's fault mode
  int64_t longest_gap_ns;      // the longest gap between two consecutive samples' publish times
};
static_assert(std::is_trivially_copyable_v<ControllerStatus> && sizeof(ControllerStatus) == 176);

}  // namespace cubed::shm
