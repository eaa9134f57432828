#pragma once
// The controller beside the state: a controller such as cube-balancer publishes its status
// (shm::ControllerStatus: mode, reason, late and lost samples) on "<state>.controller".
// cubestat maps that channel once and reads it with the seqlock, no syscall per read; it
// looks for the channel again (syscalls) only while it is absent or its writer stopped, at
// most once per second.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/controller_status.hpp>

namespace cubed::cubestat {

struct ControllerView {
  shm::ControllerStatus status{};
  int64_t age_ns = 0;  // now - status.time_ns
  bool stopped = false;  // the controller shut down (its last status stays readable)
};

class ControllerChannel {
 public:
  // state_name: the state segment's name; the channel is state_name + ".controller".
  explicit ControllerChannel(std::string state_name);

  // The controller's latest status, or nothing (no controller runs, or none publishes).
  [[nodiscard]] std::optional<ControllerView> read(int64_t now_ns);
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  std::string name_;
  std::optional<shm::ChannelReader<shm::ControllerStatus>> reader_;
  int64_t next_open_ns_ = 0;
};

// "controller balance (none), torque 0.0123 N m; late 2 (held 3), writer lost 0, ridden 0,
// faults 0, longest gap 11.2 ms"
[[nodiscard]] std::string controller_line(const ControllerView& v);
[[nodiscard]] nlohmann::ordered_json controller_json(const ControllerView& v);

}  // namespace cubed::cubestat
