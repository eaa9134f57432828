#pragma once
// The reading side of cube-bridge and of cubestat's MCAP recorder: cubed's state segment and the controller's channels, all
// mapped read-only through cubed::shm, turned into channel messages. Every sample comes from
// the segment's ring through a RingCursor, so none is skipped however the polls fall (the ring
// holds ~10 s); a sample the ring overwrote first is counted, never invented. Nothing here
// blocks: the bridge's server calls poll() from its timer, at SCHED_OTHER, and the writer never waits
// for a reader. A segment that is absent is looked for again once a second, and a restarted
// cubed's new segment is mapped (the cursor starts at its sample 1). Every writer (cubed's and the
// controller's channels') is seen by the monitors' one rule (shm/writer_view.hpp), each channel
// through a shm::ChannelWatch, which also follows a restarted writer.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <cubed/shm/channel_watch.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/ring_cursor.hpp>
#include <cubed/shm/writer_view.hpp>

#include "topics.hpp"

namespace cubed::topics {

// One message for every client subscribed to `channel`: the payload is shared, not copied.
struct Message {
  ChannelId channel;
  uint64_t timestamp_ns;  // the sample's own time (CLOCK_MONOTONIC), as Foxglove's receive time
  std::shared_ptr<const std::string> payload;
  uint64_t sample_seq = 0;  // /cube/state: the sample's number (a recording's message sequence)
};

struct SourceNames {
  std::string state;       // the state segment
  std::string command;     // the motor command channel (read-only here)
  std::string motor;       // the motor driver's report channel
  std::string controller;  // the controller's status channel
  std::string writer_user = shm::kServiceUser;  // the user cubed runs as: a segment of anyone else is refused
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
  // What it read and lost so far (samples_read, ring_lost, segment_reopens).
  [[nodiscard]] const BridgeCounters& counters() const noexcept { return counters_; }

 private:
  void open_or_reopen(int64_t now_ns);
  void read_ring(std::vector<Message>& out);
  void read_controller(int64_t now_ns, std::vector<Message>& out);
  [[nodiscard]] WriterView state_writer(int64_t now_ns) noexcept;

  SourceNames names_;
  std::function<void(const std::string&)> on_event_;
  std::optional<shm::SegmentReader> reader_;
  std::optional<shm::RingCursor> cursor_;
  int64_t next_look_ns_ = 0;
  bool said_waiting_ = false;
  uint32_t missed_edges_ = 0;
  std::optional<int64_t> newest_publish_ns_;  // of the newest State read whole from this segment
  shm::WriterWatch state_watch_;
  uint64_t last_window_ns_ = 0;
  shm::Stats last_stats_{};  // the newest read whole
  int64_t next_status_ns_ = 0;
  uint64_t last_controller_seq_ = 0;
  int64_t next_idle_controller_ns_ = 0;
  WriterView last_controller_writer_ = WriterView::none;
  int64_t last_controller_pid_ = 0;
  BridgeCounters counters_;
  shm::ChannelWatch<shm::ControllerStatus> controller_;
  shm::ChannelWatch<shm::MotorCommand> command_;
  shm::ChannelWatch<shm::MotorReport> report_;
};

}  // namespace cubed::topics
