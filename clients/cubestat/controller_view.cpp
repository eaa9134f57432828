#include "controller_view.hpp"

#include <utility>

#include <fmt/format.h>

#include <cubed/shm/segment_error.hpp>

namespace cubed::cubestat {
namespace {
constexpr int64_t kLookEveryNs = 1'000'000'000;

// A text field up to its NUL or its end: another process wrote it, a NUL is not promised.
template <std::size_t N>
std::string text_of(const char (&field)[N]) {
  std::size_t n = 0;
  while (n < N && field[n] != '\0') ++n;
  return std::string(field, n);
}
}  // namespace

const char* controller_writer_name(ControllerWriter w) noexcept {
  switch (w) {
    case ControllerWriter::running: return "running";
    case ControllerWriter::stale: return "stale";
    case ControllerWriter::stopped: return "stopped";
    case ControllerWriter::gone: return "gone";
  }
  return "?";
}

ControllerChannel::ControllerChannel(std::string state_name) : name_(std::move(state_name) + ".controller") {}

void ControllerChannel::look_again(int64_t now_ns) {
  if (now_ns < next_look_ns_) return;
  next_look_ns_ = now_ns + kLookEveryNs;
  if (reader_) writer_ = reader_->check_writer();
  if (reader_ && writer_ == shm::WriterCheck::alive) return;
  try {
    // Absent, stopped or gone: a restarted controller unlinked the old channel and made a new one.
    auto found = shm::ChannelReader<shm::ControllerStatus>::open(name_);
    if (!reader_ || found.header().generation != reader_->header().generation) {
      reader_ = std::move(found);
      writer_ = reader_->check_writer();
    }
  } catch (const shm::SegmentError&) {
    // No controller (yet), or not ours to read: the old one (if any) stays shown as what it is.
  }
}

std::optional<ControllerView> ControllerChannel::read(int64_t now_ns) {
  look_again(now_ns);
  if (!reader_) return std::nullopt;
  ControllerView v;
  if (reader_->read(v.status) != shm::ReadResult::ok || v.status.seq == 0) return std::nullopt;
  v.age_ns = now_ns - v.status.time_ns;
  v.writer_pid = reader_->header().writer_pid;
  if (reader_->writer_state() == shm::WriterState::stopped) v.writer = ControllerWriter::stopped;
  else if (writer_ == shm::WriterCheck::gone) v.writer = ControllerWriter::gone;
  else if (v.age_ns > kStaleAfterPeriods * reader_->header().period_ns) v.writer = ControllerWriter::stale;
  return v;
}

std::string controller_line(const ControllerView& v) {
  const shm::ControllerStatus& s = v.status;
  std::string now;
  if (v.current()) {
    now = fmt::format(", torque {:.4f} N m{}", s.torque_nm, (s.flags & shm::kControllerHolding) ? ", HOLDING" : "");
  } else {
    std::string word = controller_writer_name(v.writer);
    for (char& c : word) c = static_cast<char>(c - 'a' + 'A');
    now = fmt::format(", {} (pid {}, last status {:.1f} ms ago)", word, v.writer_pid, static_cast<double>(v.age_ns) * 1e-6);
  }
  return fmt::format("controller {} ({}){}; late {} (held {}), writer lost {}, ridden {}, faults {}, longest gap {:.1f} ms",
                     text_of(s.mode_text), text_of(s.reason_text), now, s.late_samples, s.held_cycles, s.writer_lost, s.rejected_ridden,
                     s.faults, static_cast<double>(s.longest_gap_ns) * 1e-6);
}

nlohmann::ordered_json controller_json(const ControllerView& v) {
  const shm::ControllerStatus& s = v.status;
  // What the controller does now: only while it is current, else null (not its last words).
  const auto now = [&](auto value) { return v.current() ? nlohmann::ordered_json(value) : nlohmann::ordered_json(); };
  nlohmann::ordered_json j;
  j["mode"] = text_of(s.mode_text);
  j["reason"] = text_of(s.reason_text);
  j["writer"] = controller_writer_name(v.writer);
  j["writer_pid"] = v.writer_pid;
  j["current"] = v.current();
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

}  // namespace cubed::cubestat
