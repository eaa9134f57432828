#pragma once
// The bridge's server: a TCP acceptor for Foxglove clients and the timer that polls the
// segment, on one io_context thread. Each poll hands every new message to every session's
// bounded queue (session.hpp) and returns: the reader is never held up by a client, and what
// a client can make the thread do is bounded per client (session.hpp), so the poll keeps its
// turn. Connections beyond max_clients are answered 503; beyond max_clients + kMaxRefusing
// at once (those answers still being written) they are closed unanswered, so a connection
// flood cannot use up the bridge's file descriptors.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "segment_source.hpp"
#include "session.hpp"

namespace cubed::bridge {

struct ServerOptions {
  std::size_t max_clients = 16;
  std::size_t queue_messages = 1024;
  std::chrono::milliseconds poll{10};
};

class Server {
 public:
  static constexpr std::size_t kMaxRefusing = 8;
  // After a failed accept (out of file descriptors, ...): a pause, not a busy loop.
  static constexpr std::chrono::milliseconds kAcceptRetry{100};

  // Binds and listens at once (throws boost::system::system_error: address in use, ...).
  Server(boost::asio::io_context& io, const boost::asio::ip::tcp::endpoint& listen, ServerOptions options,
         topics::SegmentSource& source, std::function<void(const std::string&)> on_log);

  void start();
  [[nodiscard]] boost::asio::ip::tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
  [[nodiscard]] std::string url() const;  // ws://address:port as bound (0.0.0.0 as given)

 private:
  void accept();
  void tick();
  [[nodiscard]] std::size_t open_sessions() const;

  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  boost::asio::steady_timer accept_timer_;
  ServerOptions options_;
  topics::SegmentSource& source_;
  std::function<void(const std::string&)> on_log_;
  std::vector<std::weak_ptr<Session>> sessions_;
  std::shared_ptr<ClientCounters> counters_ = std::make_shared<ClientCounters>();
  std::string last_accept_error_;  // told once, not on every retry
  std::vector<topics::Message> messages_;
  uint64_t next_session_ = 1;
};

}  // namespace cubed::bridge
