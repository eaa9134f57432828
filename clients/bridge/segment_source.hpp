#pragma once
// The reading side of the bridge: cubed's state segment and the controller's channels, all
// mapped read-only through cubed::shm, turned into channel messages. Every sample comes from
// the segment's ring through a RingCursor, so none is skipped however the polls fall (the ring
// holds ~10 s); a sample the ring overwrote first is counted, never invented. Nothing here
// blocks: the server calls poll() from its timer, at SCHED_OTHER, and the writer never waits
// for a reader. A segment that is absent is looked for again once a second, and a restarted
// cubed's new segment is mapped (the cursor starts at its sample 1).
#include <sys/types.h>

#include <algorithm>
#include <cstdint>
#include <exception>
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
#include <cubed/shm/writer_process.hpp>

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

// A Channel<T> that may not exist yet, whose writer may die or restart. T carries seq (0:
// nothing written) and time_ns (its write time). Each read is a seqlock read; the rest is
// syscalls, rate-limited, on this SCHED_OTHER thread:
//   - a message older than late_after() (10 of the writer's periods, at least 50 ms; a busy
//     read, the writer died mid-write, ages the same way) makes the writer late, and its
//     process is checked (/proc, its start time against the channel's creation: a reused pid
//     is not it) every kCheckEveryNs; a process gone makes the writer gone;
//   - while there is no channel, or its writer is gone or stopped, the name is looked at once
//     a second, and a new generation (a restarted writer) is mapped in place of the old.
template <class T>
class WatchedChannel {
 public:
  static constexpr int64_t kMinLateNs = 50'000'000;
  static constexpr int64_t kLatePeriods = 10;
  static constexpr int64_t kCheckEveryNs = 100'000'000;
  static constexpr int64_t kLookEveryNs = shm::kNsPerSecond;

  explicit WatchedChannel(std::string name) : name_(std::move(name)) {}

  [[nodiscard]] ChannelView<T> read(int64_t now_ns) {
    const bool looking = !reader_ || gone_ || reader_->writer_state() == shm::WriterState::stopped;
    if (looking && now_ns >= next_look_ns_) {
      next_look_ns_ = now_ns + kLookEveryNs;
      try {
        if (!reader_ || reader_->generation_changed()) {
          reader_.emplace(shm::ChannelReader<T>::open(name_));
          last_.reset();
          gone_ = false;
          next_check_ns_ = 0;
        }
      } catch (const std::exception&) {
        // Absent, half-created or not ours to read: shown as it was (none, or gone).
      }
    }
    ChannelView<T> v;
    if (!reader_) return v;
    v.pid = reader_->header().writer_pid;
    T out{};
    if (reader_->read(out) == shm::ReadResult::ok && out.seq != 0) last_ = out;
    v.last = last_;
    if (reader_->writer_state() == shm::WriterState::stopped) {
      v.writer = WriterView::stopped;
      return v;
    }
    if (!last_) return v;  // none: the channel exists, nothing written yet
    if (!gone_ && now_ns - last_->time_ns <= late_after()) {
      v.writer = WriterView::live;
      return v;
    }
    if (!gone_ && now_ns >= next_check_ns_) {
      next_check_ns_ = now_ns + kCheckEveryNs;
      gone_ = !shm::alive_since(static_cast<pid_t>(v.pid), reader_->header().created_time_ns);
    }
    v.writer = gone_ ? WriterView::gone : WriterView::late;
    return v;
  }

  [[nodiscard]] int64_t late_after() const noexcept {
    return std::max(kMinLateNs, kLatePeriods * reader_->header().period_ns);
  }

 private:
  std::string name_;
  std::optional<shm::ChannelReader<T>> reader_;
  std::optional<T> last_;  // the newest message read from this generation
  bool gone_ = false;      // its process is gone: never live again; a new generation replaces it
  int64_t next_look_ns_ = 0;
  int64_t next_check_ns_ = 0;
};

class SegmentSource {
 public:
  // on_event: one line for the log when the segment is found, lost or replaced.
  SegmentSource(SourceNames names, std::function<void(const std::string&)> on_event);

  // Appends every message that became due since the last call: each new ring sample
  // (/cube/state), the last-second summaries when their window closed (/cube/jitter), the
  // controller when its live status changed, at most once per call, or, while it is not
  // live, at once when that changes and then once a second (/cube/controller), and the
  // counters once a second (/cube/status; `server` brings the clients' counters).
  void poll(int64_t now_ns, const BridgeCounters& server, std::vector<Message>& out);

  [[nodiscard]] bool mapped() const noexcept { return reader_.has_value(); }
  [[nodiscard]] const SourceNames& names() const noexcept { return names_; }

 private:
  void open_or_reopen(int64_t now_ns);
  void read_ring(std::vector<Message>& out);
  void read_controller(int64_t now_ns, std::vector<Message>& out);
  [[nodiscard]] WriterView state_writer(const shm::LivenessReport& live) const noexcept;

  SourceNames names_;
  std::function<void(const std::string&)> on_event_;
  std::optional<shm::SegmentReader> reader_;
  std::optional<shm::RingCursor> cursor_;
  int64_t next_look_ns_ = 0;
  bool said_waiting_ = false;
  uint32_t missed_edges_ = 0;
  uint64_t last_window_ns_ = 0;
  shm::Stats last_stats_{};  // the newest read whole
  int64_t next_status_ns_ = 0;
  uint64_t last_controller_seq_ = 0;
  int64_t next_idle_controller_ns_ = 0;
  WriterView last_controller_writer_ = WriterView::none;
  int64_t last_controller_pid_ = 0;
  BridgeCounters counters_;
  WatchedChannel<shm::ControllerStatus> controller_;
  WatchedChannel<shm::MotorCommand> command_;
  WatchedChannel<shm::MotorReport> report_;
};

}  // namespace cubed::bridge
