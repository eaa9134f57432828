// cube-bridge: cubed's state, live in Foxglove. Start-up order:
//   1. configuration, validated whole (exit 2 on a usage or configuration error);
//   2. the listening socket (exit 1 if the address cannot be bound);
//   3. the state segment and the controller's channels, read-only, looked for once a second
//      until they appear (the bridge may start before cubed);
//   4. serve until SIGTERM/SIGINT (exit 0).
#include <sched.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <CLI/CLI.hpp>

#include "cli/command_line.hpp"
#include "bridge_config.hpp"
#include "config/config_error.hpp"
#include "segment_source.hpp"
#include "server.hpp"

namespace {

void say(const std::string& line) {
  std::fprintf(stderr, "cube-bridge: %s\n", line.c_str());
  std::fflush(stderr);
}

// The bridge must never compete with the loop: whatever started it, it runs at SCHED_OTHER.
void ensure_sched_other() {
  if (sched_getscheduler(0) == SCHED_OTHER) return;
  const sched_param p{};
  if (sched_setscheduler(0, SCHED_OTHER, &p) == 0) say("started with a real-time policy: now SCHED_OTHER");
}

// What to type into Foxglove: the bound address, or this host's name for a wildcard address.
std::string foxglove_url(const boost::asio::ip::tcp::endpoint& ep) {
  std::string host = ep.address().to_string();
  if (ep.address().is_unspecified()) {
    char name[256] = {};
    host = gethostname(name, sizeof name - 1) == 0 && name[0] != '\0' ? name : "cube";
  } else if (ep.address().is_v6()) {
    host = "[" + host + "]";
  }
  return "ws://" + host + ":" + std::to_string(ep.port());
}

constexpr const char* kDescription =
    "cube-bridge: cubed's state, live in Foxglove (Foxglove WebSocket protocol).\n\n"
    "Maps cubed's state segment read-only, reads every sample through its ring (none skipped,\n"
    "none repeated), and serves them to Foxglove over the WebSocket subprotocol\n"
    "foxglove.websocket.v1, JSON messages with JSON Schemas, on these channels:\n"
    "  /cube/state       every sample (~200 Hz): sample_seq, phi_rad, phi_dot_rad_s,\n"
    "                    phi_ddot_rad_s2, theta_rad, wheel_speed_rad_s, motor_torque_nm, the\n"
    "                    status bits as booleans; timestamp = the sample's data-ready edge\n"
    "  /cube/jitter      the loop's last-second latency summaries (period, wakeup, bus,\n"
    "                    processing, total: p50/p99/p999/max ns), once a second\n"
    "  /cube/controller  the controller's mode, reason and torque, its motor command and the\n"
    "                    driver's report, whenever the controller writes its status; each\n"
    "                    with \"writer\": live, late, gone, stopped or none (below)\n"
    "  /cube/status      cubed's fault counters and liveness (\"writer\": live, late, gone,\n"
    "                    stopped or none), and the bridge's own counters (clients, ring_lost,\n"
    "                    messages_dropped, requests_refused, clients_disconnected,\n"
    "                    clients_refused), once a second\n"
    "Timestamps are CLOCK_MONOTONIC: Foxglove shows them as a date in 1970 plus the uptime.\n\n"
    "Open it in Foxglove: Open connection -> Foxglove WebSocket -> ws://cube:8765 (the cube's\n"
    "host name; on the machine itself ws://127.0.0.1:8765). Then Layout -> Import from file:\n"
    "/usr/share/doc/cubed/docs/foxglove-layout.json (docs/ in the source) plots phi,\n"
    "phi_dot, phi_ddot, wheel speed and torque beside a table of the state.\n\n"
    "It listens on 127.0.0.1:8765 unless [server] listen or --listen says otherwise; give\n"
    "0.0.0.0:8765 explicitly to reach a cube on the lab network (the protocol has no\n"
    "authentication: anyone who can connect sees the state). Nobody can change anything: a\n"
    "client can only subscribe and unsubscribe; every other request, and any binary message,\n"
    "is refused with a status reply.\n\n"
    "It never disturbs the service: it runs at SCHED_OTHER, maps everything read-only (cubed\n"
    "never waits for a reader), and polls every [server] poll_ms.\n\n"
    "@BOUNDS@\n\n"
    "A monitor never shows a dead writer as live. A writer (cubed, or a channel's) is live\n"
    "while its newest message is recent (within 10 of its periods, at least 50 ms: cubestat's\n"
    "rule too); otherwise late if its process lives (hung, or stopped by a signal), gone if it\n"
    "exited or was killed (kill -9; its process is looked at when it is first seen and when it\n"
    "stops being live), stopped if it shut down, none if it wrote nothing yet. While the controller is not live, /cube/controller says so in\n"
    "\"mode\" (late, gone, stopped, none), its \"reason\" tells its last status and how old it\n"
    "is, and motor_enabled, brake, torque (and the command's and driver's likewise) are null,\n"
    "not the dead controller's last \"motor on\".\n\n"
    "If cubed is not running yet, it waits, looking for the segment once a second; when cubed\n"
    "restarts, it maps the new segment and goes on, its clients connected. Under its systemd\n"
    "unit (PartOf=cubed.service) it is restarted with cubed instead, and clients reconnect. A controller or\n"
    "driver that is gone or stopped is looked for once a second: a restarted one is followed.\n\n"
    "Exit status: 0 after SIGTERM/SIGINT (--check-config: the file is valid); 1 the address\n"
    "cannot be bound, or another failure; 2 usage or configuration error.";

// The per-client bounds (session.hpp, server.hpp), stated from the constants the code uses.
std::string bounds_text() {
  using cubed::bridge::Server;
  using cubed::bridge::Session;
  const auto n = [](auto v) { return std::to_string(v); };
  const auto kib = [](std::size_t bytes) { return std::to_string(bytes / 1024) + " KiB"; };
  return "At most [server] max_clients clients at once (one more is answered 503; beyond " + n(Server::kMaxRefusing) +
         " more\n"
         "at once, connections are closed unanswered). Whatever a client does, what it costs is\n"
         "bounded, so it cannot make the bridge lose samples for the others or grow without bound\n"
         "(each counted in /cube/status):\n"
         "  - at most " + n(Session::kMaxSubscriptions) + " subscriptions per client and " +
         n(cubed::bridge::kMaxIdsPerRequest) + " ids per request (a request with more is\n"
         "    refused whole); a subscription id already in use, or repeated, is refused;\n"
         "  - requests of at most " + kib(cubed::bridge::kMaxRequestBytes) + " (a larger one closes the client), read at most " +
         n(Session::kRequestBurst) + " at once\n"
         "    and " + n(Session::kRequestsPerSecond) + " per second: beyond that the client's next request waits in its socket;\n"
         "  - one status reply per refused request (requests_refused), quoting at most " + n(cubed::bridge::kMaxEchoBytes) +
         " bytes\n"
         "    of it; a client with more than " + n(Session::kMaxControl) + " replies or " + kib(Session::kMaxControlBytes) +
         " of them unread is disconnected\n"
         "    (clients_disconnected);\n"
         "  - a queue of [server] queue_messages messages and at most " + n(Session::kMaxQueueBytes / (1024 * 1024)) +
         " MiB of them: a slow or\n"
         "    stalled client loses its oldest (messages_dropped, and logged when it disconnects),\n"
         "    and never holds up the reader or the other clients;\n"
         "  - the HTTP upgrade within " + n(Session::kHandshakeTimeout.count()) + " s, with a body of at most " +
         kib(Session::kMaxHttpBodyBytes) + ".\n"
         "So memory is bounded by about max_clients x 1.2 MiB.";
}

std::string description() {
  std::string d = kDescription;
  const std::string tag = "@BOUNDS@";
  return d.replace(d.find(tag), tag.size(), bounds_text());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cubed;
  CLI::App app{description(), "cube-bridge"};
  std::string config_path = bridge::kDefaultConfigPath;
  std::string check_path;
  std::string listen;
  std::string shm_name;
  cli::add_version_flag(app);
  auto* config_opt = app.add_option("-c,--config", config_path, "Configuration file (TOML, see config/bridge.toml)")->capture_default_str();
  const auto* check_opt = cli::add_check_config_option(
      app, check_path, bridge::kDefaultConfigPath, "Validate FILE, print 'FILE: ok' or the error, exit 0 or 2");
  app.add_option("--listen", listen,
                 "ADDRESS:PORT to listen on, overriding [server] listen (e.g. 0.0.0.0:8765; port 0 = any\n"
                 "free port, which the start-up line names)");
  app.add_option("--shm", shm_name,
                 "State segment name, overriding [channels] state (the derived channel names follow)");
  if (const auto status = cli::parse(app, argc, argv)) return *status;

  cli::resolve_check_config(*check_opt, check_path, bridge::kDefaultConfigPath);
  if (!check_path.empty()) {
    try {
      (void)bridge::load_bridge_config(check_path);
      std::printf("%s: ok\n", check_path.c_str());
      return 0;
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return config::kConfigErrorExitStatus;
    }
  }

  if (const auto status = cli::check_default_config(app, config_opt->count() > 0, config_path)) return *status;
  bridge::BridgeConfig cfg;
  try {
    cfg = bridge::load_bridge_config(config_path);
  } catch (const config::ConfigError& e) {
    say(e.what());
    return config::kConfigErrorExitStatus;
  }
  if (!listen.empty()) cfg.listen = listen;
  if (!shm_name.empty()) cfg.state = shm_name;
  const auto where = bridge::parse_listen(cfg.listen);
  if (!where) {
    say("--listen " + cfg.listen + ": expected ADDRESS:PORT, e.g. 127.0.0.1:8765, 0.0.0.0:8765 or [::1]:8765");
    return config::kConfigErrorExitStatus;
  }

  ensure_sched_other();
  try {
    boost::asio::io_context io(1);
    topics::SegmentSource source({cfg.state, cfg.command_channel(), cfg.motor_channel(), cfg.controller_channel()}, say);
    bridge::ServerOptions options;
    options.max_clients = cfg.max_clients;
    options.queue_messages = cfg.queue_messages;
    options.poll = std::chrono::milliseconds(cfg.poll_ms);
    const boost::asio::ip::tcp::endpoint ep(boost::asio::ip::make_address(where->address), where->port);
    bridge::Server server(io, ep, options, source, say);
    boost::asio::signal_set signals(io, SIGTERM, SIGINT);
    signals.async_wait([&io](const boost::system::error_code&, int) { io.stop(); });
    std::signal(SIGPIPE, SIG_IGN);
    server.start();
    say("serving " + server.url() + " (state " + cfg.state + "); in Foxglove: Open connection -> Foxglove WebSocket -> " +
        foxglove_url(server.local_endpoint()));
    io.run();
    say("stopped");
    return 0;
  } catch (const std::exception& e) {
    say(e.what());
    return 1;
  }
}
