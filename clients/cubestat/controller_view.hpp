#pragma once
// The controller beside the state: a controller such as cube-balancer publishes its status
// (shm::ControllerStatus: mode, reason, late and lost samples) on "<state>.controller".
// cubestat maps that channel once and reads it with the seqlock, no syscall per read. At most
// once per second (syscalls) it asks whether the channel's writer still lives and, while it is
// absent, stopped or gone, looks for the channel again: a restarted controller is a new channel
// (a new generation), which it then shows instead.
//
// A status is current only while its writer runs and it is younger than kStaleAfterPeriods of
// the channel's period (cube-balancer publishes every cycle; its wait for a sample may take two
// periods). Otherwise the view says why (STALE, STOPPED, GONE) and shows no torque, motor enable,
// brake or holding as current: a killed controller's last "motor on" is not the motor's state.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/controller_status.hpp>

namespace cubed::cubestat {

inline constexpr int64_t kStaleAfterPeriods = 3;

enum class ControllerWriter : uint8_t {
  running,  // its process lives and its status is fresh: current
  stale,    // its process lives (as last checked) but its status is older than kStaleAfterPeriods
  stopped,  // it shut down (its last status stays readable)
  gone,     // its process died (kill -9, a crash) or its pid is another's
};
[[nodiscard]] const char* controller_writer_name(ControllerWriter w) noexcept;  // "running", ...

struct ControllerView {
  shm::ControllerStatus status{};
  int64_t age_ns = 0;  // now - status.time_ns
  int64_t writer_pid = 0;
  ControllerWriter writer = ControllerWriter::running;
  [[nodiscard]] bool current() const noexcept { return writer == ControllerWriter::running; }
  [[nodiscard]] bool stopped() const noexcept { return writer == ControllerWriter::stopped; }
};

class ControllerChannel {
 public:
  // state_name: the state segment's name; the channel is state_name + ".controller".
  explicit ControllerChannel(std::string state_name);

  // The controller's latest status, or nothing (no controller runs, or none publishes).
  [[nodiscard]] std::optional<ControllerView> read(int64_t now_ns);
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  void look_again(int64_t now_ns);

  std::string name_;
  std::optional<shm::ChannelReader<shm::ControllerStatus>> reader_;
  shm::WriterCheck writer_ = shm::WriterCheck::alive;  // as last checked
  int64_t next_look_ns_ = 0;
};

// "controller balance (none), torque 0.0123 N m; late 2 (held 3), writer lost 0, ridden 0,
// faults 0, longest gap 11.2 ms"; not current: "controller balance (none), GONE (pid 812, last
// status 1520.3 ms ago); late 2 ..."
[[nodiscard]] std::string controller_line(const ControllerView& v);
[[nodiscard]] nlohmann::ordered_json controller_json(const ControllerView& v);

}  // namespace cubed::cubestat
