#include "bridge_config.hpp"

#include <charconv>

#include <boost/asio/ip/address.hpp>
#include <toml++/toml.h>

#include "config/config_error.hpp"
#include "config/config_file.hpp"
#include "config/config_layers.hpp"
#include "config/table_reader.hpp"

namespace cubed::bridge {
namespace {

using config::TableReader;

bool shm_name(const std::string& n) {
  return n.size() >= 2 && n.size() <= 255 && n.front() == '/' && n.find('/', 1) == std::string::npos;
}
bool shm_name_or_empty(const std::string& n) { return n.empty() || shm_name(n); }
bool listen_address(const std::string& s) { return parse_listen(s).has_value(); }

BridgeConfig read(const toml::table& root_table, const std::string& name) {
  BridgeConfig c;
  c.path = name;
  TableReader root(name, &root_table, "", {1, 1});
  TableReader server = root.table("server");
  server.string("listen", c.listen, listen_address, "\"address:port\", e.g. \"127.0.0.1:8765\" or \"0.0.0.0:8765\"");
  server.integer("max_clients", c.max_clients, 1, 64, "number of clients");
  server.integer("queue_messages", c.queue_messages, 16, 65536, "number of messages");
  server.integer("poll_ms", c.poll_ms, 1, 1000, "milliseconds");
  server.finish();
  TableReader ch = root.table("channels");
  ch.string("state", c.state, shm_name, "a POSIX shm name: \"/\" then 1..254 characters without another \"/\"");
  ch.string("command", c.command, shm_name_or_empty, "\"\" (state + \".command\") or a POSIX shm name");
  ch.string("motor", c.motor, shm_name_or_empty, "\"\" (state + \".motor\") or a POSIX shm name");
  ch.string("controller", c.controller, shm_name_or_empty, "\"\" (state + \".controller\") or a POSIX shm name");
  ch.finish();
  root.finish();
  return c;
}

}  // namespace

std::optional<ListenAddress> parse_listen(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  std::string host = text.substr(0, colon);
  const std::string port = text.substr(colon + 1);
  if (host.front() == '[') {
    if (host.back() != ']') return std::nullopt;
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string::npos) {
    return std::nullopt;  // IPv6 needs its brackets
  }
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value > 65535) return std::nullopt;
  boost::system::error_code bad;
  (void)boost::asio::ip::make_address(host, bad);
  if (bad) return std::nullopt;
  return ListenAddress{host, static_cast<uint16_t>(value)};
}

BridgeConfig parse_bridge_config(std::string_view text, const std::string& name) {
  return read(config::parse_toml(text, name), name);
}

// As cubed's and cube-balancer's: the file and its drop-ins (bridge.toml.d/*.toml), each a
// regular file below the size limit, never a FIFO or /dev/zero.
BridgeConfig load_bridge_config(const std::string& path) { return read(config::read_layered_toml(path).document, path); }

}  // namespace cubed::bridge
