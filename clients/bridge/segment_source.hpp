#pragma once
// The reading side of the bridge: cubed's state segment and the controller's channels, all
// mapped read-only through cubed::shm, turned into channel messages. Every sample comes from
// the segment's ring through a RingCursor, so none is skipped however the polls fall (the ring
// holds ~10 s); a sample the ring overwrote first is counted, never invented. Nothing here
// blocks: the server calls poll() from its timer, at SCHED_OTHER, and the writer never waits
// for a reader. A segment that is absent is looked for again once a second, and a restarted
// cubed's new segment is mapped (the cursor starts at its sample 1).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/ring_cursor.hpp>

#include "channels.hpp"

namespace cubed::bridge {

// One message for every client subscribed to `channel`: the payload is shared, not copied.
struct Message {
  ChannelId channel;
  uint64_t timestamp_ns;  // the sample's own time (CLOCK_MONOTONIC), as Foxglove's receive time
  std::shared_ptr<const std::string> payload;
};

struct SourceNames {
  std::string state;       // the state segment
  std::string command;     // the motor command channel (read-only here)
  std::string motor;       // the motor driver's report channel
  std::string controller;  // the controller's status channel
};

// A Channel<T> that may not exist yet, or whose writer may restart: opened when it appears
// (at most once a second), read with the seqlock otherwise.
template <class T>
class OptionalChannel {
 public:
  explicit OptionalChannel(std::string name) : name_(std::move(name)) {}
  // The newest message, or nothing (no writer, none written yet, mid-write).
  std::optional<T> read(int64_t now_ns, bool* stopped = nullptr) {
    const bool looking = !reader_ || reader_->writer_state() == shm::WriterState::stopped;
    if (looking && now_ns >= next_open_ns_) {
      next_open_ns_ = now_ns + shm::kNsPerSecond;
      try {
        if (!reader_ || reader_->generation_changed()) reader_ = shm::ChannelReader<T>::open(name_);
      } catch (const std::exception&) {
        // Absent, or not ours to read: reported as absent.
      }
    }
    if (stopped != nullptr) *stopped = reader_ && reader_->writer_state() == shm::WriterState::stopped;
    T out{};
    if (!reader_ || reader_->read(out) != shm::ReadResult::ok || out.seq == 0) return std::nullopt;
    return out;
  }

 private:
  std::string name_;
  std::optional<shm::ChannelReader<T>> reader_;
  int64_t next_open_ns_ = 0;
};

class SegmentSource {
 public:
  // on_event: one line for the log when the segment is found, lost or replaced.
  SegmentSource(SourceNames names, std::function<void(const std::string&)> on_event);

  // Appends every message that became due since the last call: each new ring sample
  // (/cube/state), the last-second summaries when their window closed (/cube/jitter), the
  // controller when its status changed, at most once per call (/cube/controller), and the
  // counters once a second (/cube/status; `server` brings the clients and their drops).
  void poll(int64_t now_ns, const BridgeCounters& server, std::vector<Message>& out);

  [[nodiscard]] bool mapped() const noexcept { return reader_.has_value(); }
  [[nodiscard]] const SourceNames& names() const noexcept { return names_; }

 private:
  void open_or_reopen(int64_t now_ns);
  void read_ring(std::vector<Message>& out);
  void read_controller(int64_t now_ns, std::vector<Message>& out);

  SourceNames names_;
  std::function<void(const std::string&)> on_event_;
  std::optional<shm::SegmentReader> reader_;
  std::optional<shm::RingCursor> cursor_;
  int64_t next_look_ns_ = 0;
  bool said_waiting_ = false;
  uint32_t missed_edges_ = 0;
  uint64_t last_window_ns_ = 0;
  int64_t next_status_ns_ = 0;
  uint64_t last_controller_seq_ = 0;
  int64_t next_idle_controller_ns_ = 0;
  BridgeCounters counters_;
  OptionalChannel<shm::ControllerStatus> controller_;
  OptionalChannel<shm::MotorCommand> command_;
  OptionalChannel<shm::MotorReport> report_;
};

}  // namespace cubed::bridge
