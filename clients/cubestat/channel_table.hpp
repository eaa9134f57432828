#pragma once
// Every channel beside the state, like PX4's `uorb top`: per shared-memory object its kind, its
// writer (user and pid), whether that writer runs, its publish rate and the age of its newest
// message. The channels' names follow the state's ("<state>.command", ".motor", ".controller",
// as cube-balancer derives them by default). Each writer is judged by the monitors' one rule
// (shm/writer_view.hpp, cube-bridge's too). Reading is the channels' seqlocks (no syscall);
// finding a channel (once a second while it is absent, gone or stopped), its owner (once per
// generation) and whether the writer's process lives (shm::WriterWatch) are syscalls.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <cubed/shm/reader.hpp>

namespace cubed::cubestat {

struct ChannelRow {
  std::string name;                // "/cubed.state.command"
  std::string kind;                // "state", "MOTORCMD", ...
  std::string role;                // what it carries, for a reader who does not know the kinds
  bool present = false;            // mapped and valid
  std::string writer_user;         // the object's owner ("" if absent)
  int64_t writer_pid = 0;
  std::string writer;              // writer_word(): running, starting, late, gone, stopped
  std::optional<double> rate_hz;   // publishes per second since the last look
  std::optional<int64_t> age_ns;   // now - newest message's own time
  uint64_t messages = 0;           // publishes since the writer created it
  std::string refused;             // not present although something has the name: why (its owner)
};

class ChannelTable {
 public:
  // `state`: the open state segment (its name derives the others); `segment_writer_user`: the
  // user that writes it (cubestat --writer), trusted also as the motor report's writer (cubed
  // writes that on the simulated cube, cube-balancer on the real one).
  ChannelTable(const shm::SegmentReader& state, std::string segment_writer_user);
  ~ChannelTable();
  ChannelTable(const ChannelTable&) = delete;
  ChannelTable& operator=(const ChannelTable&) = delete;

  // One look at every channel; rates are over the time since the previous look.
  [[nodiscard]] std::vector<ChannelRow> look(int64_t now_ns);

 private:
  struct Probes;
  const shm::SegmentReader& state_;
  std::string writer_user_;
  std::unique_ptr<Probes> probes_;
};

// The table as text: a header line and one line per channel, each at most 80 columns; then, per
// refused channel, a line with the reason (an untrusted writer named).
[[nodiscard]] std::vector<std::string> channel_lines(const std::vector<ChannelRow>& rows);
[[nodiscard]] nlohmann::ordered_json channels_json(const std::vector<ChannelRow>& rows);

}  // namespace cubed::cubestat
