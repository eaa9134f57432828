#pragma once
// One Foxglove client: the HTTP upgrade (subprotocol foxglove.websocket.v1 required), then
// serverInfo and advertise, then its subscriptions and a bounded queue of messages for it.
//
// A slow or stalled client never holds anything up: offer() only appends to this client's
// queue and returns; when the queue is full the oldest message is dropped and counted. So the
// memory a client can hold is bounded by its queue (queue_messages entries, each a shared
// payload) whatever it does. Control messages (serverInfo, advertise, status replies) are few
// and never dropped; a client that piles up more than kMaxControl of them unread is closed.
//
// Single-threaded: every member runs on the server's one io_context thread.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "protocol.hpp"
#include "segment_source.hpp"

namespace cubed::bridge {

struct SessionOptions {
  std::size_t queue_messages = 1024;  // per client; the oldest is dropped beyond it
  bool refuse = false;                // too many clients: answer the upgrade with 503 and close
  std::string server_name = "cube-bridge";
  std::string session_id;
  std::string url_hint;               // "ws://host:port", for the page a plain browser gets
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  static constexpr std::size_t kMaxControl = 256;
  // The kernel's send buffer for a client, fixed instead of autotuned (which grows to MiBs):
  // a stalled client then backs up into its own bounded queue within a second, where the
  // drop-oldest rule applies, instead of seconds of stale state piling up in the kernel.
  static constexpr int kSendBufferBytes = 64 * 1024;

  // on_log: one line per event (open, close, refused request).
  Session(boost::asio::ip::tcp::socket socket, SessionOptions options,
          std::shared_ptr<uint64_t> dropped_total, std::function<void(const std::string&)> on_log);

  void start();  // reads the HTTP request
  // Queues `m` if this client subscribed to its channel (never blocks).
  void offer(const Message& m);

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
  void handle(const std::string& text);
  void send_control(std::string text);
  void write_next();
  void on_write(boost::beast::error_code ec);
  void fail(const std::string& why);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  SessionOptions options_;
  std::shared_ptr<uint64_t> dropped_total_;
  std::function<void(const std::string&)> on_log_;
  std::string peer_;
  boost::beast::flat_buffer in_;
  boost::beast::http::request<boost::beast::http::string_body> request_;
  std::shared_ptr<boost::beast::http::response<boost::beast::http::string_body>> response_;
  bool open_ = false;
  bool closed_ = false;
  bool writing_ = false;
  std::deque<std::string> control_;
  std::deque<Data> data_;
  std::map<uint32_t, uint32_t> subscriptions_;  // subscription id -> channel id
  // What is being written: kept alive until the write completes.
  std::string control_in_flight_;
  Data data_in_flight_;
  MessageDataHeader header_in_flight_{};
  uint64_t dropped_ = 0;
  uint64_t sent_ = 0;
};

}  // namespace cubed::bridge
