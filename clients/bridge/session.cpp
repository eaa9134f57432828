#include "session.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <utility>
#include <variant>

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include <cubed/shm/clock.hpp>

#include "topics.hpp"

namespace cubed::bridge {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

namespace {

// Sec-WebSocket-Protocol is a comma-separated list; the client must offer ours.
bool offers_subprotocol(std::string_view list) {
  std::size_t p = 0;
  while (p <= list.size()) {
    std::size_t e = list.find(',', p);
    if (e == std::string_view::npos) e = list.size();
    std::string_view item = list.substr(p, e - p);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == kSubprotocol) return true;
    p = e + 1;
  }
  return false;
}

bool known_channel(uint32_t id) {
  for (const topics::ChannelInfo& c : topics::channel_infos())
    if (c.id == id) return true;
  return false;
}

}  // namespace

Session::Session(boost::asio::ip::tcp::socket socket, SessionOptions options, std::shared_ptr<ClientCounters> counters,
                 std::function<void(const std::string&)> on_log)
    : ws_(std::move(socket)),
      options_(std::move(options)),
      counters_(std::move(counters)),
      on_log_(std::move(on_log)),
      read_timer_(ws_.get_executor()) {
  beast::error_code ec;
  beast::get_lowest_layer(ws_).socket().set_option(boost::asio::socket_base::send_buffer_size(kSendBufferBytes), ec);
  // Each message is a small frame that should leave at once: no Nagle (with the peer's delayed
  // ACK it held frames back ~40 ms).
  beast::get_lowest_layer(ws_).socket().set_option(boost::asio::ip::tcp::no_delay(true), ec);
  const auto ep = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
  peer_ = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
}

void Session::start() {
  beast::get_lowest_layer(ws_).expires_after(kHandshakeTimeout);
  parser_.emplace();
  parser_->body_limit(kMaxHttpBodyBytes);  // the header's own limit is Beast's 8 KiB
  http::async_read(beast::get_lowest_layer(ws_), in_, *parser_,
                   [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
}

void Session::reply_http(unsigned status, std::string body) {
  response_ = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), request_.version());
  response_->set(http::field::server, options_.server_name);
  response_->set(http::field::content_type, "text/plain; charset=utf-8");
  response_->keep_alive(false);
  response_->body() = std::move(body);
  response_->prepare_payload();
  http::async_write(beast::get_lowest_layer(ws_), *response_, [self = shared_from_this()](beast::error_code, std::size_t) {
    beast::error_code ignored;
    beast::get_lowest_layer(self->ws_).socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ignored);
    self->closed_ = true;
  });
}

void Session::on_request(beast::error_code ec) {
  if (ec) return fail("HTTP request: " + ec.message());
  request_ = parser_->release();
  parser_.reset();
  if (!websocket::is_upgrade(request_)) {
    return reply_http(200, "cube-bridge: the balancing cube's state as a Foxglove WebSocket server.\n"
                           "In Foxglove: Open connection -> Foxglove WebSocket -> " + options_.url_hint + "\n");
  }
  const auto offered = request_[http::field::sec_websocket_protocol];
  if (!offers_subprotocol(std::string_view(offered.data(), offered.size()))) {
    on_log_("client " + peer_ + " refused: it does not offer the subprotocol foxglove.websocket.v1");
    return reply_http(400, "cube-bridge speaks only the subprotocol foxglove.websocket.v1\n");
  }
  if (options_.refuse) {
    on_log_("client " + peer_ + " refused: too many clients ([server] max_clients)");
    return reply_http(503, "cube-bridge: too many clients; close one and connect again\n");
  }
  beast::get_lowest_layer(ws_).expires_never();
  // Pings when idle; a client that answers nothing for the idle timeout is closed.
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator([name = options_.server_name](websocket::response_type& res) {
    res.set(http::field::server, name);
    res.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
  }));
  ws_.read_message_max(kMaxRequestBytes);
  ws_.async_accept(request_, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
}

void Session::on_accept(beast::error_code ec) {
  if (ec) return fail("WebSocket handshake: " + ec.message());
  open_ = true;
  on_log_("client " + peer_ + " connected");
  send_control(server_info_json(options_.server_name, options_.session_id));
  send_control(advertise_json(topics::channel_infos()));
  read();
}

