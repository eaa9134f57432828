#pragma once
// cubed's topics, as cube-bridge serves them live and cubestat --record writes them to MCAP:
// their ids, topics, JSON Schemas, and the JSON payload of each, built from what the segment
// and the controller's channels hold. Names carry their unit
// (phi_rad, wheel_speed_rad_s, p99_ns) so a plot's legend says what it shows; the names of
// /cube/state are cubestat --json's.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <cubed/shm/channel_watch.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer_view.hpp>

namespace cubed::topics {

// One channel (encoding "json", schema a JSON Schema document).
struct ChannelInfo {
  uint32_t id;
  std::string topic;
  std::string schema_name;
  std::string schema;  // the JSON Schema, as text
};

enum ChannelId : uint32_t {
  kStateChannel = 1,       // /cube/state: every sample of the ring, ~200 Hz
  kJitterChannel = 2,      // /cube/jitter: the loop's last-second latency summaries, 1 Hz
  kControllerChannel = 3,  // /cube/controller: the controller's status, command and motor report
  kStatusChannel = 4,      // /cube/status: the service's fault counters and the bridge's own, 1 Hz
};

[[nodiscard]] const std::vector<ChannelInfo>& channel_infos();
// The schema of one channel, as JSON (tests compare payloads with it).
[[nodiscard]] nlohmann::json channel_schema(ChannelId id);

// missed_edges: the State's count as read at this poll (ring samples do not carry it).
[[nodiscard]] nlohmann::ordered_json state_payload(const shm::RingSample& s, uint32_t missed_edges);
[[nodiscard]] nlohmann::ordered_json jitter_payload(const shm::Stats& stats);

// How a monitor sees a writer: the monitors' one rule (shm/writer_view.hpp), its word
// (shm::to_string) in the payloads' "writer" fields. Only a live writer's values are shown as
// current; a dead controller's last status ("motor on") is never repeated as if it were.
using shm::ChannelView;
using shm::WriterView;

struct ControllerInputs {
  ChannelView<shm::ControllerStatus> status;  // none: no controller publishes its status
  ChannelView<shm::MotorCommand> command;
  ChannelView<shm::MotorReport> report;
  int64_t now_ns = 0;
};
// A channel that is not live shows its writer's state instead of its claims: the mode is
// "none", "late", "gone" or "stopped", motor_enabled, brake, enable, the torques and the wheel
// speed null (unknown), and the reason says what the last status was and how old it is.
[[nodiscard]] nlohmann::ordered_json controller_payload(const ControllerInputs& in);

// What the reader itself counts (cube-bridge, or cubestat's recorder), for /cube/status.
struct BridgeCounters {
  uint64_t clients = 0;
  uint64_t samples_read = 0;     // ring samples read since start
  uint64_t ring_lost = 0;        // samples the ring overwrote before the bridge read them
  uint64_t messages_dropped = 0; // messages dropped from slow clients' queues, all clients
  uint64_t requests_refused = 0; // client requests answered with an error, all clients
  uint64_t clients_disconnected = 0;  // clients closed for exceeding a bound
  uint64_t clients_refused = 0;  // connections turned away: too many clients
  uint64_t segment_reopens = 0;  // a restarted cubed's new segment mapped
};
// writer: cubed as the bridge sees it, by the same rule as the channels' writers.
[[nodiscard]] nlohmann::ordered_json status_payload(const shm::Stats& stats, const shm::LivenessReport& live,
                                                    WriterView writer, uint64_t writer_flags,
                                                    const BridgeCounters& bridge);

}  // namespace cubed::topics
