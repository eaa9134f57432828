#pragma once
// The controller beside the state: a controller such as cube-balancer publishes its status
// (shm::ControllerStatus: mode, reason, late and lost samples) on "<state>.controller".
// cubestat reads it through a shm::ChannelWatch: a seqlock read per look, and the monitors' one
// rule (shm/writer_view.hpp, cube-bridge's too) for its writer: live while the status is at most
// 10 of the channel's periods old (at least 50 ms), else LATE (its process alive: it hangs), GONE
// (its process died) or STOPPED. A restarted controller is a new channel (a new generation),
// looked for once a second while the old one is gone or stopped, and then shown instead. A
// status that is not live shows no torque, motor enable, brake or holding as current: a killed
// controller's last "motor on" is not the motor's state.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <cubed/shm/channel_watch.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/writer_view.hpp>

namespace cubed::cubestat {

// cubestat's word for a writer: "running" where shm says live, "starting" for none (the channel
// exists, nothing published yet), else shm's (late, gone, stopped).
[[nodiscard]] const char* writer_word(shm::WriterView v) noexcept;

struct ControllerView {
  shm::ControllerStatus status{};
  int64_t age_ns = 0;  // now - status.time_ns
  int64_t writer_pid = 0;
  shm::WriterView writer = shm::WriterView::live;
  [[nodiscard]] bool current() const noexcept { return writer == shm::WriterView::live; }
  [[nodiscard]] bool stopped() const noexcept { return writer == shm::WriterView::stopped; }
};

class ControllerChannel {
 public:
  // state_name: the state segment's name; the channel is state_name + ".controller".
  explicit ControllerChannel(const std::string& state_name);

  // The controller's latest status, or nothing (no controller runs, or none publishes).
  [[nodiscard]] std::optional<ControllerView> read(int64_t now_ns);
  [[nodiscard]] const std::string& name() const noexcept { return watch_.name(); }

 private:
  shm::ChannelWatch<shm::ControllerStatus> watch_;
};

// "controller balance (none), torque 0.0123 N m; late 2 (held 3), writer lost 0, ridden 0,
// faults 0, longest gap 11.2 ms"; not current: "controller balance (none), GONE (pid 812, last
// status 1520.3 ms ago); late 2 ..."
[[nodiscard]] std::string controller_line(const ControllerView& v);
[[nodiscard]] nlohmann::ordered_json controller_json(const ControllerView& v);

}  // namespace cubed::cubestat
