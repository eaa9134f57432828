#pragma once
// One Foxglove client: the HTTP upgrade (subprotocol foxglove.websocket.v1 required), then
// serverInfo and advertise, then its subscriptions and a bounded queue of messages for it.
//
// Whatever a client does, what it costs the bridge is bounded (the numbers below, stated in
// cube-bridge --help):
//   - subscriptions: at most kMaxSubscriptions, and kMaxIdsPerRequest per request (a request
//     with more is refused whole); an id in use, or repeated, is refused. So the work for each
//     message polled is at most kMaxSubscriptions per client.
//   - requests: at most kMaxRequestBytes each (larger: closed), kRequestBurst at once and
//     kRequestsPerSecond sustained; beyond that the client's next request is not read until
//     its turn (its sends back up in its own socket). Each refused request gets one status
//     reply, which quotes at most kMaxEchoBytes of it, and is counted.
//   - messages queued for it: at most queue_messages and kMaxQueueBytes of payload (counted
//     unshared); a client that does not keep up loses its oldest, counted. offer() only
//     appends and returns, so a slow or stalled client never holds anything up.
//   - replies unread (serverInfo, advertise, status): more than kMaxControl of them or
//     kMaxControlBytes, and the client is disconnected, counted. Replies are never dropped.
//   - the upgrade: within kHandshakeTimeout, a request body of at most kMaxHttpBodyBytes.
//
// Single-threaded: every member runs on the server's one io_context thread.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "protocol.hpp"
#include "segment_source.hpp"

namespace cubed::bridge {

// What the server's sessions count together (for /cube/status). Single-threaded.
struct ClientCounters {
  uint64_t messages_dropped = 0;      // dropped from slow clients' queues
  uint64_t requests_refused = 0;      // requests answered with an error status
  uint64_t clients_disconnected = 0;  // closed by the bridge: a bound exceeded
  uint64_t clients_refused = 0;       // connections turned away: too many clients
};

struct SessionOptions {
  std::size_t queue_messages = 1024;  // per client; the oldest is dropped beyond it
  bool refuse = false;                // too many clients: answer the upgrade with 503 and close
  std::string server_name = "cube-bridge";
  std::string session_id;
  std::string url_hint;               // "ws://host:port", for the page a plain browser gets
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  static constexpr std::size_t kMaxSubscriptions = 32;
  static constexpr std::size_t kMaxQueueBytes = 1024 * 1024;
  static constexpr std::size_t kMaxControl = 64;
  static constexpr std::size_t kMaxControlBytes = 64 * 1024;  // advertise is ~10 KiB of it
  static constexpr int64_t kRequestsPerSecond = 20;
  static constexpr int64_t kRequestBurst = 40;
  static constexpr std::chrono::seconds kHandshakeTimeout{10};
  static constexpr std::size_t kMaxHttpBodyBytes = 1024;
  // The kernel's send buffer for a client, fixed instead of autotuned (which grows to MiBs):
  // a stalled client then backs up into its own bounded queue within a second, where the
  // drop-oldest rule applies, instead of seconds of stale state piling up in the kernel.
  static constexpr int kSendBufferBytes = 64 * 1024;

  // on_log: one line per event (open, close, refused request).
  Session(boost::asio::ip::tcp::socket socket, SessionOptions options, std::shared_ptr<ClientCounters> counters,
          std::function<void(const std::string&)> on_log);

  void start();  // reads the HTTP request
  // Queues `m` if this client subscribed to its channel (never blocks).
  void offer(const topics::Message& m);

  [[nodiscard]] bool open() const noexcept { return open_; }
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::size_t queued() const noexcept { return data_.size(); }
  [[nodiscard]] const std::string& peer() const noexcept { return peer_; }

 private:
  struct Data {
    uint32_t subscription_id;
    uint64_t timestamp_ns;
    std::shared_ptr<const std::string> payload;
  };

  void on_request(boost::beast::error_code ec);
  void reply_http(unsigned status, std::string body);
  void on_accept(boost::beast::error_code ec);
  void read();
  void on_read(boost::beast::error_code ec);
  void read_in_turn();
  void handle(const std::string& text);
  void refuse(int level, const std::string& why);
  void send_control(std::string text);
  void drop_oldest();
  void write_next();
  void on_write(boost::beast::error_code ec);
  void fail(const std::string& why);
  void disconnect(const std::string& why);  // a bound exceeded: counted, then fail()

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  SessionOptions options_;
  std::shared_ptr<ClientCounters> counters_;
  std::function<void(const std::string&)> on_log_;
  std::string peer_;
  boost::beast::flat_buffer in_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  boost::beast::http::request<boost::beast::http::string_body> request_;
  boost::asio::steady_timer read_timer_;
  int64_t request_tat_ns_ = 0;  // the requests' theoretical arrival time (rate bound)
  std::shared_ptr<boost::beast::http::response<boost::beast::http::string_body>> response_;
  bool open_ = false;
  bool closed_ = false;
  bool writing_ = false;
  std::deque<std::string> control_;
  std::size_t control_bytes_ = 0;
  std::deque<Data> data_;
  std::size_t data_bytes_ = 0;
  std::map<uint32_t, uint32_t> subscriptions_;  // subscription id -> channel id
  // What is being written: kept alive until the write completes.
  std::string control_in_flight_;
  Data data_in_flight_;
  MessageDataHeader header_in_flight_{};
  uint64_t dropped_ = 0;
  uint64_t sent_ = 0;
};

}  // namespace cubed::bridge