void Session::read() {
  ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void Session::on_read(beast::error_code ec) {
  if (ec == websocket::error::message_too_big)
    return disconnect("a request over " + std::to_string(kMaxRequestBytes / 1024) + " KiB");
  if (ec) return fail(ec == websocket::error::closed ? "closed by the client" : ec.message());
  if (ws_.got_text()) handle(beast::buffers_to_string(in_.data()));
  else refuse(2, "binary messages (client publishing) are not accepted: cube-bridge only publishes");
  in_.consume(in_.size());
  if (!closed_) read_in_turn();
}

void Session::read_in_turn() {
  // A token bucket (as GCRA): each request moves the theoretical arrival time on by one
  // interval; more than kRequestBurst intervals ahead of now, the next read waits.
  constexpr int64_t interval_ns = shm::kNsPerSecond / kRequestsPerSecond;
  const int64_t now = shm::monotonic_ns();
  request_tat_ns_ = std::max(request_tat_ns_, now) + interval_ns;
  const int64_t wait_ns = request_tat_ns_ - now - kRequestBurst * interval_ns;
  if (wait_ns <= 0) return read();
  read_timer_.expires_after(std::chrono::nanoseconds(wait_ns));
  read_timer_.async_wait([self = shared_from_this()](beast::error_code e) {
    if (!e && !self->closed_) self->read();
  });
}

void Session::refuse(int level, const std::string& why) {
  ++counters_->requests_refused;
  send_control(status_json(level, why));
}

void Session::handle(const std::string& text) {
  const ClientRequest r = parse_client_request(text);
  if (const auto* s = std::get_if<SubscribeRequest>(&r)) {
    // Each refused subscription is counted in the one reply, which names the first.
    std::size_t refused = 0;
    std::string first;
    for (const Subscription& sub : s->subscriptions) {
      std::string why;
      if (!known_channel(sub.channel_id)) why = "no channel " + std::to_string(sub.channel_id);
      else if (subscriptions_.contains(sub.id)) why = "subscription id " + std::to_string(sub.id) + " is in use";
      else if (subscriptions_.size() >= kMaxSubscriptions)
        why = "at most " + std::to_string(kMaxSubscriptions) + " subscriptions per client";
      else subscriptions_.emplace(sub.id, sub.channel_id);
      if (!why.empty() && refused++ == 0) first = std::move(why);
    }
    if (refused > 0)
      refuse(2, "subscribe: " + first +
                    (refused > 1 ? " (" + std::to_string(refused) + " of " + std::to_string(s->subscriptions.size()) +
                                       " refused)"
                                 : std::string()));
  } else if (const auto* u = std::get_if<UnsubscribeRequest>(&r)) {
    const auto& ids = u->subscription_ids;  // at most kMaxIdsPerRequest
    for (uint32_t id : ids) subscriptions_.erase(id);
    // Queued messages of those subscriptions are not sent after the unsubscribe: one pass.
    std::erase_if(data_, [&](const Data& d) {
      if (std::find(ids.begin(), ids.end(), d.subscription_id) == ids.end()) return false;
      data_bytes_ -= d.payload->size();
      return true;
    });
  } else if (const auto* o = std::get_if<OtherRequest>(&r)) {
    refuse(1, "cube-bridge does not implement \"" + echo(o->op) + "\": it only publishes");
  } else {
    refuse(2, "bad request: " + std::get<MalformedRequest>(r).error);
  }
}

void Session::drop_oldest() {
  data_bytes_ -= data_.front().payload->size();
  data_.pop_front();  // drop-oldest: the newest state is what a viewer wants
  ++dropped_;
  ++counters_->messages_dropped;
}

void Session::offer(const topics::Message& m) {
  if (!open_ || closed_) return;
  for (const auto& [id, channel] : subscriptions_) {  // at most kMaxSubscriptions
    if (channel != m.channel) continue;
    data_.push_back({id, m.timestamp_ns, m.payload});
    data_bytes_ += m.payload->size();
    while (data_.size() > 1 && (data_.size() > options_.queue_messages || data_bytes_ > kMaxQueueBytes)) drop_oldest();
  }
  write_next();
}

void Session::send_control(std::string text) {
  if (closed_) return;
  if (control_.size() >= kMaxControl || control_bytes_ + text.size() > kMaxControlBytes)
    return disconnect("more than " + std::to_string(kMaxControl) + " replies or " +
                      std::to_string(kMaxControlBytes / 1024) + " KiB of them unread");
  control_bytes_ += text.size();
  control_.push_back(std::move(text));
  write_next();
}

void Session::write_next() {
  if (writing_ || !open_ || closed_) return;
  auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); };
  if (!control_.empty()) {
    control_in_flight_ = std::move(control_.front());
    control_.pop_front();
    control_bytes_ -= control_in_flight_.size();
    writing_ = true;
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(control_in_flight_), std::move(done));
  } else if (!data_.empty()) {
    data_in_flight_ = std::move(data_.front());
    data_.pop_front();
    data_bytes_ -= data_in_flight_.payload->size();
    header_in_flight_ = message_data_header(data_in_flight_.subscription_id, data_in_flight_.timestamp_ns);
    writing_ = true;
    ws_.binary(true);
    const std::array<boost::asio::const_buffer, 2> frame = {boost::asio::buffer(header_in_flight_),
                                                            boost::asio::buffer(*data_in_flight_.payload)};
    ws_.async_write(frame, std::move(done));
  }
}

void Session::on_write(beast::error_code ec) {
  writing_ = false;
  data_in_flight_.payload.reset();
  if (ec) return fail("write: " + ec.message());
  ++sent_;
  write_next();
}

void Session::disconnect(const std::string& why) {
  if (closed_) return;
  ++counters_->clients_disconnected;
  fail(why + ": disconnected");
}

void Session::fail(const std::string& why) {
  if (closed_) return;
  closed_ = true;
  read_timer_.cancel();
  data_.clear();
  data_bytes_ = 0;
  control_.clear();
  control_bytes_ = 0;
  if (open_) {
    on_log_("client " + peer_ + " disconnected (" + why + "); " + std::to_string(sent_) + " messages sent, " +
            std::to_string(dropped_) + " dropped");
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }
  open_ = false;
}

}  // namespace cubed::bridge
