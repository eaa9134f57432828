#include "protocol.hpp"

#include <nlohmann/json.hpp>

namespace cubed::bridge {

using nlohmann::json;

std::string server_info_json(std::string_view name, std::string_view session_id) {
  // No capabilities: the bridge only publishes; clients cannot publish, call or set anything.
  const json j = {{"op", "serverInfo"},
                  {"name", name},
                  {"capabilities", json::array()},
                  {"supportedEncodings", json::array()},
                  {"metadata", json::object()},
                  {"sessionId", session_id}};
  return j.dump();
}

std::string advertise_json(const std::vector<topics::ChannelInfo>& channels) {
  json list = json::array();
  for (const topics::ChannelInfo& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "json"},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", "jsonschema"}});
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string status_json(int level, std::string_view message) {
  // replace: a message is never refused for its bytes (invalid UTF-8 becomes U+FFFD).
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump(-1, ' ', false,
                                                                               json::error_handler_t::replace);
}

std::string echo(std::string_view text) {
  if (text.size() <= kMaxEchoBytes) return std::string(text);
  std::size_t n = kMaxEchoBytes;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;  // not inside a character
  return std::string(text.substr(0, n)) + "...";
}

MessageDataHeader message_data_header(uint32_t subscription_id, uint64_t timestamp_ns) noexcept {
  MessageDataHeader h{};
  h[0] = kMessageDataOpcode;
  for (std::size_t i = 0; i < 4; ++i) h[1 + i] = static_cast<uint8_t>(subscription_id >> (8 * i));
  for (std::size_t i = 0; i < 8; ++i) h[5 + i] = static_cast<uint8_t>(timestamp_ns >> (8 * i));
  return h;
}

namespace {

bool is_u32(const json& v) { return v.is_number_unsigned() && v.get<uint64_t>() <= UINT32_MAX; }

ClientRequest parse_subscribe(const json& j) {
  const auto it = j.find("subscriptions");
  if (it == j.end() || !it->is_array()) return MalformedRequest{"subscribe: no array \"subscriptions\""};
  if (it->size() > kMaxIdsPerRequest)
    return MalformedRequest{"subscribe: " + std::to_string(it->size()) + " subscriptions in one request, at most " +
                            std::to_string(kMaxIdsPerRequest)};
  SubscribeRequest r;
  for (const json& s : *it) {
    if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !is_u32(s["id"]) || !is_u32(s["channelId"]))
      return MalformedRequest{"subscribe: each subscription needs integer \"id\" and \"channelId\""};
    r.subscriptions.push_back({s["id"].get<uint32_t>(), s["channelId"].get<uint32_t>()});
  }
  return r;
}

ClientRequest parse_unsubscribe(const json& j) {
  const auto it = j.find("subscriptionIds");
  if (it == j.end() || !it->is_array()) return MalformedRequest{"unsubscribe: no array \"subscriptionIds\""};
  if (it->size() > kMaxIdsPerRequest)
    return MalformedRequest{"unsubscribe: " + std::to_string(it->size()) + " ids in one request, at most " +
                            std::to_string(kMaxIdsPerRequest)};
  UnsubscribeRequest r;
  for (const json& id : *it) {
    if (!is_u32(id)) return MalformedRequest{"unsubscribe: \"subscriptionIds\" must be integers"};
    r.subscription_ids.push_back(id.get<uint32_t>());
  }
  return r;
}

}  // namespace

ClientRequest parse_client_request(std::string_view text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return MalformedRequest{"not a JSON object"};
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return MalformedRequest{"no string \"op\""};
  const std::string name = op->get<std::string>();
  if (name == "subscribe") return parse_subscribe(j);
  if (name == "unsubscribe") return parse_unsubscribe(j);
  return OtherRequest{name};
}

}  // namespace cubed::bridge
