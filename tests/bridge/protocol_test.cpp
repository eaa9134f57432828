// cube-bridge's pieces without a network: the message-data frame's bytes, the client requests
// it understands, the channels' payloads against their own schemas, and the configuration.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <variant>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "bridge_config.hpp"
#include "topics.hpp"
#include "config/config_error.hpp"
#include "protocol.hpp"
#include "session.hpp"

namespace cubed::bridge {
namespace {

using nlohmann::json;
using namespace topics;  // the payloads the bridge serves

TEST(Protocol, MessageDataHeaderIsOpcodeThenLittleEndianIdAndTimestamp) {
  const MessageDataHeader h = message_data_header(0x01020304U, 0x1122334455667788ULL);
  const MessageDataHeader expected = {0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  EXPECT_EQ(h, expected);
}

TEST(Protocol, ServerInfoAndAdvertiseAreTheSpecsShape) {
  const json info = json::parse(server_info_json("cube-bridge", "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "cube-bridge");
  EXPECT_TRUE(info["capabilities"].is_array());
  const json adv = json::parse(advertise_json(channel_infos()));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 4U);
  for (const json& c : adv["channels"]) {
    EXPECT_EQ(c["encoding"], "json");
    EXPECT_EQ(c["schemaEncoding"], "jsonschema");
    EXPECT_EQ(json::parse(c["schema"].get<std::string>())["type"], "object") << c["topic"];
  }
}

TEST(Protocol, ParsesSubscribeAndUnsubscribe) {
  const ClientRequest s = parse_client_request(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})");
  ASSERT_TRUE(std::holds_alternative<SubscribeRequest>(s));
  EXPECT_EQ(std::get<SubscribeRequest>(s).subscriptions.at(0).id, 7U);
  EXPECT_EQ(std::get<SubscribeRequest>(s).subscriptions.at(0).channel_id, 1U);
  const ClientRequest u = parse_client_request(R"({"op":"unsubscribe","subscriptionIds":[7,8]})");
  ASSERT_TRUE(std::holds_alternative<UnsubscribeRequest>(u));
  EXPECT_EQ(std::get<UnsubscribeRequest>(u).subscription_ids.size(), 2U);
  EXPECT_TRUE(std::holds_alternative<OtherRequest>(parse_client_request(R"({"op":"getParameters"})")));
  for (const char* bad : {"not json", "[]", R"({"op":1})", R"({"op":"subscribe"})",
                          R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                          R"({"op":"unsubscribe","subscriptionIds":["x"]})"})
    EXPECT_TRUE(std::holds_alternative<MalformedRequest>(parse_client_request(bad))) << bad;
}

// Every key of a payload is in its schema with the schema's type, and every required key is there.
void expect_matches(const json& payload, const json& schema, const std::string& path) {
  ASSERT_EQ(schema["type"], "object") << path;
  for (const auto& [key, value] : payload.items()) {
    ASSERT_TRUE(schema["properties"].contains(key)) << path << "." << key << " is not in the schema";
    const json& s = schema["properties"][key];
    if (s["type"] == "object") {
      expect_matches(value, s, path + "." + key);
      continue;
    }
    // "type": "number", or a list such as ["boolean", "null"].
    const json types = s["type"].is_array() ? s["type"] : json::array({s["type"]});
    bool ok = false;
    for (const json& t : types) {
      const std::string type = t;
      ok = ok || (type == "number"    ? value.is_number()
                  : type == "integer" ? value.is_number_integer()
                  : type == "boolean" ? value.is_boolean()
                  : type == "null"    ? value.is_null()
                                      : value.is_string());
    }
    EXPECT_TRUE(ok) << path << "." << key << " is not a " << types.dump();
  }
  for (const json& key : schema["required"]) EXPECT_TRUE(payload.contains(key)) << path << " lacks " << key;
}

TEST(Channels, PayloadsMatchTheirSchemas) {
  shm::RingSample s{};
  s.state.sample_seq = 42;
  s.state.edge_time_ns = 1'000'000;
  s.state.publish_time_ns = 1'100'000;
  s.state.phi = 0.1;
  s.state.status = shm::kValid | shm::kDriveFresh;
  const json state = json::parse(state_payload(s, 3).dump());
  expect_matches(state, channel_schema(kStateChannel), "state");
  EXPECT_EQ(state["sample_seq"], 42);
  EXPECT_EQ(state["valid"], true);
  EXPECT_EQ(state["sensor1_ok"], false);
  EXPECT_DOUBLE_EQ(state["edge_to_publish_s"].get<double>(), 100e-6);
  EXPECT_NEAR(state["phi_deg"].get<double>(), 5.7296, 1e-4);

  shm::Stats stats{};
  stats.last_second[shm::kWakeup].p99_ns = 12'000;
  const json jitter = json::parse(jitter_payload(stats).dump());
  expect_matches(jitter, channel_schema(kJitterChannel), "jitter");
  EXPECT_EQ(jitter["wakeup"]["p99_ns"], 12'000);

  ControllerInputs none;
  expect_matches(json::parse(controller_payload(none).dump()), channel_schema(kControllerChannel), "controller");
  ControllerInputs some;
  some.status.last = shm::ControllerStatus{};
  some.status.writer = WriterView::live;
  shm::set_text(some.status.last->mode_text, "balance");
  some.command.last = shm::MotorCommand{};
  some.report.last = shm::MotorReport{};
  const json c = json::parse(controller_payload(some).dump());
  expect_matches(c, channel_schema(kControllerChannel), "controller");
  EXPECT_EQ(c["mode"], "balance");
  EXPECT_EQ(c["live"], true);

  const shm::LivenessReport live{shm::Liveness::running, 1000, 42};
  BridgeCounters b;
  b.messages_dropped = 5;
  const json st = json::parse(status_payload(stats, live, WriterView::live, shm::kSimulated, b).dump());
  expect_matches(st, channel_schema(kStatusChannel), "status");
  EXPECT_EQ(st["simulated"], true);
  EXPECT_EQ(st["writer"], "live");
  EXPECT_EQ(st["bridge"]["messages_dropped"], 5);
}

// A controller, its command and the driver's report with the motor on, seen through each
// writer state: only a live one's claims are shown; otherwise its state, and what it last said.
TEST(Channels, OnlyALiveWritersMotorOnIsShown) {
  ControllerInputs in;
  in.now_ns = 5'000'000'000;
  shm::ControllerStatus s{};
  s.seq = 9;
  s.time_ns = in.now_ns - 2'000'000'000;
  s.torque_nm = 0.06;
  s.flags = shm::kControllerMotorEnabled | shm::kControllerBrakeOn;
  shm::set_text(s.mode_text, "spin-up");
  shm::set_text(s.reason_text, "none");
  in.status = {s, WriterView::live, 4242};
  in.command = {shm::MotorCommand{3, s.time_ns, 0.06, shm::kMotorEnable | shm::kBrakeOn, 0, 0, 0}, WriterView::live, 4242};
  in.report = {shm::MotorReport{4, s.time_ns, 12.5, 0.06, 3, shm::kReportMotorEnabled | shm::kReportBrakeOn, 0},
               WriterView::live, 4242};
  const json live = json::parse(controller_payload(in).dump());
  EXPECT_EQ(live["mode"], "spin-up");
  EXPECT_EQ(live["motor_enabled"], true);
  EXPECT_EQ(live["command"]["enable"], true);
  EXPECT_EQ(live["motor"]["enabled"], true);
  for (const WriterView v : {WriterView::late, WriterView::gone, WriterView::stopped}) {
    in.status.writer = in.command.writer = in.report.writer = v;
    const json j = json::parse(controller_payload(in).dump());
    expect_matches(j, channel_schema(kControllerChannel), "controller");
    const std::string name = shm::to_string(v);
    EXPECT_EQ(j["live"], false) << name;
    EXPECT_EQ(j["writer"], name);
    EXPECT_EQ(j["mode"], name);
    EXPECT_EQ(j["writer_pid"], 4242);
    for (const char* claim : {"motor_enabled", "brake", "holding", "torque_nm"})
      EXPECT_TRUE(j[claim].is_null()) << name << ": " << claim << " " << j[claim];
    for (const char* claim : {"enable", "brake", "torque_nm"})
      EXPECT_TRUE(j["command"][claim].is_null()) << name << ": command." << claim;
    for (const char* claim : {"enabled", "brake", "applied_torque_nm", "wheel_speed_rad_s"})
      EXPECT_TRUE(j["motor"][claim].is_null()) << name << ": motor." << claim;
    EXPECT_EQ(j["motor"]["watchdog"], name);
    const std::string reason = j["reason"];
    EXPECT_NE(reason.find("pid 4242"), std::string::npos) << reason;
    EXPECT_NE(reason.find("spin-up, motor on, torque 0.060 N m"), std::string::npos) << reason;
    EXPECT_NE(reason.find("2.0 s old"), std::string::npos) << reason;
  }
  in = ControllerInputs{};
  const json none = json::parse(controller_payload(in).dump());
  expect_matches(none, channel_schema(kControllerChannel), "controller");
  EXPECT_EQ(none["present"], false);
  EXPECT_EQ(none["mode"], "none");
  EXPECT_EQ(none["reason"], "no controller");
  EXPECT_EQ(none["motor"]["watchdog"], "absent");
}

TEST(Protocol, ARequestWithTooManyIdsIsRefusedWhole) {
  std::string subscribe = R"({"op":"subscribe","subscriptions":[)";
  std::string unsubscribe = R"({"op":"unsubscribe","subscriptionIds":[)";
  for (std::size_t i = 0; i <= kMaxIdsPerRequest; ++i) {
    subscribe += (i ? "," : "") + std::string(R"({"id":)") + std::to_string(i) + R"(,"channelId":1})";
    unsubscribe += (i ? "," : "") + std::to_string(i);
  }
  const ClientRequest s = parse_client_request(subscribe + "]}");
  ASSERT_TRUE(std::holds_alternative<MalformedRequest>(s));
  EXPECT_NE(std::get<MalformedRequest>(s).error.find("33 subscriptions in one request, at most 32"), std::string::npos);
  EXPECT_TRUE(std::holds_alternative<MalformedRequest>(parse_client_request(unsubscribe + "]}")));
}

TEST(Protocol, ARepliesQuoteIsBoundedAndAlwaysValidJson) {
  EXPECT_EQ(echo("getParameters"), "getParameters");
  const std::string long_op(60'000, 'x');
  EXPECT_EQ(echo(long_op), std::string(kMaxEchoBytes, 'x') + "...");
  // A cut never splits a character: 39 ASCII bytes, then a 2-byte one across the bound.
  const std::string utf8 = std::string(kMaxEchoBytes - 1, 'a') + "\xc3\xa9" + "tail";
  EXPECT_EQ(echo(utf8), std::string(kMaxEchoBytes - 1, 'a') + "...");
  const std::string reply = status_json(1, "op \"" + echo(long_op) + "\"");
  EXPECT_LT(reply.size(), 150U);
  const json replaced = json::parse(status_json(2, "bad \xff\xfe bytes"), nullptr, false);  // no throw either
  EXPECT_FALSE(replaced.is_discarded());
  // A deeply nested request is refused, not a crash (the parser and the destructor iterate).
  EXPECT_TRUE(std::holds_alternative<MalformedRequest>(parse_client_request(std::string(60'000, '['))));
  const std::string nested = R"({"op":)" + std::string(30'000, '[') + std::string(30'000, ']') + "}";
  EXPECT_TRUE(std::holds_alternative<MalformedRequest>(parse_client_request(nested)));
}

// The connection's replies fit well within the unread-replies bound (session.hpp).
TEST(Protocol, TheGreetingFitsTheRepliesBound) {
  const std::size_t greeting = server_info_json("cube-bridge", "1-1").size() + advertise_json(channel_infos()).size();
  std::printf("serverInfo + advertise: %zu bytes\n", greeting);
  EXPECT_LT(greeting, Session::kMaxControlBytes / 2);
}

TEST(Config, ListenAddresses) {
  EXPECT_EQ(parse_listen("127.0.0.1:8765")->port, 8765);
  EXPECT_EQ(parse_listen("0.0.0.0:0")->address, "0.0.0.0");
  EXPECT_EQ(parse_listen("[::1]:8765")->address, "::1");
  for (const char* bad : {"", "8765", "127.0.0.1", "127.0.0.1:", "127.0.0.1:65536", "cube:8765", "::1:8765", ":8765",
                          "127.0.0.1:87x"})
    EXPECT_FALSE(parse_listen(bad).has_value()) << bad;
}

TEST(Config, ShippedFileLoadsWithTheDefaults) {
  const BridgeConfig c = load_bridge_config(std::string(CUBED_SOURCE_DIR) + "/config/bridge.toml");
  const BridgeConfig d;
  EXPECT_EQ(c.listen, "127.0.0.1:8765");
  EXPECT_EQ(c.max_clients, d.max_clients);
  EXPECT_EQ(c.queue_messages, d.queue_messages);
  EXPECT_EQ(c.poll_ms, d.poll_ms);
  EXPECT_EQ(c.state, "/cubed.state");
  EXPECT_EQ(c.controller_channel(), "/cubed.state.controller");
}

// bridge.toml.d/*.toml after bridge.toml, as cubed.toml's drop-ins: the lab network's listen
// address kept in a file of its own, an error in it named there.
TEST(Config, DropInsOverrideAndAreNamedInErrors) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bridge_dropins." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "bridge.toml.d");
  std::ofstream(dir / "bridge.toml") << "[server]\nlisten = \"127.0.0.1:8765\"\nmax_clients = 4\n";
  std::ofstream(dir / "bridge.toml.d" / "50-listen.toml") << "[server]\nlisten = \"0.0.0.0:8765\"\n";
  const BridgeConfig c = load_bridge_config((dir / "bridge.toml").string());
  EXPECT_EQ(c.listen, "0.0.0.0:8765");
  EXPECT_EQ(c.max_clients, 4U);
  std::ofstream(dir / "bridge.toml.d" / "60-bad.toml") << "[server]\nmax_clients = 0\n";
  try {
    (void)load_bridge_config((dir / "bridge.toml").string());
    ADD_FAILURE() << "max_clients = 0 in a drop-in was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("60-bad.toml:2:"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Config, ErrorsNameTheKey) {
  try {
    (void)parse_bridge_config("[server]\nlisten = \"cube:8765\"\n", "t.toml");
    FAIL() << "accepted a host name";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.toml:2:1: server.listen"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_bridge_config("[server]\nmax_clients = 0\n", "t.toml"), config::ConfigError);
  EXPECT_THROW((void)parse_bridge_config("[server]\nlistne = \"127.0.0.1:1\"\n", "t.toml"), config::ConfigError);
}

// The shipped Foxglove layout plots only fields that the channels have.
TEST(Layout, EveryPlottedPathIsAChannelField) {
  std::ifstream in(std::string(CUBED_SOURCE_DIR) + "/docs/foxglove-layout.json");
  ASSERT_TRUE(in);
  const json layout = json::parse(in);
  std::map<std::string, json> schemas;
  for (const ChannelInfo& c : channel_infos()) schemas[c.topic] = json::parse(c.schema);
  int paths = 0;
  for (const auto& [panel, config] : layout["configById"].items()) {
    if (config.contains("topicPath")) {
      EXPECT_TRUE(schemas.count(config["topicPath"])) << panel;
    }
    if (!config.contains("paths")) continue;
    for (const json& p : config["paths"]) {
      const std::string value = p["value"];
      const std::size_t dot = value.find('.');
      ASSERT_TRUE(schemas.count(value.substr(0, dot))) << panel << ": " << value;
      const json* node = &schemas[value.substr(0, dot)];
      for (std::size_t at = dot; at != std::string::npos;) {
        const std::size_t next = value.find('.', at + 1);
        const std::string key = value.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
        ASSERT_TRUE((*node)["properties"].contains(key)) << panel << ": " << value;
        node = &(*node)["properties"][key];
        at = next;
      }
      EXPECT_NE((*node)["type"], "object") << value;
      ++paths;
    }
  }
  EXPECT_GE(paths, 5);
}

}  // namespace
}  // namespace cubed::bridge
