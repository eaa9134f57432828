#include "server.hpp"

#include <algorithm>
#include <utility>

#include <boost/asio/socket_base.hpp>

#include <cubed/shm/clock.hpp>

namespace cubed::bridge {

using boost::asio::ip::tcp;

Server::Server(boost::asio::io_context& io, const tcp::endpoint& listen, ServerOptions options, topics::SegmentSource& source,
               std::function<void(const std::string&)> on_log)
    : acceptor_(io), timer_(io), accept_timer_(io), options_(options), source_(source), on_log_(std::move(on_log)) {
  acceptor_.open(listen.protocol());
  acceptor_.set_option(boost::asio::socket_base::reuse_address(true));
  acceptor_.bind(listen);
  acceptor_.listen(boost::asio::socket_base::max_listen_connections);
}

std::string Server::url() const {
  const tcp::endpoint ep = local_endpoint();
  const std::string host = ep.address().is_v6() ? "[" + ep.address().to_string() + "]" : ep.address().to_string();
  return "ws://" + host + ":" + std::to_string(ep.port());
}

void Server::start() {
  accept();
  timer_.expires_after(options_.poll);
  timer_.async_wait([this](boost::system::error_code ec) {
    if (!ec) tick();
  });
}

std::size_t Server::open_sessions() const {
  return static_cast<std::size_t>(std::count_if(sessions_.begin(), sessions_.end(), [](const std::weak_ptr<Session>& w) {
    const auto s = w.lock();
    return s && s->open();
  }));
}

void Server::accept() {
  acceptor_.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (!ec) {
      last_accept_error_.clear();
      std::erase_if(sessions_, [](const std::weak_ptr<Session>& w) { return w.expired(); });
      if (sessions_.size() >= options_.max_clients + kMaxRefusing) {
        ++counters_->clients_refused;  // closed unanswered: a flood of connections
        boost::system::error_code ignored;
        socket.close(ignored);
        return accept();
      }
      SessionOptions o;
      o.queue_messages = options_.queue_messages;
      // Sessions still in their handshake count too: max_clients bounds the memory.
      o.refuse = sessions_.size() >= options_.max_clients;
      if (o.refuse) ++counters_->clients_refused;
      o.session_id = std::to_string(shm::monotonic_ns()) + "-" + std::to_string(next_session_++);
      o.url_hint = url();
      auto s = std::make_shared<Session>(std::move(socket), std::move(o), counters_, on_log_);
      sessions_.push_back(s);
      s->start();
    } else if (ec == boost::asio::error::operation_aborted) {
      return;
    } else {
      if (ec.message() != last_accept_error_) on_log_("accept: " + ec.message() + "; trying again every 100 ms");
      last_accept_error_ = ec.message();
      accept_timer_.expires_after(kAcceptRetry);
      accept_timer_.async_wait([this](boost::system::error_code e) {
        if (!e) accept();
      });
      return;
    }
    accept();
  });
}

void Server::tick() {
  topics::BridgeCounters c;
  c.clients = open_sessions();
  c.messages_dropped = counters_->messages_dropped;
  c.requests_refused = counters_->requests_refused;
  c.clients_disconnected = counters_->clients_disconnected;
  c.clients_refused = counters_->clients_refused;
  messages_.clear();
  source_.poll(shm::monotonic_ns(), c, messages_);
  for (const std::weak_ptr<Session>& w : sessions_)
    if (const auto s = w.lock())
      for (const topics::Message& m : messages_) s->offer(m);
  messages_.clear();  // the payloads now live only in the queues that hold them
  timer_.expires_after(options_.poll);
  timer_.async_wait([this](boost::system::error_code ec) {
    if (!ec) tick();
  });
}

}  // namespace cubed::bridge
