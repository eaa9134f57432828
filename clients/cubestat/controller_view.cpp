#include "controller_view.hpp"

#include <utility>

#include <fmt/format.h>

#include <cubed/shm/segment_error.hpp>

namespace cubed::cubestat {
namespace {
constexpr int64_t kReopenEveryNs = 1'000'000'000;
}  // namespace

ControllerChannel::ControllerChannel(std::string state_name) : name_(std::move(state_name) + ".controller") {}

std::optional<ControllerView> ControllerChannel::read(int64_t now_ns) {
  const bool looking = !reader_ || reader_->writer_state() == shm::WriterState::stopped;
  if (looking && now_ns >= next_open_ns_) {
    next_open_ns_ = now_ns + kReopenEveryNs;
    try {
      if (!reader_ || reader_->generation_changed()) reader_ = shm::ChannelReader<shm::ControllerStatus>::open(name_);
    } catch (const shm::SegmentError&) {
      // No controller (yet), or not ours to read: shown as absent.
    }
  }
  if (!reader_) return std::nullopt;
  ControllerView v;
  if (reader_->read(v.status) != shm::ReadResult::ok || v.status.seq == 0) return std::nullopt;
  v.age_ns = now_ns - v.status.time_ns;
  v.stopped = reader_->writer_state() == shm::WriterState::stopped;
  return v;
}

std::string controller_line(const ControllerView& v) {
  const shm::ControllerStatus& s = v.status;
  return fmt::format("controller {} ({}){}, torque {:.4f} N m{}; late {} (held {}), writer lost {}, ridden {}, "
                     "faults {}, longest gap {:.1f} ms",
                     s.mode_text, s.reason_text, v.stopped ? ", STOPPED" : "", s.torque_nm,
                     (s.flags & shm::kControllerHolding) ? ", HOLDING" : "", s.late_samples, s.held_cycles,
                     s.writer_lost, s.rejected_ridden, s.faults, static_cast<double>(s.longest_gap_ns) * 1e-6);
}

nlohmann::ordered_json controller_json(const ControllerView& v) {
  const shm::ControllerStatus& s = v.status;
  nlohmann::ordered_json j;
  j["mode"] = s.mode_text;
  j["reason"] = s.reason_text;
  j["stopped"] = v.stopped;
  j["age_ns"] = v.age_ns;
  j["torque_nm"] = s.torque_nm;
  j["motor_enabled"] = (s.flags & shm::kControllerMotorEnabled) != 0;
  j["brake"] = (s.flags & shm::kControllerBrakeOn) != 0;
  j["holding"] = (s.flags & shm::kControllerHolding) != 0;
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
