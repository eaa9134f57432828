#pragma once
// The Foxglove WebSocket protocol, subprotocol "foxglove.websocket.v1", as far as cube-bridge
// speaks it: the server's JSON text messages (serverInfo, advertise, status), the binary
// message-data frame, and the two client requests a viewer sends (subscribe, unsubscribe).
// No I/O here: each function builds or parses one message.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "topics.hpp"

namespace cubed::bridge {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

// One advertised channel: cubed's topics (topics.hpp).
using topics::ChannelInfo;

[[nodiscard]] std::string server_info_json(std::string_view name, std::string_view session_id);
[[nodiscard]] std::string advertise_json(const std::vector<ChannelInfo>& channels);
// level: 0 info, 1 warning, 2 error.
[[nodiscard]] std::string status_json(int level, std::string_view message);

// What a client sent, as a status reply may quote it: at most kMaxEchoBytes (cut at a UTF-8
// character), "..." when cut. A reply never grows with the request.
inline constexpr std::size_t kMaxEchoBytes = 40;
[[nodiscard]] std::string echo(std::string_view text);

// The largest request frame read; a larger one closes the client (a viewer's are < 2 KiB).
inline constexpr std::size_t kMaxRequestBytes = 64 * 1024;
// Subscriptions (or ids to unsubscribe) in one request; a request with more is refused whole,
// before any is built. A viewer subscribes each channel (4) once.
inline constexpr std::size_t kMaxIdsPerRequest = 32;

// Message data: opcode 0x01, uint32 subscription id, uint64 receive timestamp (ns), both
// little-endian, then the payload. The header is kept apart so one payload serves every client.
inline constexpr uint8_t kMessageDataOpcode = 0x01;
inline constexpr std::size_t kMessageDataHeaderSize = 1 + 4 + 8;
using MessageDataHeader = std::array<uint8_t, kMessageDataHeaderSize>;
[[nodiscard]] MessageDataHeader message_data_header(uint32_t subscription_id, uint64_t timestamp_ns) noexcept;

struct Subscription {
  uint32_t id;  // chosen by the client
  uint32_t channel_id;
};
struct SubscribeRequest {
  std::vector<Subscription> subscriptions;
};
struct UnsubscribeRequest {
  std::vector<uint32_t> subscription_ids;
};
// An op this server does not implement (parameters, services, ...): answered with a status.
struct OtherRequest {
  std::string op;
};
// Not JSON, or not the shape the protocol gives the op: `error` says what.
struct MalformedRequest {
  std::string error;
};
using ClientRequest = std::variant<SubscribeRequest, UnsubscribeRequest, OtherRequest, MalformedRequest>;

[[nodiscard]] ClientRequest parse_client_request(std::string_view text);

}  // namespace cubed::bridge
