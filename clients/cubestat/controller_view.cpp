#include "controller_view.hpp"

#include <limits>

#include <fmt/format.h>

namespace cubed::cubestat {

const char* writer_word(shm::WriterView v) noexcept {
  switch (v) {
    case shm::WriterView::live: return "running";
    case shm::WriterView::none: return "starting";
    case shm::WriterView::late:
    case shm::WriterView::gone:
    case shm::WriterView::stopped: break;
  }
  return shm::to_string(v);
}

ControllerChannel::ControllerChannel(const std::string& state_name) : watch_(state_name + ".controller") {}

ControllerView controller_view(const shm::ChannelView<shm::ControllerStatus>& seen, int64_t now_ns) {
  ControllerView v;
  v.status = seen.last.value_or(shm::ControllerStatus{});
  // The status's time is the writer's word: an age that would overflow saturates.
  if (seen.last && __builtin_sub_overflow(now_ns, v.status.time_ns, &v.age_ns))
    v.age_ns = v.status.time_ns < 0 ? std::numeric_limits<int64_t>::max() : std::numeric_limits<int64_t>::min();
  v.writer_pid = seen.pid;
  v.writer = seen.writer;
  return v;
}

std::optional<ControllerView> ControllerChannel::read(int64_t now_ns) {
  const shm::ChannelView<shm::ControllerStatus> seen = watch_.read(now_ns);
  if (!seen.last) return std::nullopt;
  return controller_view(seen, now_ns);
}

std::string controller_line(const ControllerView& v) {
  const shm::ControllerStatus& s = v.status;
  std::string now;
  if (v.current()) {
    now = fmt::format(", torque {:.4f} N m{}", s.torque_nm, (s.flags & shm::kControllerHolding) ? ", HOLDING" : "");
  } else {
    std::string word = writer_word(v.writer);
    for (char& c : word) c = static_cast<char>(c - 'a' + 'A');
    now = fmt::format(", {} (pid {}, last status {:.1f} ms ago)", word, v.writer_pid, static_cast<double>(v.age_ns) * 1e-6);
  }
  return fmt::format("controller {} ({}){}; late {} (held {}), writer lost {}, ridden {}, faults {}, longest gap {:.1f} ms",
                     text_of(s.mode_text), text_of(s.reason_text), now, s.late_samples, s.held_cycles, s.writer_lost, s.rejected_ridden,
                     s.faults, static_cast<double>(s.longest_gap_ns) * 1e-6);
}

nlohmann::ordered_json controller_json(const ControllerView& v, const char* writer) {
  const shm::ControllerStatus& s = v.status;
  // What the controller does now: only while it is live, else null (not its last words).
  const auto now = [&](auto value) { return v.current() ? nlohmann::ordered_json(value) : nlohmann::ordered_json(); };
  nlohmann::ordered_json j;
  j["live"] = v.current();
  j["writer"] = writer;
  j["writer_pid"] = v.writer_pid;
  j["mode"] = text_of(s.mode_text);
  j["reason"] = text_of(s.reason_text);
  j["stopped"] = v.stopped();
  j["age_ns"] = v.age_ns;
  j["torque_nm"] = now(s.torque_nm);
  j["motor_enabled"] = now((s.flags & shm::kControllerMotorEnabled) != 0);
  j["brake"] = now((s.flags & shm::kControllerBrakeOn) != 0);
  j["holding"] = now((s.flags & shm::kControllerHolding) != 0);
  j["sample_seq"] = s.sample_seq;
  j["late_samples"] = s.late_samples;
  j["held_cycles"] = s.held_cycles;
  j["writer_lost"] = s.writer_lost;
  j["rejected_ridden"] = s.rejected_ridden;
  j["faults"] = s.faults;
  j["longest_gap_ns"] = s.longest_gap_ns;
  return j;
}

nlohmann::ordered_json controller_json(const ControllerView& v) { return controller_json(v, writer_word(v.writer)); }

}  // namespace cubed::cubestat
