// cube-bridge's configuration: config/bridge.toml, read with service/config's TableReader
// (typed, range-checked keys; unknown keys rejected; errors name file:line:column and key).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace cubed::bridge {

inline constexpr const char* kDefaultConfigPath = "/etc/cubed/bridge.toml";
inline constexpr const char* kDefaultListen = "127.0.0.1:8765";

struct ListenAddress {
  std::string address;  // an IPv4 or IPv6 address, e.g. "127.0.0.1", "0.0.0.0", "::1"
  uint16_t port = 8765; // 0 = any free port (tests)
};
// "127.0.0.1:8765", "0.0.0.0:8765", "[::1]:8765"; nothing if it is not one.
[[nodiscard]] std::optional<ListenAddress> parse_listen(const std::string& text);

struct BridgeConfig {
  // [server]
  std::string listen = kDefaultListen;
  uint32_t max_clients = 16;
  uint32_t queue_messages = 1024;
  uint32_t poll_ms = 10;
  // [channels]
  std::string state = "/cubed.state";
  std::string command;     // "" = state + ".command"
  std::string motor;       // "" = state + ".motor"
  std::string controller;  // "" = state + ".controller"
  std::string path;

  [[nodiscard]] std::string command_channel() const { return command.empty() ? state + ".command" : command; }
  [[nodiscard]] std::string motor_channel() const { return motor.empty() ? state + ".motor" : motor; }
  [[nodiscard]] std::string controller_channel() const {
    return controller.empty() ? state + ".controller" : controller;
  }
};

// Throws config::ConfigError (file, line, key, found, expected).
BridgeConfig load_bridge_config(const std::string& path);
BridgeConfig parse_bridge_config(std::string_view text, const std::string& name);

}  // namespace cubed::bridge
