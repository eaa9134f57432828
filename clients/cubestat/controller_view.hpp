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
#include <cstddef>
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

// The view of the status channel as one read saw it; without a status, a zero status of age 0.
[[nodiscard]] ControllerView controller_view(const shm::ChannelView<shm::ControllerStatus>& seen, int64_t now_ns);

// A status's text field up to its NUL or its end: another process wrote it, a NUL is not promised.
template <std::size_t N>
[[nodiscard]] std::string text_of(const char (&field)[N]) {
  std::size_t n = 0;
  while (n < N && field[n] != '\0') ++n;
  return std::string(field, n);
}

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
// The status as JSON: cubestat --json's "controller", and the status part of cube-bridge's
// /cube/controller. Keys: live, writer (`writer`: the tool's word for v.writer), writer_pid, mode,
// reason, stopped, age_ns, torque_nm, motor_enabled, brake, holding (these four null unless live:
// a dead controller's last "motor on" is not the motor's state), sample_seq, late_samples,
// held_cycles, writer_lost, rejected_ridden, faults, longest_gap_ns.
[[nodiscard]] nlohmann::ordered_json controller_json(const ControllerView& v, const char* writer);
// cubestat's: the writer in writer_word's words.
[[nodiscard]] nlohmann::ordered_json controller_json(const ControllerView& v);

}  // namespace cubed::cubestat
